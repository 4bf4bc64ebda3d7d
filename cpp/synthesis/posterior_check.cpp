#include "synthesis/posterior_check.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

using Clock = std::chrono::steady_clock;
using cd = std::complex<double>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

void RequireMatrix(const std::string& field, const Eigen::MatrixXd& M, Eigen::Index rows,
                   Eigen::Index cols) {
  if (M.rows() != rows || M.cols() != cols)
    throw ConfigError(field, "has size " + std::to_string(M.rows()) + "x" +
                                 std::to_string(M.cols()) + " (expected " + std::to_string(rows) +
                                 "x" + std::to_string(cols) + ")");
  if (!M.allFinite()) throw ConfigError(field, "has non-finite entries");
}

void RequireSquare(const std::string& field, const Eigen::MatrixXd& M) {
  if (M.rows() == 0 || M.rows() != M.cols())
    throw ConfigError(field, "must be square and non-empty (is " + std::to_string(M.rows()) + "x" +
                                 std::to_string(M.cols()) + ")");
  if (!M.allFinite()) throw ConfigError(field, "has non-finite entries");
}

void RequireAtLeast(const std::string& field, int value, int lo) {
  if (value < lo)
    throw ConfigError(field,
                      "= " + std::to_string(value) + " (must be >= " + std::to_string(lo) + ")");
}

// ---- Chebyshev collocation of the infinitesimal generator ------------------------------------

// Chebyshev points x_j = cos(πj/N) and the differentiation matrix (Trefethen, Spectral Methods in
// MATLAB, cheb.m), j = 0 … N.
Eigen::MatrixXd ChebyshevDifferentiation(int N) {
  Eigen::VectorXd x(N + 1), c(N + 1);
  for (int j = 0; j <= N; ++j) {
    x(j) = std::cos(M_PI * j / N);
    c(j) = ((j == 0 || j == N) ? 2.0 : 1.0) * ((j % 2 == 0) ? 1.0 : -1.0);
  }
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(N + 1, N + 1);
  for (int i = 0; i <= N; ++i) {
    double row = 0.0;
    for (int j = 0; j <= N; ++j) {
      if (i == j) continue;
      D(i, j) = (c(i) / c(j)) / (x(i) - x(j));
      row += D(i, j);
    }
    D(i, i) = -row;  // negative sum trick: exact derivative of constants
  }
  return D;
}

// Eigenvalues of the collocated generator on [−τ, 0]: θ_j = τ(x_j − 1)/2, node 0 is θ = 0 (the
// ODE row A0 x(0) + A1 x(−τ)), nodes 1 … N carry dφ/dθ.
Eigen::VectorXcd GeneratorEigenvalues(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1,
                                      double tau, int N) {
  const Eigen::Index n = A0.rows();
  const Eigen::MatrixXd D = ChebyshevDifferentiation(N) * (2.0 / tau);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n * (N + 1), n * (N + 1));
  M.topLeftCorner(n, n) = A0;
  M.block(0, n * N, n, n) += A1;
  for (int i = 1; i <= N; ++i)
    for (int j = 0; j <= N; ++j)
      if (D(i, j) != 0.0) M.block(n * i, n * j, n, n).diagonal().setConstant(D(i, j));
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, /*computeEigenvectors=*/false).eigenvalues();
}

cd Rightmost(const Eigen::VectorXcd& ev) {
  Eigen::Index k = 0;
  for (Eigen::Index i = 1; i < ev.size(); ++i)
    if (ev(i).real() > ev(k).real() ||
        (ev(i).real() == ev(k).real() && ev(i).imag() > ev(k).imag()))
      k = i;
  const cd r = ev(k);
  return r.imag() < 0.0 ? std::conj(r) : r;
}

Eigen::MatrixXcd CharacteristicMatrix(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1,
                                      double tau, cd s) {
  const Eigen::Index n = A0.rows();
  Eigen::MatrixXcd M = -A0.cast<cd>() - std::exp(-s * tau) * A1.cast<cd>();
  M.diagonal().array() += s;
  (void)n;
  return M;
}

