#include "synthesis/delay_spectrum.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

using cd = std::complex<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

}  // namespace

void Validate(const SpectralOptions& s, const std::string& prefix) {
  RequireAtLeast(prefix + ".n_initial", s.n_initial, 2);
  RequireAtLeast(prefix + ".n_max", s.n_max, s.n_initial);
  RequirePositive(prefix + ".tolerance", s.tolerance);
}

void Validate(const FrequencySweepOptions& s, const std::string& prefix) {
  RequirePositive(prefix + ".omega_min_rad_per_s", s.omega_min_rad_per_s);
  RequirePositive(prefix + ".omega_max_rad_per_s", s.omega_max_rad_per_s);
  if (!(s.omega_max_rad_per_s > s.omega_min_rad_per_s))
    throw ConfigError(prefix + ".omega_max_rad_per_s",
                      "= " + FormatValue(s.omega_max_rad_per_s) +
                          " (must be > omega_min = " + FormatValue(s.omega_min_rad_per_s) + ")");
  RequireAtLeast(prefix + ".points", s.points, 3);
  RequireAtLeast(prefix + ".refine_peaks", s.refine_peaks, 1);
  RequirePositive(prefix + ".refine_tolerance", s.refine_tolerance);
}

// ---- 1. rightmost root --------------------------------------------------------------------------

RightmostRoot DelayRightmostRoot(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1, double tau_s,
                                 const SpectralOptions& options) {
  Validate(DelaySystem{A0, A1, {}, {}, {}, {}}, /*need_io=*/false);
  RequireNonNegative("tau_s", tau_s);
  Validate(options);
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
  Validate(o);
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

}  // namespace activeseat
