// Spectral and frequency-domain numerics of a retarded system (delay_system.hpp): the rightmost
// characteristic root (Chebyshev collocation of the infinitesimal generator, Newton-refined) and
// the H∞ norm with the exact delay (log sweep plus golden section); math.md §2.5, §3.3.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <limits>
#include <string>

#include "synthesis/delay_system.hpp"

namespace activeseat {

// ---- 1. Rightmost characteristic root -------------------------------------------------------

/// Options of DelayRightmostRoot.
struct SpectralOptions {
  /// N of the first Chebyshev collocation (N + 1 nodes on [−τ, 0], matrix n(N+1)), >= 2. [A] 8
  /// (enough for |λ|τ of a few; the doubling check and Newton take care of the rest).
  int n_initial = 8;
  /// Largest N tried when the rightmost real part has not converged (N doubles), >= n_initial.
  /// [A] 128.
  int n_max = 128;
  /// Convergence: |Re λ(2N) − Re λ(N)| ≤ tolerance·max(1, |Re λ(2N)|), > 0. [A] 1e-6 (as the
  /// Python reference tests/python/lmi_reference.py).
  double tolerance = 1e-6;
  /// Refine the rightmost root by Newton on det(sI − A0 − A1 e^{−sτ}) = 0. [A] true.
  bool newton_refine = true;
};

/// The rightmost characteristic root of ẋ = A0 x + A1 x(t − τ).
struct RightmostRoot {
  /// The root (Im ≥ 0 of a conjugate pair); Newton-refined when newton_refined.
  std::complex<double> root{std::numeric_limits<double>::quiet_NaN(), 0.0};
  double real = std::numeric_limits<double>::quiet_NaN();  ///< Re root [1/s]
  int n_used = 0;  ///< N of the last (largest) collocation computed
  /// |Re λ(N_last) − Re λ(N_previous)| of the spectral estimates [1/s] (0 for τ = 0: exact).
  double discrepancy = std::numeric_limits<double>::quiet_NaN();
  bool converged = false;       ///< discrepancy within tolerance (always true for τ = 0)
  bool newton_refined = false;  ///< Newton converged near the spectral estimate
  /// σ_min(sI − A0 − A1 e^{−sτ}) at the returned root (0 at an exact root).
  double residual = std::numeric_limits<double>::quiet_NaN();
};

/// Rightmost root of the retarded system ẋ = A0 x + A1 x(t − τ), τ ≥ 0: eigenvalues (Eigen) of the
/// Chebyshev collocation of the infinitesimal generator on [−τ, 0] (Breda, Maset, Vermiglio
/// 2005), N, 2N, 4N, … up to n_max until the rightmost real part agrees to the tolerance, then
/// optionally Newton on det(sI − A0 − A1 e^{−sτ}) with f'/f = tr(M⁻¹ M'), M' = I + τ A1 e^{−sτ}.
/// τ = 0: eigenvalues of A0 + A1. Throws ConfigError for bad matrices, τ < 0 or bad options.
RightmostRoot DelayRightmostRoot(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& A1, double tau_s,
                                 const SpectralOptions& options = {});

// ---- 2. H∞ norm with the exact delay ---------------------------------------------------------

/// Options of DelayHinfNorm.
struct FrequencySweepOptions {
  /// Sweep range [rad/s], 0 < omega_min < omega_max. [A] 1e-2 … 1e4 (as the Python reference):
  /// below 1e-2 rad/s the seat loop is at its DC value, above 1e4 rad/s (1.6 kHz) the strictly
  /// proper loop has rolled off by orders of magnitude.
  double omega_min_rad_per_s = 1e-2;
  double omega_max_rad_per_s = 1e4;  ///< upper end of the sweep [rad/s]
  /// Log-spaced sweep points, >= 3. [A] 1200 (200 per decade).
  int points = 1200;
  /// Local maxima of the sweep refined by golden section (largest first), >= 1. [A] 3.
  int refine_peaks = 3;
  /// Golden-section stop: bracket width in ln ω below this, > 0. [A] 1e-10.
  double refine_tolerance = 1e-10;
};

/// Peak of σ_max(G(jω)) with the frequency where it is attained.
struct HinfPeak {
  double norm = std::numeric_limits<double>::quiet_NaN();  ///< ‖G‖∞ over the swept range [-]
  /// Frequency of the peak [rad/s]
  double omega_rad_per_s = std::numeric_limits<double>::quiet_NaN();
};

/// σ_max of G(jω) = (C0 + C1 e^{−jωτ}) (jωI − A0 − A1 e^{−jωτ})⁻¹ E + F at one frequency.
double DelaySigmaMax(const DelaySystem& sys, double tau_s, double omega_rad_per_s);

/// sup_ω σ_max(G(jω)) over [omega_min, omega_max]: log sweep, then golden section on ln ω around
/// the `refine_peaks` largest local maxima of the sweep (bracket: the two neighbouring points). A
/// lower bound of the true H∞ norm (exact up to the refinement tolerance when the peak lies inside
/// the range). Meaningful only for a stable loop (not checked here). Throws ConfigError.
HinfPeak DelayHinfNorm(const DelaySystem& sys, double tau_s,
                       const FrequencySweepOptions& options = {});

/// Throws ConfigError (fields `<prefix>.n_initial`, …) for out-of-range spectral options.
void Validate(const SpectralOptions& options, const std::string& prefix = "options.spectral");

/// Throws ConfigError (fields `<prefix>.points`, …) for out-of-range sweep options.
void Validate(const FrequencySweepOptions& options, const std::string& prefix = "options.sweep");

}  // namespace activeseat