double SmallestSingularValue(const Eigen::MatrixXcd& M) {
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues().minCoeff();
}

// Newton on det M(s) = 0: s ← s − 1/tr(M⁻¹ M'), M' = I + τ A1 e^{−sτ}. Returns true on
// convergence (|Δs| ≤ 1e-13·max(1, |s|)).
bool NewtonRoot(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1, double tau, cd& s) {
  const Eigen::Index n = A0.rows();
  for (int it = 0; it < 40; ++it) {
    const Eigen::MatrixXcd M = CharacteristicMatrix(A0, A1, tau, s);
    Eigen::MatrixXcd Md = (tau * std::exp(-s * tau)) * A1.cast<cd>();
    Md.diagonal().array() += 1.0;
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
    const cd t = lu.solve(Md).trace();
    if (!std::isfinite(t.real()) || !std::isfinite(t.imag()) || std::abs(t) == 0.0)
      return std::abs(lu.determinant()) == 0.0;  // exactly singular: s is a root
    const cd ds = 1.0 / t;
    s -= ds;
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag())) return false;
    if (std::abs(ds) <= 1e-13 * std::max(1.0, std::abs(s))) return true;
  }
  (void)n;
  return false;
}

// ---- frequency response ----------------------------------------------------------------------

// G(jω) for a fixed system, with the complex matrices converted once.
class FrequencyResponse {
 public:
  FrequencyResponse(const DelaySystem& sys, double tau)
      : tau_(tau),
        A0_(sys.A0.cast<cd>()),
        A1_(sys.A1.cast<cd>()),
        E_(sys.E.cast<cd>()),
        C0_(sys.C0.cast<cd>()),
        has_c1_(sys.C1.size() > 0),
        has_f_(sys.F.size() > 0) {
    if (has_c1_) C1_ = sys.C1.cast<cd>();
    if (has_f_) F_ = sys.F.cast<cd>();
  }

  double SigmaMax(double omega) {
    const cd lag = std::exp(cd(0.0, -omega * tau_));
    M_ = -A0_ - lag * A1_;
    M_.diagonal().array() += cd(0.0, omega);
    lu_.compute(M_);
    X_ = lu_.solve(E_);
    if (has_c1_)
      G_ = (C0_ + lag * C1_) * X_;
    else
      G_ = C0_ * X_;
    if (has_f_) G_ += F_;
    return SigmaMaxOf(G_);
  }

 private:
  static double SigmaMaxOf(const Eigen::MatrixXcd& G) {
    const bool tall = G.rows() >= G.cols();
    const Eigen::MatrixXcd H =
        tall ? Eigen::MatrixXcd(G.adjoint() * G) : Eigen::MatrixXcd(G * G.adjoint());
    if (H.rows() == 1) return std::sqrt(std::max(0.0, H(0, 0).real()));
    if (H.rows() == 2) {
      const double a = H(0, 0).real(), d = H(1, 1).real();
      const double b2 = std::norm(H(0, 1));
      const double half = 0.5 * (a - d);
      return std::sqrt(std::max(0.0, 0.5 * (a + d) + std::sqrt(half * half + b2)));
    }
    return Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
  }

  double tau_;
  Eigen::MatrixXcd A0_, A1_, E_, C0_, C1_, F_;
  bool has_c1_, has_f_;
  Eigen::MatrixXcd M_, X_, G_;
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu_;
};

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

bool InInterval(double v, const Interval& iv) {
  const double slack = 1e-12 * std::max({1.0, std::abs(iv.min), std::abs(iv.max)});
  return v >= iv.min - slack && v <= iv.max + slack;
}

std::string Fmt(double v) { return FormatValue(v); }

}  // namespace

// ---- validation ---------------------------------------------------------------------------------

