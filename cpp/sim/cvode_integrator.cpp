#include "sim/cvode_integrator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/sundials_compat.hpp"

namespace activeseat {

namespace {
constexpr int kNumRoots = 5;  // [friction a, friction b, upper contact, lower contact, z = 0]
constexpr double kStateScale[kNumPlantStates] = {1e-2, 1e-1, 1e-3, 1e-2, 5e-3, 1.0};
}  // namespace

struct CvodeIntegrator::Impl {
  Impl(const SeatPlant& p, const Excitation& e, const SimulationOptions& o)
      : plant(p), excitation(e), options(o) {}

  const SeatPlant& plant;
  const Excitation& excitation;
  SimulationOptions options;
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  double t = 0.0;
  PlantState s{};
  FrictionMode mode = FrictionMode::kSlipPositive;
  double u = 0.0;
  IntegratorStats stats;          // banked before each re-initialisation
  mutable IntegratorStats total;  // stats plus the live counters, for stats()
  std::string error;
  std::string message = "ok";

  void Load() {
    sunrealtype* d = N_VGetArrayPointer(y);
    for (int i = 0; i < kNumPlantStates; ++i) d[i] = s[i];
  }
  void Store() {
    const sunrealtype* d = N_VGetArrayPointer(y);
    for (int i = 0; i < kNumPlantStates; ++i) s[i] = d[i];
  }
  // Adds CVODE's counters since the last (re)initialisation to `into`.
  void AddCounters(IntegratorStats* into) const {
    long nst = 0, nfe = 0, nfels = 0;
    CVodeGetNumSteps(mem, &nst);
    CVodeGetNumRhsEvals(mem, &nfe);
    CVodeGetNumLinRhsEvals(mem, &nfels);
    into->steps += nst;
    into->rhs_evals += nfe + nfels;
  }
  // Re-initialises at (t, s): the counters restart, so bank them first.
  bool Restart(double t1) {
    AddCounters(&stats);
    Load();
    if (CVodeReInit(mem, t, y) != CV_SUCCESS) return false;
    ++stats.reinits;
    return CVodeSetStopTime(mem, t1) == CV_SUCCESS;
  }

  static int Rhs(sunrealtype tt, N_Vector yy, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    const sunrealtype* yd = N_VGetArrayPointer(yy);
    PlantState st, ds;
    for (int i = 0; i < kNumPlantStates; ++i) {
      if (!std::isfinite(yd[i])) return -1;
      st[i] = yd[i];
    }
    const double h = self->plant.params().scissor.h0_m + st[kDeformation];
    if (!(h > 0.0 && h < self->plant.params().scissor.arm_length_m)) return -1;
    self->plant.Derivative(st, self->mode, self->u, self->excitation.Evaluate(tt), &ds);
    sunrealtype* dd = N_VGetArrayPointer(ydot);
    for (int i = 0; i < kNumPlantStates; ++i) dd[i] = ds[i];
    return 0;
  }

