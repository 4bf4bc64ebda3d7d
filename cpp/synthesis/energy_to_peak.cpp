#include "synthesis/energy_to_peak.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "common/config_error.hpp"
#include "synthesis/augmented_system.hpp"

namespace activeseat {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- method of steps with RK4 -----------------------------------------------------------------

// Fixed-step RK4 for ẋ = A0 x + A1 x(t − mh) + g(t) with zero history on [−mh, 0) and a ring
// buffer of the last m + 2 grid states and their one-sided derivatives: the delayed state on step
// k is the cubic Hermite interpolant of (x, f⁺) at t_{k−m} and (x, f⁻) at t_{k−m+1}. m = 0 means
// no delayed term (the caller folds A1 into A0). Dim is the state size (Eigen::Dynamic or fixed
// 4 for the seat, which avoids the dynamic-size overhead of 4×4 products).
template <int Dim>
class MethodOfSteps {
 public:
  using Mat = Eigen::Matrix<double, Dim, Dim>;
  using Vec = Eigen::Matrix<double, Dim, 1>;

  MethodOfSteps(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1, int m, double h)
      : A0_(A0), A1_(A1), m_(m), h_(h), n_(A0.rows()), size_(m + 2) {
    xs_.resize(n_, size_);
    fp_.resize(n_, size_);
    fm_.resize(n_, size_);
    for (Vec* v : {&x_, &xprev_, &k1_, &k2_, &k3_, &k4_, &X2_, &X3_, &X4_, &d0_, &dm_, &d1_})
      v->setZero(n_);
  }

  void Reset(const Vec& x0) {
    k_ = 0;
    x_ = x0;
    xs_.col(0) = x0;
    d0_.setZero();
    dm_.setZero();
    d1_.setZero();
  }