void Validate(const DelaySystem& sys, bool need_io) {
  RequireSquare("A0", sys.A0);
  const Eigen::Index n = sys.A0.rows();
  RequireMatrix("A1", sys.A1, n, n);
  if (!need_io) return;
  if (sys.E.rows() != n || sys.E.cols() == 0)
    throw ConfigError("E", "has size " + std::to_string(sys.E.rows()) + "x" +
                               std::to_string(sys.E.cols()) + " (expected " + std::to_string(n) +
                               "xm, m >= 1)");
  RequireMatrix("E", sys.E, n, sys.E.cols());
  if (sys.C0.cols() != n || sys.C0.rows() == 0)
    throw ConfigError("C0", "has size " + std::to_string(sys.C0.rows()) + "x" +
                                std::to_string(sys.C0.cols()) + " (expected px" +
                                std::to_string(n) + ", p >= 1)");
  RequireMatrix("C0", sys.C0, sys.C0.rows(), n);
  if (sys.C1.size() > 0) RequireMatrix("C1", sys.C1, sys.C0.rows(), n);
  if (sys.F.size() > 0) RequireMatrix("F", sys.F, sys.C0.rows(), sys.E.cols());
}

void Validate(const PosteriorCheckOptions& o) {
  RequireAtLeast("options.tau_grid_points", o.tau_grid_points, 2);
  if (!std::isnan(o.gamma)) RequirePositive("options.gamma", o.gamma);
  if (!std::isnan(o.x_max_m)) RequirePositive("options.x_max_m", o.x_max_m);
  if (o.certified_spec) Validate(*o.certified_spec);
  RequireAtLeast("options.spectral.n_initial", o.spectral.n_initial, 2);
  RequireAtLeast("options.spectral.n_max", o.spectral.n_max, o.spectral.n_initial);
  RequirePositive("options.spectral.tolerance", o.spectral.tolerance);
  RequirePositive("options.sweep.omega_min_rad_per_s", o.sweep.omega_min_rad_per_s);
  RequirePositive("options.sweep.omega_max_rad_per_s", o.sweep.omega_max_rad_per_s);
  if (!(o.sweep.omega_max_rad_per_s > o.sweep.omega_min_rad_per_s))
    throw ConfigError("options.sweep.omega_max_rad_per_s",
                      "= " + Fmt(o.sweep.omega_max_rad_per_s) +
                          " (must be > omega_min = " + Fmt(o.sweep.omega_min_rad_per_s) + ")");
  RequireAtLeast("options.sweep.points", o.sweep.points, 3);
  RequireAtLeast("options.sweep.refine_peaks", o.sweep.refine_peaks, 1);
  RequirePositive("options.sweep.refine_tolerance", o.sweep.refine_tolerance);
  RequirePositive("options.peak.max_step_s", o.peak.max_step_s);
  RequireNonNegative("options.peak.horizon_s", o.peak.horizon_s);
  RequirePositive("options.peak.decay_horizon", o.peak.decay_horizon);
  RequirePositive("options.peak.min_horizon_s", o.peak.min_horizon_s);
  RequirePositive("options.peak.max_horizon_s", o.peak.max_horizon_s);
  if (o.peak.max_horizon_s < o.peak.min_horizon_s)
    throw ConfigError("options.peak.max_horizon_s",
                      "= " + Fmt(o.peak.max_horizon_s) +
                          " (must be >= min_horizon_s = " + Fmt(o.peak.min_horizon_s) + ")");
  RequirePositive("options.peak.tolerance", o.peak.tolerance);
  RequireAtLeast("options.peak.max_refinements", o.peak.max_refinements, 0);
}

namespace {
// The option sub-structs are validated through a PosteriorCheckOptions wrapper so that the field
// names are the same everywhere.
void ValidateSpectral(const SpectralOptions& s) {
  PosteriorCheckOptions o;
  o.spectral = s;
  Validate(o);
}
void ValidateSweep(const FrequencySweepOptions& s) {
  PosteriorCheckOptions o;
  o.sweep = s;
  Validate(o);
}
void ValidatePeak(const EnergyToPeakOptions& s) {
  PosteriorCheckOptions o;
  o.peak = s;
  Validate(o);
}
}  // namespace

const char* PosteriorStatusName(PosteriorStatus status) {
  switch (status) {
    case PosteriorStatus::kNotRun:
      return "not_run";
    case PosteriorStatus::kPassed:
      return "passed";
    case PosteriorStatus::kFailed:
      return "failed";
    case PosteriorStatus::kNotConverged:
      return "not_converged";
  }
  return "unknown";
}