  static int Roots(sunrealtype tt, N_Vector yy, sunrealtype* g, void* data) {
    auto* self = static_cast<Impl*>(data);
    const sunrealtype* yd = N_VGetArrayPointer(yy);
    PlantState st;
    for (int i = 0; i < kNumPlantStates; ++i) st[i] = yd[i];
    g[0] = 1.0;
    g[1] = 1.0;
    if (self->plant.uses_friction_modes()) {
      if (self->mode == FrictionMode::kStick) {
        const double d =
            self->plant.StickingFrictionDemand(st, self->u, self->excitation.Evaluate(tt));
        const double fs = self->plant.static_friction_N();
        g[0] = d - fs;
        g[1] = d + fs;
      } else {
        g[0] = st[kDeformationRate];
      }
    } else if (self->plant.params().bouc_wen.enabled) {
      g[0] = st[kDeformationRate];  // the |ẋ| kink of Bouc–Wen: restart there
    }
    const double xc = self->plant.contact_deformation_m();
    g[2] = st[kDeformation] - xc;
    g[3] = st[kDeformation] + xc;
    g[4] = self->plant.params().bouc_wen.enabled ? st[kHysteresis] : 1.0;  // |z|^n kink
    return 0;
  }
};

CvodeIntegrator::CvodeIntegrator(const SeatPlant& plant, const Excitation& excitation,
                                 const SimulationOptions& options)
    : impl_(std::make_unique<Impl>(plant, excitation, options)) {
  Impl& m = *impl_;
  m.ctx = sundials_compat::MakeContext();
  if (!m.ctx) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(kNumPlantStates, m.ctx);
  m.abstol = N_VNew_Serial(kNumPlantStates, m.ctx);
  m.mem = CVodeCreate(CV_BDF, m.ctx);
  if (!m.y || !m.abstol || !m.mem) throw std::runtime_error("CVODE allocation failed");
  sundials_compat::CaptureErrors(m.ctx, m.mem, &m.error);
  N_VConst(0.0, m.y);
  sunrealtype* at = N_VGetArrayPointer(m.abstol);
  for (int i = 0; i < kNumPlantStates; ++i) at[i] = options.atol * kStateScale[i];
  if (CVodeInit(m.mem, &Impl::Rhs, 0.0, m.y) != CV_SUCCESS ||
      CVodeSVtolerances(m.mem, options.rtol, m.abstol) != CV_SUCCESS)
    throw std::runtime_error("CVodeInit failed: " + m.error);
  m.A = SUNDenseMatrix(kNumPlantStates, kNumPlantStates, m.ctx);
  m.LS = SUNLinSol_Dense(m.y, m.A, m.ctx);
  if (!m.A || !m.LS || CVodeSetLinearSolver(m.mem, m.LS, m.A) != CV_SUCCESS)
    throw std::runtime_error("CVODE dense linear solver setup failed: " + m.error);
  CVodeSetUserData(m.mem, &m);
  const double hmax = std::isnan(options.max_step_s) ? options.sample_time_s : options.max_step_s;
  CVodeSetMaxStep(m.mem, hmax);
  CVodeSetMaxNumSteps(m.mem, options.max_num_steps);
  CVodeRootInit(m.mem, kNumRoots, &Impl::Roots);
  CVodeSetNoInactiveRootWarn(m.mem);
}

CvodeIntegrator::~CvodeIntegrator() {
  Impl& m = *impl_;
  if (m.mem) CVodeFree(&m.mem);
  if (m.LS) SUNLinSolFree(m.LS);
  if (m.A) SUNMatDestroy(m.A);
  if (m.y) N_VDestroy(m.y);
  if (m.abstol) N_VDestroy(m.abstol);
  if (m.ctx) SUNContext_Free(&m.ctx);
}

void CvodeIntegrator::Reset(double t0, const PlantState& s0, FrictionMode mode) {
  impl_->t = t0;
  impl_->s = s0;
  impl_->mode = mode;
}

bool CvodeIntegrator::Advance(double t1, double u) noexcept {
  Impl& m = *impl_;
  if (!(t1 > m.t)) return true;
  m.u = u;
  if (!m.Restart(t1)) {
    m.message = "CVodeReInit failed at t = " + std::to_string(m.t) + ": " + m.error;
    return false;
  }
  int chatter = 0;
  double t_last_root = -1.0;
  while (true) {
    sunrealtype tret = m.t;
    const int flag = CVode(m.mem, t1, m.y, &tret, CV_NORMAL);
    if (flag < 0) {
      m.message = "CVode failed at t = " + std::to_string(tret) + " (flag " + std::to_string(flag) +
                  "): " + m.error;
      return false;
    }
    m.Store();
    m.t = tret;
    if (flag != CV_ROOT_RETURN) {
      if (tret >= t1 - 1e-12 * std::max(1.0, std::abs(t1))) break;
      continue;
    }
    int info[kNumRoots] = {0, 0, 0, 0, 0};
    CVodeGetRootInfo(m.mem, info);
    if (m.plant.uses_friction_modes() && (info[0] != 0 || info[1] != 0)) {
      FrictionMode next;
      m.s[kDeformationRate] = 0.0;
      if (m.mode == FrictionMode::kStick) {
        const double d = m.plant.StickingFrictionDemand(m.s, m.u, m.excitation.Evaluate(m.t));
        next = d > 0.0 ? FrictionMode::kSlipPositive : FrictionMode::kSlipNegative;
      } else {
        next = m.plant.ModeAtRest(m.s, m.u, m.excitation.Evaluate(m.t));
      }
      if (next != m.mode) ++m.stats.mode_switches;
      m.mode = next;
      chatter = (std::abs(m.t - t_last_root) < 1e-12) ? chatter + 1 : 0;
      t_last_root = m.t;
      if (chatter > 50) {
        m.message = "friction mode chattering at t = " + std::to_string(m.t);
        return false;
      }
    }
    if (m.t >= t1 - 1e-12 * std::max(1.0, std::abs(t1))) break;
    if (!m.Restart(t1)) {
      m.message = "CVodeReInit failed at t = " + std::to_string(m.t) + ": " + m.error;
      return false;
    }
  }
  m.t = t1;
  return true;
}

double CvodeIntegrator::time() const noexcept { return impl_->t; }
const PlantState& CvodeIntegrator::state() const noexcept { return impl_->s; }
FrictionMode CvodeIntegrator::mode() const noexcept { return impl_->mode; }
const IntegratorStats& CvodeIntegrator::stats() const noexcept {
  impl_->total = impl_->stats;
  impl_->AddCounters(&impl_->total);
  return impl_->total;
}
std::string CvodeIntegrator::message() const { return impl_->message; }

}  // namespace activeseat