  // One step from t_k; g0, gm, g1 the forcing at t_k⁺, t_k + h/2, t_{k+1}⁻ (nullptr = zero).
  void Step(const Vec* g0, const Vec* gm, const Vec* g1) {
    const int j = k_ - m_;
    const bool delayed = m_ > 0 && j >= 0;
    if (delayed) {
      const int a = j % size_, b = (j + 1) % size_;
      d0_ = xs_.col(a);
      d1_ = xs_.col(b);
      dm_ = 0.5 * (d0_ + d1_) + (h_ / 8.0) * (fp_.col(a) - fm_.col(b));
    } else {
      d0_.setZero();
      dm_.setZero();
      d1_.setZero();
    }
    const int cur = k_ % size_, nxt = (k_ + 1) % size_;
    xprev_ = x_;
    Eval(x_, d0_, g0, k1_, delayed);
    fp_.col(cur) = k1_;
    X2_ = x_ + (0.5 * h_) * k1_;
    Eval(X2_, dm_, gm, k2_, delayed);
    X3_ = x_ + (0.5 * h_) * k2_;
    Eval(X3_, dm_, gm, k3_, delayed);
    X4_ = x_ + h_ * k3_;
    Eval(X4_, d1_, g1, k4_, delayed);
    x_ += (h_ / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    xs_.col(nxt) = x_;
    Eval(x_, d1_, g1, k4_, delayed);  // f⁻ at t_{k+1} (k4 is no longer needed)
    fm_.col(nxt) = k4_;
    ++k_;
  }

  // The last step's stages (x_k, d0), (X2, dm), (X3, dm), (X4, d1) and its end (x_{k+1}, d1).
  const Vec& x() const { return x_; }
  const Vec& x_prev() const { return xprev_; }
  const Vec& X2() const { return X2_; }
  const Vec& X3() const { return X3_; }
  const Vec& X4() const { return X4_; }
  const Vec& d0() const { return d0_; }
  const Vec& dm() const { return dm_; }
  const Vec& d1() const { return d1_; }

 private:
  void Eval(const Vec& x, const Vec& d, const Vec* g, Vec& out, bool delayed) const {
    out.noalias() = A0_ * x;
    if (delayed) out.noalias() += A1_ * d;
    if (g) out += *g;
  }

  Mat A0_, A1_;
  int m_;
  double h_;
  Eigen::Index n_;
  int size_;
  int k_ = 0;
  Eigen::Matrix<double, Dim, Eigen::Dynamic> xs_, fp_, fm_;
  Vec x_, xprev_, k1_, k2_, k3_, k4_, X2_, X3_, X4_, d0_, dm_, d1_;
};

struct ImpulseRun {
  Eigen::VectorXd energy;  // per output row, summed over the input channels
  Eigen::VectorXd tail;    // energy in the steps k ≥ 0.9 N
  // plus[i][j](k), minus[i][j](k): output i for an impulse on channel j at t = k h, right and
  // left limits (they differ at t = lτ when C1 ≠ 0; minus(0) is unused), if stored.
  std::vector<std::vector<Eigen::VectorXd>> plus, minus;
};

// The peak-output rows C0, C1 (C1 empty = zero) with the state dimension fixed.
template <int Dim>
struct OutputMap {
  Eigen::Matrix<double, Eigen::Dynamic, Dim> C0, C1;
  bool has_c1 = false;
  template <class V>
  void operator()(const V& x, const V& d, Eigen::VectorXd& y) const {
    y.noalias() = C0 * x;
    if (has_c1) y.noalias() += C1 * d;
  }
};

template <int Dim>
ImpulseRun RunImpulses(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1,
                       const Eigen::MatrixXd& E, const OutputMap<Dim>& out_map, int m, double h,
                       long steps, bool store) {
  using Vec = typename MethodOfSteps<Dim>::Vec;
  const Eigen::Index p = out_map.C0.rows(), nw = E.cols();
  OutputMap<Dim> y_of = out_map;
  y_of.has_c1 = out_map.has_c1 && m > 0;
  ImpulseRun run;
  run.energy = Eigen::VectorXd::Zero(p);
  run.tail = Eigen::VectorXd::Zero(p);
  if (store) {
    run.plus.assign(p, std::vector<Eigen::VectorXd>(nw));
    run.minus.assign(p, std::vector<Eigen::VectorXd>(nw));
  }
  MethodOfSteps<Dim> ms(A0, A1, m, h);
  Eigen::VectorXd y1(p), y2(p), y3(p), y4(p), de(p);
  const long tail_start = static_cast<long>(std::floor(0.9 * steps));
  for (Eigen::Index j = 0; j < nw; ++j) {
    ms.Reset(Vec(E.col(j)));
    if (store) {
      for (Eigen::Index i = 0; i < p; ++i) {
        run.plus[i][j].resize(steps + 1);
        run.minus[i][j].resize(steps + 1);
      }
    }
    for (long k = 0; k < steps; ++k) {
      ms.Step(nullptr, nullptr, nullptr);
      y_of(ms.x_prev(), ms.d0(), y1);
      y_of(ms.X2(), ms.dm(), y2);
      y_of(ms.X3(), ms.dm(), y3);
      y_of(ms.X4(), ms.d1(), y4);
      de = (h / 6.0) * (y1.array().square() + 2.0 * y2.array().square() +
                        2.0 * y3.array().square() + y4.array().square())
                           .matrix();
      run.energy += de;
      if (k >= tail_start) run.tail += de;
      if (store) {
        // y1 is y(t_k⁺) of this step (at k = 0 with zero history); y(t_{k+1}⁻) uses the delayed
        // end value d1. The right limit at t_{k+1} comes from the next step (the last point
        // keeps the left limit).
        for (Eigen::Index i = 0; i < p; ++i) run.plus[i][j](k) = y1(i);
        if (k == 0)
          for (Eigen::Index i = 0; i < p; ++i) run.minus[i][j](0) = y1(i);
        y_of(ms.x(), ms.d1(), y1);
        for (Eigen::Index i = 0; i < p; ++i) run.minus[i][j](k + 1) = run.plus[i][j](k + 1) = y1(i);
      }
    }
  }
  return run;
}

// Worst-case input for output i: w(t) = c·h_iᵀ(T − t) on [0, T], c = sqrt(energy)/‖h_i‖₂,
// simulated with step h on the h/2 samples of `fine` (2N + 1 points); returns max_t |y_i(t)|.
template <int Dim>
Eigen::VectorXd SimulateWorstCase(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1,
                                  const Eigen::MatrixXd& E, const OutputMap<Dim>& out_map, int m,
                                  double h, long N, const ImpulseRun& fine, double energy) {
  using Vec = typename MethodOfSteps<Dim>::Vec;
  const Eigen::Index p = out_map.C0.rows(), nw = E.cols(), n = A0.rows();
  OutputMap<Dim> y_of = out_map;
  y_of.has_c1 = out_map.has_c1 && m > 0;
  MethodOfSteps<Dim> ms(A0, A1, m, h);
  Eigen::VectorXd w(nw), y(p);
  Vec g0 = Vec::Zero(n), gm = Vec::Zero(n), g1 = Vec::Zero(n);
  // On step k (t_k → t_k + h), w(t_k⁺) = c h((T − t_k)⁻) and w(t_{k+1}⁻) = c h((T − t_{k+1})⁺).
  auto forcing = [&](Eigen::Index i, long sample, bool left, double c, Vec& g) {
    const auto& src = left ? fine.minus : fine.plus;
    for (Eigen::Index j = 0; j < nw; ++j) w(j) = c * src[i][j](sample);
    g.noalias() = E * w;
  };
  Eigen::VectorXd peaks(p);
  for (Eigen::Index i = 0; i < p; ++i) {
    if (!(fine.energy(i) > 0.0)) {
      peaks(i) = 0.0;
      continue;
    }
    const double c = std::sqrt(energy / fine.energy(i));
    ms.Reset(Vec::Zero(n));
    double peak = 0.0;
    for (long k = 0; k < N; ++k) {
      forcing(i, 2 * N - 2 * k, /*left=*/true, c, g0);
      forcing(i, 2 * N - 2 * k - 1, /*left=*/true, c, gm);
      forcing(i, 2 * N - 2 * k - 2, /*left=*/false, c, g1);
      ms.Step(&g0, &gm, &g1);
      y_of(ms.x(), ms.d1(), y);
      peak = std::max(peak, std::abs(y(i)));
    }
    peaks(i) = peak;
  }
  return peaks;
}

double SpectralRadius(const Eigen::MatrixXd& A) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

// DelayEnergyToPeak after validation, with the state dimension fixed (4) or dynamic.
template <int Dim>
EnergyToPeakResult EnergyToPeakImpl(const DelaySystem& sys, double tau_s, double energy,
                                    double decay_rate_per_s, const EnergyToPeakOptions& o) {
  const bool auto_horizon = o.horizon_s == 0.0;
  // τ = 0: fold the delayed terms into A0, C0.
  const bool delayed = tau_s > 0.0;
  const Eigen::MatrixXd A0 = delayed ? sys.A0 : Eigen::MatrixXd(sys.A0 + sys.A1);
  OutputMap<Dim> y_of;
  y_of.C0 = sys.C0;
  if (sys.C1.size() > 0) {
    if (delayed) {
      y_of.C1 = sys.C1;
      y_of.has_c1 = true;
    } else {
      y_of.C0 += sys.C1;
    }
  }
  const Eigen::Index p = sys.C0.rows();

  double h_max = o.max_step_s;
  const double rho = SpectralRadius(A0);
  if (rho > 0.0) h_max = std::min(h_max, 0.2 / rho);
  int m = delayed ? static_cast<int>(std::ceil(tau_s / h_max - 1e-9)) : 0;
  if (delayed) m = std::max(m, 1);
  double h = delayed ? tau_s / m : h_max;
  double T = auto_horizon
                 ? std::clamp(o.decay_horizon / decay_rate_per_s, o.min_horizon_s, o.max_horizon_s)
                 : o.horizon_s;

  EnergyToPeakResult out;
  ImpulseRun fine;
  long steps_coarse = 0;
  for (int attempt = 0;; ++attempt) {
    steps_coarse = std::max(static_cast<long>(std::ceil(T / h - 1e-9)), 10L);
    const ImpulseRun coarse =
        RunImpulses<Dim>(A0, sys.A1, sys.E, y_of, m, h, steps_coarse, /*store=*/false);
    fine = RunImpulses<Dim>(A0, sys.A1, sys.E, y_of, 2 * m, 0.5 * h, 2 * steps_coarse,
                            /*store=*/o.simulate_worst_case);
    out.peak = (energy * fine.energy).cwiseSqrt();
    const Eigen::VectorXd gc = (energy * coarse.energy).cwiseSqrt();
    out.discrepancy = 0.0;
    out.tail_fraction = 0.0;
    for (Eigen::Index i = 0; i < p; ++i) {
      const double g = out.peak(i);
      if (g > 0.0) {
        out.discrepancy = std::max(out.discrepancy, std::abs(gc(i) - g) / g);
        out.tail_fraction = std::max(out.tail_fraction, fine.tail(i) / fine.energy(i));
      }
    }
    if (!std::isfinite(out.discrepancy) || !std::isfinite(out.tail_fraction)) {
      out.discrepancy = kInf;
      out.tail_fraction = kInf;
    }
    out.step_s = 0.5 * h;
    out.horizon_s = steps_coarse * h;
    const bool step_ok = out.discrepancy <= o.tolerance;
    const bool tail_ok = out.tail_fraction <= o.tolerance;
    out.converged = step_ok && tail_ok;
    if (out.converged || attempt >= o.max_refinements) break;
    const bool can_extend = !tail_ok && auto_horizon && T < o.max_horizon_s;
    if (!step_ok) {
      h *= 0.5;
      if (delayed) m *= 2;
    }
    if (can_extend) T = std::min(2.0 * T, o.max_horizon_s);
    if (step_ok && !can_extend) break;  // nothing left to refine
  }

  out.simulated_peak = Eigen::VectorXd::Constant(p, kNaN);
  if (o.simulate_worst_case)
    out.simulated_peak =
        SimulateWorstCase<Dim>(A0, sys.A1, sys.E, y_of, m, h, steps_coarse, fine, energy);
  return out;
}

}  // namespace

void Validate(const EnergyToPeakOptions& s, const std::string& prefix) {
  RequirePositive(prefix + ".max_step_s", s.max_step_s);
  RequireNonNegative(prefix + ".horizon_s", s.horizon_s);
  RequirePositive(prefix + ".decay_horizon", s.decay_horizon);
  RequirePositive(prefix + ".min_horizon_s", s.min_horizon_s);
  RequirePositive(prefix + ".max_horizon_s", s.max_horizon_s);
  if (s.max_horizon_s < s.min_horizon_s)
    throw ConfigError(prefix + ".max_horizon_s",
                      "= " + FormatValue(s.max_horizon_s) +
                          " (must be >= min_horizon_s = " + FormatValue(s.min_horizon_s) + ")");
  RequirePositive(prefix + ".tolerance", s.tolerance);
  RequireAtLeast(prefix + ".max_refinements", s.max_refinements, 0);
}

EnergyToPeakResult DelayEnergyToPeak(const DelaySystem& sys, double tau_s, double energy,
                                     double decay_rate_per_s, const EnergyToPeakOptions& o) {
  Validate(sys);
  RequireNonNegative("tau_s", tau_s);
  RequirePositive("energy", energy);
  Validate(o);
  if (sys.F.size() > 0 && sys.F.cwiseAbs().maxCoeff() > 0.0)
    throw ConfigError("F", "must be zero (a feed-through makes the energy-to-peak gain unbounded)");
  if (o.horizon_s == 0.0) RequirePositive("decay_rate_per_s", decay_rate_per_s);
  if (sys.A0.rows() == kAugmentedStateDim)
    return EnergyToPeakImpl<kAugmentedStateDim>(sys, tau_s, energy, decay_rate_per_s, o);
  return EnergyToPeakImpl<Eigen::Dynamic>(sys, tau_s, energy, decay_rate_per_s, o);
}

}  // namespace activeseat