// ---- 1. rightmost root --------------------------------------------------------------------------

RightmostRoot DelayRightmostRoot(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1, double tau_s,
                                 const SpectralOptions& options) {
  RequireSquare("A0", A0);
  RequireMatrix("A1", A1, A0.rows(), A0.rows());
  RequireNonNegative("tau_s", tau_s);
  ValidateSpectral(options);
  RightmostRoot out;
  if (tau_s == 0.0) {
    const Eigen::MatrixXd Acl = A0 + A1;
    out.root = Rightmost(Eigen::EigenSolver<Eigen::MatrixXd>(Acl, false).eigenvalues());
    out.real = out.root.real();
    out.n_used = 0;
    out.discrepancy = 0.0;
    out.converged = true;
    out.residual = SmallestSingularValue(CharacteristicMatrix(A0, A1, 0.0, out.root));
    return out;
  }
  int N = options.n_initial;
  cd prev = Rightmost(GeneratorEigenvalues(A0, A1, tau_s, N));
  cd cur = prev;
  while (true) {
    const int next = std::min(2 * N, options.n_max);
    if (next == N) break;  // n_max reached
    cur = Rightmost(GeneratorEigenvalues(A0, A1, tau_s, next));
    N = next;
    out.discrepancy = std::abs(cur.real() - prev.real());
    out.converged = out.discrepancy <= options.tolerance * std::max(1.0, std::abs(cur.real()));
    if (out.converged) break;
    prev = cur;
  }
  if (std::isnan(out.discrepancy)) {  // n_initial == n_max: no second collocation possible
    out.discrepancy = kNaN;
    out.converged = false;
  }
  out.n_used = N;
  out.root = cur;
  if (options.newton_refine) {
    cd s = cur;
    const double allowed =
        std::max(1e-4 * std::max(1.0, std::abs(cur)),
                 10.0 * (std::isfinite(out.discrepancy) ? out.discrepancy : 0.0));
    if (NewtonRoot(A0, A1, tau_s, s) && std::abs(s - cur) <= allowed) {
      out.root = s.imag() < 0.0 ? std::conj(s) : s;
      out.newton_refined = true;
    }
  }
  out.real = out.root.real();
  out.residual = SmallestSingularValue(CharacteristicMatrix(A0, A1, tau_s, out.root));
  return out;
}

// ---- 2. H∞ --------------------------------------------------------------------------------------

double DelaySigmaMax(const DelaySystem& sys, double tau_s, double omega_rad_per_s) {
  Validate(sys);
  RequireNonNegative("tau_s", tau_s);
  RequireFinite("omega_rad_per_s", omega_rad_per_s);
  return FrequencyResponse(sys, tau_s).SigmaMax(omega_rad_per_s);
}

HinfPeak DelayHinfNorm(const DelaySystem& sys, double tau_s, const FrequencySweepOptions& o) {
  Validate(sys);
  RequireNonNegative("tau_s", tau_s);
  ValidateSweep(o);
  FrequencyResponse fr(sys, tau_s);
  const int P = o.points;
  const double l0 = std::log(o.omega_min_rad_per_s), l1 = std::log(o.omega_max_rad_per_s);
  std::vector<double> lw(P), sv(P);
  for (int i = 0; i < P; ++i) {
    lw[i] = l0 + (l1 - l0) * i / (P - 1);
    sv[i] = fr.SigmaMax(std::exp(lw[i]));
  }
  HinfPeak best;
  best.norm = -1.0;
  for (int i = 0; i < P; ++i)
    if (!(sv[i] <= best.norm)) {  // also catches NaN
      best.norm = sv[i];
      best.omega_rad_per_s = std::exp(lw[i]);
    }
  // Local maxima of the sweep, largest first.
  std::vector<int> peaks;
  for (int i = 0; i < P; ++i) {
    const bool left = i == 0 || sv[i] >= sv[i - 1];
    const bool right = i == P - 1 || sv[i] >= sv[i + 1];
    if (left && right) peaks.push_back(i);
  }
  std::sort(peaks.begin(), peaks.end(), [&](int a, int b) { return sv[a] > sv[b]; });
  if (static_cast<int>(peaks.size()) > o.refine_peaks) peaks.resize(o.refine_peaks);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);  // 1/φ
  for (int i : peaks) {
    double a = lw[std::max(i - 1, 0)], b = lw[std::min(i + 1, P - 1)];
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = fr.SigmaMax(std::exp(c)), fd = fr.SigmaMax(std::exp(d));
    while (b - a > o.refine_tolerance) {
      if (fc >= fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - g * (b - a);
        fc = fr.SigmaMax(std::exp(c));
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + g * (b - a);
        fd = fr.SigmaMax(std::exp(d));
      }
    }
    const double lm = fc >= fd ? c : d, fm = std::max(fc, fd);
    if (fm > best.norm) {
      best.norm = fm;
      best.omega_rad_per_s = std::exp(lm);
    }
  }
  return best;
}

