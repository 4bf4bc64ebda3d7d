#include "ident/plant_fit.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>

#include "common/config_error.hpp"
#include "ident/bouc_wen_step.hpp"
#include "ident/ceres_fit.hpp"
#include "ident/input_interpolation.hpp"
#include "ident/record_checks.hpp"
#include "plant/plant_params.hpp"
#include "plant/scissor.hpp"

namespace activeseat {

namespace {

// The parameters both plant models share (suspension, friction, Bouc–Wen, actuator gain), in this
// order after the model's own leading parameters (the masses and, 2-DOF, the cushion).
enum SuspensionIndex : int {
  kK = 0,
  kC,
  kFc,
  kVeps,
  kAlpha,
  kA,
  kBeta,
  kGamma,
  kN,
  kKu,
  kSuspension
};

// The rows of the shared parameters (the tables of plant_fit.hpp): the starting values are the
// nominal plant's (PlantParams' defaults, paper_nominal.toml); bounds, scales and start ranges are
// the fit's own.
std::vector<FitParameter> SuspensionParameters() {
  const PlantParams p;                                             // the nominal plant
  const double ku = Scissor(p.scissor).ForceGain(p.scissor.h0_m);  // k_u(h0), eq. (39)
  const FrictionParams& f = p.friction;
  const BoucWenParams& bw = p.bouc_wen;
  // name, value, lower, upper, fixed, scale, start_lo, start_hi
  return {
      MakeFitParameter("k_N_per_m", p.suspension.k_s_N_per_m, 0.0, 1e6, false, 1000.0, 500.0, 5e4),
      MakeFitParameter("c_N_s_per_m", p.suspension.c_s_N_s_per_m, 0.0, 1e5, false, 100.0, 20.0,
                       3000.0),
      MakeFitParameter("f_c_N", f.f_c_N, 0.0, 1e4, false, 10.0, 2.0, 200.0),
      MakeFitParameter("v_eps_m_per_s", f.v_eps_m_per_s, 1e-5, 0.1, true, 0.005, 1e-3, 0.02),
      MakeFitParameter("alpha_N_per_m", bw.alpha_N_per_m, 0.0, 1e6, false, 1000.0, 200.0, 2e4),
      MakeFitParameter("A", bw.A, 1e-3, 1e3, true, 1.0, 0.5, 2.0),
      MakeFitParameter("beta_per_m", bw.beta_per_m, -1e4, 1e4, false, 100.0, 0.0, 1000.0),
      MakeFitParameter("gamma_per_m", bw.gamma_per_m, -1e4, 1e4, false, 100.0, -500.0, 500.0),
      MakeFitParameter("n", bw.n, 1.0, 4.0, true, 1.0, 1.0, 2.0),
      MakeFitParameter("k_u_N_per_V", ku, 0.0, 1e5, false, 10.0, 5.0, 200.0),
  };
}

// `leading` followed by the shared rows.
std::vector<FitParameter> WithSuspension(std::vector<FitParameter> leading) {
  const std::vector<FitParameter> shared = SuspensionParameters();
  leading.insert(leading.end(), shared.begin(), shared.end());
  return leading;
}

constexpr int kMinRecordSamples = 8;

// A record prepared for the models: inputs on the RK4 sub-grid (InterpolateInput, 2·substeps + 1
// points per interval; empty = absent), the measured output from sample `skip` on (the cost).
struct PreparedPlant {
  std::vector<double> time, x, command_fine, accel_fine;
  double step = 0.0;  // mean sample step [s]
  int skip = 0;       // samples left out of the cost
  bool periodic = false;
};

// Integrates dynamics with state s[N] (s[0] = x, s[1] = ẋ, s[N − 1] = z) along record `r`
// from `s`: `substeps` classical RK4 steps per sample interval, u and ẍ_b at the stages from the
// fine grids, u scaled by k_u; for a periodic record one extra period first.
// `rhs(y, force_u, accel, dy)`. Writes x, ẋ, z at every sample from r.skip on (index k − skip);
// false as soon as x or z is not finite.
template <int N, class T, class Rhs>
bool IntegrateRecord(const PreparedPlant& r, int substeps, const T& ku, T* s, const Rhs& rhs,
                     T* x_out, T* v_out, T* z_out) {
  const int n = static_cast<int>(r.time.size());
  const int stride = 2 * substeps + 1;
  auto finite = [&]() {
    return std::isfinite(ident_detail::ScalarOf(s[0])) &&
           std::isfinite(ident_detail::ScalarOf(s[N - 1]));
  };
  auto interval = [&](int k) {
    const double h = (k + 1 < n ? r.time[k + 1] - r.time[k] : r.step) / substeps;
    const double* cf = r.command_fine.empty()
                           ? nullptr
                           : r.command_fine.data() + static_cast<std::size_t>(k) * stride;
    const double* af =
        r.accel_fine.empty() ? nullptr : r.accel_fine.data() + static_cast<std::size_t>(k) * stride;
    for (int j = 0; j < substeps; ++j) {
      const double a0 = af ? af[2 * j] : 0.0, am = af ? af[2 * j + 1] : 0.0,
                   a1 = af ? af[2 * j + 2] : 0.0;
      const T u0 = cf ? T(ku * cf[2 * j]) : T(0.0), um = cf ? T(ku * cf[2 * j + 1]) : T(0.0),
              u1 = cf ? T(ku * cf[2 * j + 2]) : T(0.0);
      T k1[N], k2[N], k3[N], k4[N], y[N];
      rhs(s, u0, a0, k1);
      for (int i = 0; i < N; ++i) y[i] = s[i] + (0.5 * h) * k1[i];
      rhs(y, um, am, k2);
      for (int i = 0; i < N; ++i) y[i] = s[i] + (0.5 * h) * k2[i];
      rhs(y, um, am, k3);
      for (int i = 0; i < N; ++i) y[i] = s[i] + h * k3[i];
      rhs(y, u1, a1, k4);
      for (int i = 0; i < N; ++i)
        s[i] = s[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  };
  if (r.periodic) {
    for (int k = 0; k < n; ++k) {
      if (!finite()) return false;
      interval(k);
    }
  }
  for (int k = 0; k < n; ++k) {
    if (k >= r.skip) {
      x_out[k - r.skip] = s[0];
      if (v_out) v_out[k - r.skip] = s[1];
      if (z_out) z_out[k - r.skip] = s[N - 1];
    }
    if (!finite()) return false;
    if (k + 1 == n) break;
    interval(k);
  }
  return true;
}

// What both plant models hold: the prepared records and the switches of the dynamics. The
// output of block b is the deformation x̂ along record b from its sample `skip` on.
class PlantRecords {
 public:
  // With `state_stride` > 0, record b starts from x0 = p[first_state + b·stride] (fitted
  // nuisance parameters), then ẋ0 and z0 when the stride is 3; otherwise from `initial`.
  PlantRecords(std::vector<PreparedPlant> recs, int substeps, bool n_free, bool bouc_wen,
               int first_state, int state_stride, const PlantInitialState& initial = {})
      : recs_(std::move(recs)),
        substeps_(substeps),
        n_free_(n_free),
        bouc_wen_(bouc_wen),
        first_state_(first_state),
        stride_(state_stride),
        initial_(initial) {
    for (auto& r : recs_) measured_.emplace_back(r.x.begin() + r.skip, r.x.end());
  }

  int NumBlocks() const { return static_cast<int>(recs_.size()); }
  int BlockSize(int b) const { return static_cast<int>(recs_[b].time.size()) - recs_[b].skip; }
  const std::vector<double>& Measured(int b) const { return measured_[b]; }

 protected:
  // x0, ẋ0, z0 of record b.
  template <class T>
  void InitialState(int b, const T* p, T* x0, T* v0, T* z0) const {
    const PreparedPlant& r = recs_[b];
    if (stride_ > 0) {
      const T* q = p + first_state_ + b * stride_;
      *x0 = q[0];
      *v0 = stride_ > 1 ? q[1] : T(0.0);
      *z0 = stride_ > 2 ? q[2] : T(0.0);
      return;
    }
    *x0 = T(std::isnan(initial_.x0_m) ? r.x[0] : initial_.x0_m);
    *v0 = T(initial_.v0_m_per_s);
    *z0 = T(initial_.z0_m);
  }

  std::vector<PreparedPlant> recs_;
  std::vector<std::vector<double>> measured_;
  int substeps_;
  bool n_free_;
  bool bouc_wen_;
  int first_state_;
  int stride_;
  PlantInitialState initial_;
};

// ---- 1-DOF ------------------------------------------------------------------------------------

enum PlantIndex : int { kM = 0 };

// State [x, ẋ, z].
class PlantModel : public PlantRecords {
 public:
  static constexpr int kOffset = 1;  // index of the first shared parameter
  static constexpr int kCount = kOffset + kSuspension;
  using PlantRecords::PlantRecords;

  template <class T>
  bool Predict(int b, const T* p, T* x_out, T* v_out = nullptr, T* z_out = nullptr) const {
    const PreparedPlant& r = recs_[b];
    const T* q = p + kOffset;
    const T inv_m = T(1.0) / p[kM];
    T s[3];
    InitialState(b, p, &s[0], &s[1], &s[2]);
    return IntegrateRecord<3>(
        r, substeps_, q[kKu], s,
        [&](const T* y, const T& force_u, double accel, T* d) {
          using std::tanh;
          d[0] = y[1];
          T f = force_u - q[kK] * y[0] - q[kC] * y[1] - q[kFc] * tanh(y[1] / q[kVeps]);
          if (bouc_wen_) {
            f = f - q[kAlpha] * y[2];
            d[2] =
                ident_detail::BoucWenRateN(y[1], y[2], q[kA], q[kBeta], q[kGamma], q[kN], n_free_);
          } else {
            d[2] = T(0.0);
          }
          d[1] = f * inv_m - accel;
        },
        x_out, v_out, z_out);
  }
};

// ---- 2-DOF ------------------------------------------------------------------------------------

enum Plant2DofIndex : int { kMs = 0, kMd, kKd, kCd };

// State [x, ẋ, y, ẏ, z]; the cushion starts at rest (y = ẏ = 0).
class Plant2DofModel : public PlantRecords {
 public:
  static constexpr int kOffset = 4;
  static constexpr int kCount = kOffset + kSuspension;
  using PlantRecords::PlantRecords;

  template <class T>
  bool Predict(int b, const T* p, T* x_out, T* v_out = nullptr, T* z_out = nullptr) const {
    const PreparedPlant& r = recs_[b];
    const T* q = p + kOffset;
    T s[5] = {T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)};
    InitialState(b, p, &s[0], &s[1], &s[4]);
    return IntegrateRecord<5>(
        r, substeps_, q[kKu], s,
        [&](const T* y, const T& force_u, double accel, T* d) {
          using std::tanh;
          const T cushion = p[kKd] * y[2] + p[kCd] * y[3];
          T f = cushion + force_u - q[kK] * y[0] - q[kC] * y[1] - q[kFc] * tanh(y[1] / q[kVeps]);
          if (bouc_wen_) {
            f = f - q[kAlpha] * y[4];
            d[4] =
                ident_detail::BoucWenRateN(y[1], y[4], q[kA], q[kBeta], q[kGamma], q[kN], n_free_);
          } else {
            d[4] = T(0.0);
          }
          const T xdd = f / p[kMs] - accel;        // relative seat acceleration ẍ
          const T driver_acc = -cushion / p[kMd];  // ẍ_d (absolute)
          d[0] = y[1];
          d[1] = xdd;
          d[2] = y[3];
          d[3] = driver_acc - (xdd + accel);  // ÿ = ẍ_d − ẍ_s
        },
        x_out, v_out, z_out);
  }
};

// ---- shared set-up and validation ----------------------------------------------------------

// `masses` are the indices of the model's masses (lower bounds must be > 0).
template <class Model, class Config>
void ValidatePlantConfig(const Config& c, const std::vector<FitParameter>& reference,
                         const std::string& model, std::initializer_list<int> masses) {
  RequireParameterLayout(c.parameters, reference, "config.parameters", model);
  for (int i : masses) RequirePositiveLowerBound(c.parameters, i, "config.parameters");
  RequirePositiveLowerBound(c.parameters, Model::kOffset + kVeps, "config.parameters");
  const FitParameter& n = c.parameters[Model::kOffset + kN];
  if (n.value < 1.0 || (!n.fixed && n.lower < 1.0))
    throw ConfigError("config.parameters.n", "must be >= 1 (value and lower bound)");
  RequireSubsteps("config.substeps", c.substeps);
  if (!(c.skip_s >= 0.0) || !std::isfinite(c.skip_s))
    throw ConfigError("config.skip_s", "= " + FormatValue(c.skip_s) + " (must be finite, >= 0)");
}

void ValidateConfig(const Plant1DofConfig& c) {
  ValidatePlantConfig<PlantModel>(c, DefaultPlant1DofParameters(), "the 1-DOF plant model", {kM});
}

void ValidateConfig(const Plant2DofConfig& c) {
  ValidatePlantConfig<Plant2DofModel>(c, DefaultPlant2DofParameters(), "the 2-DOF plant model",
                                      {kMs, kMd});
}

// The effective parameters: terms switched off and absent inputs fix their parameters.
template <class Model, class Config>
std::vector<FitParameter> EffectiveParameters(const Config& c, bool any_command) {
  std::vector<FitParameter> p = c.parameters;
  FitParameter* q = p.data() + Model::kOffset;
  if (!c.terms.friction) {
    q[kFc].value = 0.0;
    q[kFc].lower = std::min(q[kFc].lower, 0.0);
    q[kFc].fixed = true;
    q[kVeps].fixed = true;
  }
  if (!c.terms.bouc_wen) {
    q[kAlpha].value = 0.0;
    q[kAlpha].lower = std::min(q[kAlpha].lower, 0.0);
    for (int i : {kAlpha, kA, kBeta, kGamma, kN}) q[i].fixed = true;
  }
  if (!any_command) q[kKu].fixed = true;
  return p;
}

// `for_fit`: the record must have a varying measured deformation and varying inputs (a
// simulation takes any inputs, and no deformation).
template <class Config>
PreparedPlant Prepare(const PlantRecord& r, const std::string& field, const Config& c,
                      bool for_fit) {
  RequireLoggedTime(field + ".time_s", r.time_s, kMinRecordSamples, true);
  const std::size_t n = r.time_s.size();
  PreparedPlant p;
  p.time = r.time_s;
  p.step = (r.time_s.back() - r.time_s.front()) / static_cast<double>(n - 1);
  p.periodic = c.periodic;
  if (for_fit || !r.deformation_m.empty()) {
    RequireLoggedSignal(field + ".deformation_m", r.deformation_m, n);
    if (for_fit) RequireVaryingSignal(field + ".deformation_m", r.deformation_m);
    p.x = r.deformation_m;
  } else {
    p.x.assign(n, 0.0);
  }
  if (for_fit && r.command_V.empty() && r.platform_acceleration_m_per_s2.empty())
    throw ConfigError(field, "has neither command_V nor platform_acceleration_m_per_s2 (no input)");
  const int points = 2 * c.substeps;
  if (!r.command_V.empty()) {
    RequireLoggedSignal(field + ".command_V", r.command_V, n);
    if (for_fit) RequireVaryingSignal(field + ".command_V", r.command_V);
    p.command_fine = InterpolateInput(r.command_V, r.command_interpolation, points, c.periodic,
                                      field + ".command_interpolation");
  }
  if (!r.platform_acceleration_m_per_s2.empty()) {
    RequireLoggedSignal(field + ".platform_acceleration_m_per_s2", r.platform_acceleration_m_per_s2,
                        n);
    if (for_fit)
      RequireVaryingSignal(field + ".platform_acceleration_m_per_s2",
                           r.platform_acceleration_m_per_s2);
    p.accel_fine =
        InterpolateInput(r.platform_acceleration_m_per_s2, r.platform_acceleration_interpolation,
                         points, c.periodic, field + ".platform_acceleration_interpolation");
  }
  if (for_fit) {
    p.skip = static_cast<int>(std::ceil(c.skip_s / p.step - 1e-9));
    if (static_cast<std::size_t>(p.skip) + kMinRecordSamples > n)
      throw ConfigError("config.skip_s",
                        "= " + FormatValue(c.skip_s) + " s leaves " +
                            std::to_string(static_cast<long>(n) - p.skip) + " samples of " + field +
                            " (need >= " + std::to_string(kMinRecordSamples) + ")");
  }
  return p;
}

// Nuisance parameters per fit record: 1 (x0) or 3 (x0, ẋ0, z0).
template <class Config>
int StateStride(const Config& c) {
  return c.estimate_initial_state ? 3 : 1;
}

template <class Model, class Config>
Model MakeModel(const std::vector<PlantRecord>& recs, const std::string& field, const Config& c,
                const std::vector<FitParameter>& eff, bool for_fit, int state_stride,
                const PlantInitialState& initial = {}) {
  std::vector<PreparedPlant> prepared;
  for (std::size_t i = 0; i < recs.size(); ++i)
    prepared.push_back(Prepare(recs[i], field + "[" + std::to_string(i) + "]", c, for_fit));
  return Model(std::move(prepared), c.substeps, !eff[Model::kOffset + kN].fixed, c.terms.bouc_wen,
               Model::kCount, state_stride, initial);
}

// The nuisance parameters of every fit record b: x0_m[b] (started at the first measured sample,
// free unless estimate_initial_deformation is false) and, with estimate_initial_state,
// v0_m_per_s[b] (started at the finite difference of the first samples) and z0_m[b] (at 0).
template <class Config>
void AppendInitialState(const std::vector<PlantRecord>& recs, const Config& c,
                        std::vector<FitParameter>* params) {
  for (std::size_t b = 0; b < recs.size(); ++b) {
    const auto& x = recs[b].deformation_m;
    const auto& t = recs[b].time_s;
    const std::string tag = "[" + std::to_string(b) + "]";
    const double x0 = x[0];
    double span = 0.0;
    for (double v : x) span = std::max(span, std::abs(v - x0));
    const double xs = std::max(span, 1e-6);
    params->push_back(MakeFitParameter("x0_m" + tag, x0, -1.0, 1.0, !c.estimate_initial_deformation,
                                       std::max(1e-3, xs), x0, x0));
    if (!c.estimate_initial_state) continue;
    const double v0 = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / (t[2] - t[0]);
    const double vs = std::max(xs / (t.back() - t.front()), std::abs(v0));
    params->push_back(MakeFitParameter("v0_m_per_s" + tag, std::clamp(v0, -10.0, 10.0), -10.0, 10.0,
                                       false, vs, v0, v0));
    // Without the Bouc–Wen term z0 has no effect: held at 0.
    params->push_back(
        MakeFitParameter("z0_m" + tag, 0.0, -1.0, 1.0, !c.terms.bouc_wen, xs, 0.0, 0.0));
  }
}

bool AnyCommand(const std::vector<PlantRecord>& recs) {
  for (const auto& r : recs)
    if (!r.command_V.empty()) return true;
  return false;
}

template <class Model, class Config>
FitResult FitPlant(const std::vector<PlantRecord>& fit, const std::vector<PlantRecord>& validation,
                   const Config& config, const FitOptions& options, const std::string& name) {
  ValidateConfig(config);
  Validate(options);
  if (fit.empty()) throw ConfigError("fit", "no record given");
  auto eff = EffectiveParameters<Model>(config, AnyCommand(fit));
  const Model model = MakeModel<Model>(fit, "fit", config, eff, true, StateStride(config));
  AppendInitialState(fit, config, &eff);
  return ident_detail::RunFitWithValidation(
      model, validation,
      [&](const std::vector<PlantRecord>& v) {
        return MakeModel<Model>(v, "validation", config, eff, true, 0);
      },
      eff, options, name);
}

// A term switched off (Plant1DofTerms, or f_c / α fixed at 0) is zero whatever `values` says.
template <class Model, class Config>
Plant1DofPrediction SimulatePlant(const PlantRecord& record, const Config& config,
                                  const std::vector<double>& values,
                                  const PlantInitialState& initial) {
  ValidateConfig(config);
  RequireParameterValues(values, config.parameters);
  for (double v : {initial.v0_m_per_s, initial.z0_m})
    if (!std::isfinite(v)) throw ConfigError("initial", "v0 and z0 must be finite");
  if (std::isinf(initial.x0_m)) throw ConfigError("initial.x0_m", "must be finite (or NaN)");
  const auto eff = EffectiveParameters<Model>(config, !record.command_V.empty());
  const Model model = MakeModel<Model>({record}, "record", config, eff, false, 0, initial);
  std::vector<double> p = values;
  for (int i : {Model::kOffset + kFc, Model::kOffset + kAlpha})
    if (eff[i].fixed && eff[i].value == 0.0) p[i] = 0.0;
  const int n = model.BlockSize(0);
  Plant1DofPrediction out;
  out.deformation_m.assign(n, NAN);
  out.deformation_rate_m_per_s.assign(n, NAN);
  out.hysteresis_state.assign(n, NAN);
  model.template Predict<double>(0, p.data(), out.deformation_m.data(),
                                 out.deformation_rate_m_per_s.data(), out.hysteresis_state.data());
  return out;
}

template <class Model, class Config>
void PlantResiduals(const std::vector<PlantRecord>& records, const Config& config,
                    std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
  ValidateConfig(config);
  if (records.empty()) throw ConfigError("records", "no record given");
  const auto eff = EffectiveParameters<Model>(config, AnyCommand(records));
  const Model model = MakeModel<Model>(records, "records", config, eff, true, 0);
  ident_detail::ModelResiduals(model, eff, residuals, jacobian);
}

}  // namespace

std::vector<FitParameter> DefaultPlant1DofParameters() {
  return WithSuspension({MakeFitParameter("m_kg", 80.0, 1.0, 1000.0, true, 50.0, 20.0, 300.0)});
}

FitResult FitPlant1Dof(const std::vector<PlantRecord>& fit,
                       const std::vector<PlantRecord>& validation, const Plant1DofConfig& config,
                       const FitOptions& options) {
  return FitPlant<PlantModel>(fit, validation, config, options, "plant_1dof");
}

Plant1DofPrediction SimulatePlant1Dof(const PlantRecord& record, const Plant1DofConfig& config,
                                      const std::vector<double>& values,
                                      const PlantInitialState& initial) {
  return SimulatePlant<PlantModel>(record, config, values, initial);
}

void Plant1DofResiduals(const std::vector<PlantRecord>& records, const Plant1DofConfig& config,
                        std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
  PlantResiduals<PlantModel>(records, config, residuals, jacobian);
}

std::vector<FitParameter> DefaultPlant2DofParameters() {
  return WithSuspension({
      MakeFitParameter("m_s_kg", 15.0, 0.1, 500.0, false, 10.0, 3.0, 60.0),
      MakeFitParameter("m_d_kg", 65.0, 1.0, 500.0, true, 50.0, 20.0, 200.0),
      MakeFitParameter("k_d_N_per_m", 50000.0, 0.0, 1e7, false, 1e4, 5e3, 5e5),
      MakeFitParameter("c_d_N_s_per_m", 800.0, 0.0, 1e5, false, 100.0, 50.0, 5000.0),
  });
}

FitResult FitPlant2Dof(const std::vector<PlantRecord>& fit,
                       const std::vector<PlantRecord>& validation, const Plant2DofConfig& config,
                       const FitOptions& options) {
  return FitPlant<Plant2DofModel>(fit, validation, config, options, "plant_2dof");
}

Plant1DofPrediction SimulatePlant2Dof(const PlantRecord& record, const Plant2DofConfig& config,
                                      const std::vector<double>& values,
                                      const PlantInitialState& initial) {
  return SimulatePlant<Plant2DofModel>(record, config, values, initial);
}

void Plant2DofResiduals(const std::vector<PlantRecord>& records, const Plant2DofConfig& config,
                        std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
  PlantResiduals<Plant2DofModel>(records, config, residuals, jacobian);
}

}  // namespace activeseat