// ---- 3. energy-to-peak --------------------------------------------------------------------------

namespace {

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

EnergyToPeakResult DelayEnergyToPeak(const DelaySystem& sys, double tau_s, double energy,
                                     double decay_rate_per_s, const EnergyToPeakOptions& o) {
  Validate(sys);
  RequireNonNegative("tau_s", tau_s);
  RequirePositive("energy", energy);
  ValidatePeak(o);
  if (sys.F.size() > 0 && sys.F.cwiseAbs().maxCoeff() > 0.0)
    throw ConfigError("F", "must be zero (a feed-through makes the energy-to-peak gain unbounded)");
  if (o.horizon_s == 0.0) RequirePositive("decay_rate_per_s", decay_rate_per_s);
  if (sys.A0.rows() == kAugmentedStateDim)
    return EnergyToPeakImpl<kAugmentedStateDim>(sys, tau_s, energy, decay_rate_per_s, o);
  return EnergyToPeakImpl<Eigen::Dynamic>(sys, tau_s, energy, decay_rate_per_s, o);
}

// ---- the seat check -----------------------------------------------------------------------------

PosteriorCheckResult CheckPosterior(const Eigen::RowVector4d& K, const DesignSpec& spec,
                                    const PosteriorCheckOptions& options) {
  const auto t_start = Clock::now();
  for (int i = 0; i < 4; ++i) RequireFinite("K[" + std::to_string(i) + "]", K(i));
  Validate(spec);
  Validate(options);
  const std::vector<Vertex> vertices = EnumerateVertices(spec);
  const int nv = static_cast<int>(vertices.size());
  if (!options.covered.empty() && static_cast<int>(options.covered.size()) != nv)
    throw ConfigError("options.covered",
                      "has " + std::to_string(options.covered.size()) +
                          " flags (expected one per vertex: " + std::to_string(nv) + ")");

  PosteriorCheckResult res;
  res.K = K;
  res.gamma = options.gamma;
  res.u_max_V = UMax(spec);
  res.x_max_m = std::isnan(options.x_max_m) ? spec.x_max_m : options.x_max_m;
  const double tau_bar = spec.tau_bar_s;
  if (tau_bar == 0.0) {
    res.tau_grid_s = {0.0};
  } else {
    const int P = options.tau_grid_points;
    for (int k = 0; k < P; ++k)
      res.tau_grid_s.push_back(k == P - 1 ? tau_bar : tau_bar * k / (P - 1));
  }
  const int nt = static_cast<int>(res.tau_grid_s.size());
  std::vector<double> peak_taus = {tau_bar};
  if (options.peak_at_zero_delay && tau_bar > 0.0) peak_taus.push_back(0.0);

  std::optional<Interval> cert_rho;
  if (options.certified_spec) cert_rho = RhoBounds(*options.certified_spec);

  const Eigen::RowVector4d Ks = ScaleGain(K, spec);
  const bool have_gamma = !std::isnan(options.gamma);
  res.all_stable = true;
  res.within_limits = true;
  res.all_converged = true;
  res.hinf_within_gamma = have_gamma;
  res.max_real = -kInf;
  res.max_hinf = 0.0;
  res.max_hinf_covered = have_gamma ? 0.0 : kNaN;
  res.max_u_peak_V = 0.0;
  res.max_x_peak_m = 0.0;
  std::vector<std::string> issues;
  auto note = [&](const std::string& s) {
    if (issues.size() < 6) issues.push_back(s);
  };

  for (int iv = 0; iv < nv; ++iv) {
    const Vertex& v = vertices[iv];
    PosteriorVertexResult vr;
    vr.point = v.point;
    vr.m_d_kg = v.m_d_kg;
    if (!options.covered.empty()) {
      vr.covered = options.covered[iv];
    } else if (options.certified_spec) {
      const DesignSpec& c = *options.certified_spec;
      vr.covered = InInterval(v.point.rho, *cert_rho) && InInterval(v.m_d_kg, c.m_d_kg) &&
                   InInterval(v.point.k_s_N_per_m, c.k_s_N_per_m) &&
                   InInterval(v.point.c_s_N_s_per_m, c.c_s_N_s_per_m) &&
                   InInterval(v.point.k_u_N_per_V, c.k_u_N_per_V);
    } else {
      vr.covered = true;
    }
    if (vr.covered) ++res.covered_count;
    const AugmentedSystem& s = v.scaled;
    const Eigen::MatrixXd A1 = s.B * Ks;
    const std::string tag = "vertex " + std::to_string(iv);

    // (1) stability on the τ grid.
    auto t0 = Clock::now();
    vr.converged = true;
    vr.max_real = -kInf;
    for (double tau : res.tau_grid_s) {
      RightmostRoot r = DelayRightmostRoot(s.A, A1, tau, options.spectral);
      vr.max_real = std::max(vr.max_real, r.real);
      vr.converged = vr.converged && r.converged;
      if (!r.converged) note(tag + ": spectral method not converged at tau = " + Fmt(tau));
      vr.roots.push_back(r);
    }
    vr.stable = vr.max_real < 0.0;
    if (!vr.stable) {
      double tau_worst = res.tau_grid_s[0];
      for (int k = 0; k < nt; ++k)
        if (vr.roots[k].real >= 0.0) {
          tau_worst = res.tau_grid_s[k];
          break;
        }
      note(tag + " unstable: Re(lambda) = " + Fmt(vr.max_real) +
           " 1/s (first at tau = " + Fmt(tau_worst) + " s)");
    }
    res.stability_time_s += Seconds(t0);

    // (2) H∞ with the exact delay.
    t0 = Clock::now();
    vr.hinf_per_tau.assign(nt, kNaN);
    if (vr.stable) {
      DelaySystem hs;
      hs.A0 = s.A;
      hs.A1 = A1;
      hs.E = s.E;
      hs.C0 = s.C;
      hs.C1 = s.D * Ks;
      hs.F = s.F;
      vr.hinf = -1.0;
      for (int k = 0; k < nt; ++k) {
        if (!options.hinf_on_tau_grid && k != nt - 1) continue;
        const HinfPeak hp = DelayHinfNorm(hs, res.tau_grid_s[k], options.sweep);
        vr.hinf_per_tau[k] = hp.norm;
        if (hp.norm > vr.hinf) {
          vr.hinf = hp.norm;
          vr.hinf_omega_rad_per_s = hp.omega_rad_per_s;
          vr.hinf_tau_s = res.tau_grid_s[k];
        }
      }
    } else {
      vr.hinf = kInf;
    }
    res.max_hinf = std::max(res.max_hinf, vr.hinf);
    if (vr.covered && have_gamma) {
      res.max_hinf_covered = std::max(res.max_hinf_covered, vr.hinf);
      if (!(vr.hinf <= options.gamma)) {
        res.hinf_within_gamma = false;
        if (vr.stable)
          note(tag + " (covered): ||T||inf = " + Fmt(vr.hinf) + " > gamma = " + Fmt(options.gamma) +
               " at omega = " + Fmt(vr.hinf_omega_rad_per_s) +
               " rad/s, tau = " + Fmt(vr.hinf_tau_s) + " s");
      }
    }
    res.hinf_time_s += Seconds(t0);

    // (3) worst-case peaks.
    t0 = Clock::now();
    if (vr.stable) {
      DelaySystem ps;
      ps.A0 = s.A;
      ps.A1 = A1;
      ps.E = s.E;
      ps.C0.resize(2, 4);
      ps.C0.row(0) = Ks;
      ps.C0.row(1) = s.C_x;
      vr.u_peak_V = 0.0;
      vr.x_peak_m = 0.0;
      for (double tau : peak_taus) {
        const int k = tau == 0.0 ? 0 : nt - 1;  // τ = 0 and τ̄ are the ends of the grid
        const double alpha = -vr.roots[k].real;
        const EnergyToPeakResult e = DelayEnergyToPeak(ps, tau, spec.w_max, alpha, options.peak);
        PosteriorPeak pk;
        pk.tau_s = tau;
        pk.u_peak_V = e.peak(0);
        pk.x_peak_m = e.peak(1);
        pk.u_peak_simulated_V = e.simulated_peak(0);
        pk.x_peak_simulated_m = e.simulated_peak(1);
        pk.step_s = e.step_s;
        pk.horizon_s = e.horizon_s;
        pk.discrepancy = e.discrepancy;
        pk.converged = e.converged;
        if (!e.converged)
          note(tag + ": energy-to-peak not converged at tau = " + Fmt(tau) + " s (discrepancy " +
               Fmt(e.discrepancy) + ", tail " + Fmt(e.tail_fraction) + ")");
        vr.converged = vr.converged && e.converged;
        vr.u_peak_V = std::max(vr.u_peak_V, pk.u_peak_V);
        vr.x_peak_m = std::max(vr.x_peak_m, pk.x_peak_m);
        vr.peaks.push_back(pk);
      }
    } else {
      vr.u_peak_V = kInf;
      vr.x_peak_m = kInf;
    }
    vr.within_limits = vr.u_peak_V <= res.u_max_V && vr.x_peak_m <= res.x_max_m;
    if (!vr.within_limits && vr.stable)
      note(tag + ": worst-case |u| = " + Fmt(vr.u_peak_V) + " V (u_max " + Fmt(res.u_max_V) +
           "), |x| = " + Fmt(vr.x_peak_m) + " m (x_max " + Fmt(res.x_max_m) + ")");
    res.peak_time_s += Seconds(t0);

    res.all_stable = res.all_stable && vr.stable;
    res.within_limits = res.within_limits && vr.within_limits;
    res.all_converged = res.all_converged && vr.converged;
    res.max_real = std::max(res.max_real, vr.max_real);
    res.max_u_peak_V = std::max(res.max_u_peak_V, vr.u_peak_V);
    res.max_x_peak_m = std::max(res.max_x_peak_m, vr.x_peak_m);
    res.vertices.push_back(std::move(vr));
  }

  const bool failed =
      !res.all_stable || !res.within_limits || (have_gamma && !res.hinf_within_gamma);
  res.status = failed               ? PosteriorStatus::kFailed
               : !res.all_converged ? PosteriorStatus::kNotConverged
                                    : PosteriorStatus::kPassed;
  std::ostringstream msg;
  msg << PosteriorStatusName(res.status) << ": " << nv << " vertices, " << nt << " delays in [0, "
      << Fmt(tau_bar) << "] s; max Re(lambda) = " << Fmt(res.max_real)
      << " 1/s; max ||T||inf = " << Fmt(res.max_hinf);
  if (have_gamma)
    msg << " (covered " << res.covered_count << ": " << Fmt(res.max_hinf_covered) << " vs gamma "
        << Fmt(options.gamma) << ")";
  else
    msg << " (no gamma given)";
  msg << "; worst-case |u| " << Fmt(res.max_u_peak_V) << " V (u_max " << Fmt(res.u_max_V)
      << "), |x| " << Fmt(res.max_x_peak_m) << " m (x_max " << Fmt(res.x_max_m) << ")";
  for (const auto& s : issues) msg << "; " << s;
  res.message = msg.str();
  res.elapsed_s = Seconds(t_start);
  return res;
}

}  // namespace activeseat
