// A posteriori checks of a state-feedback gain with the exact constant delay (issue 3, "A
// posteriori checks"; math.md §2.5, §3.3, §3.5): closed-loop stability on a τ grid, the true H∞
// norm w̃ → z, and the worst-case (energy-to-peak) |u| and |x|, at every vertex of a DesignSpec
// box.
//
// The building blocks act on a general linear retarded system with one constant delay τ ≥ 0,
//   ẋ(t) = A0 x(t) + A1 x(t − τ) + E w(t),    z(t) = C0 x(t) + C1 x(t − τ) + F w(t),
// and are usable (and tested) on their own. The seat closed loop u = K x, actuator force
// k_u u(t − τ), is A0 = A, A1 = B K, E = E W, C0 = C, C1 = D K, F = F W (physical state, scaled
// disturbance w = W w̃, math.md §3.5), so that ‖T_zw̃‖∞ is the quantity γ bounds.
//
// Constant delays are a special case of Theorem 1's time-varying τ(t) ∈ [0, τ̄], and frozen vertices
// a special case of the box, so these checks are necessary conditions for a certificate, never a
// proof of one (certification level 3 of issue 3).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "synthesis/augmented_system.hpp"
#include "synthesis/design_spec.hpp"

namespace activeseat {

/// ẋ = A0 x + A1 x(t − τ) + E w,  z = C0 x + C1 x(t − τ) + F w (sizes n×n, n×n, n×m, p×n, p×n,
/// p×m). An empty C1 or F means zero.
struct DelaySystem {
  Eigen::MatrixXd A0, A1, E, C0, C1, F;
};

/// Throws ConfigError (fields "A0", "A1", ...) for empty, non-finite or inconsistently sized
/// matrices. `need_io` also requires E, C0 (and sizes of C1, F when not empty).
void Validate(const DelaySystem& sys, bool need_io = true);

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
  double omega_max_rad_per_s = 1e4;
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

// ---- 3. Energy-to-peak gain and worst-case input ------------------------------------------------

/// Options of DelayEnergyToPeak.
struct EnergyToPeakOptions {
  /// Upper bound of the coarse RK4 step h [s], > 0; h = τ/⌈τ/max_step⌉ so that τ is a whole number
  /// of steps (exact ring-buffer delay). The reported gains use h/2; h is the convergence check.
  /// Also h ≤ 0.2/ρ(A0) (ρ spectral radius; with A0 + A1 when τ = 0). [A] 1 ms.
  double max_step_s = 1e-3;
  /// Horizon T [s]: 0 = automatic, T = clamp(decay_horizon/α, min, max) with α = −Re λ_rightmost
  /// (given by the caller), > 0 otherwise. [A] 0.
  double horizon_s = 0.0;
  /// α·T of the automatic horizon, > 0. [A] 12: the energy beyond T is ~e^{−24} ≈ 4e-11 of the
  /// total for a dominant mode e^{−αt}.
  double decay_horizon = 12.0;
  double min_horizon_s = 1.0;    ///< [A] 1 s, > 0.
  double max_horizon_s = 120.0;  ///< [A] 120 s, >= min_horizon_s.
  /// Convergence: relative difference of the gains at h and h/2, and the energy fraction in the
  /// last 10 % of the horizon, both ≤ tolerance, > 0. [A] 1e-6.
  double tolerance = 1e-6;
  /// Halvings of h (and doublings of an automatic T, up to max_horizon_s) while not converged,
  /// >= 0. [A] 2.
  int max_refinements = 2;
  /// Simulate the worst-case inputs (time-reversed impulse responses) to confirm the peaks. [A]
  bool simulate_worst_case = true;
};

/// Energy-to-peak gains of the outputs y_i = C0_i x + C1_i x(t − τ).
struct EnergyToPeakResult {
  /// sup{|y_i(t)| : t ≥ 0, ‖w‖₂² ≤ energy, zero initial state} = sqrt(energy·∫₀^T ‖h_i(t)‖² dt),
  /// h_i the impulse responses of output i to the channels of w (one entry per output).
  Eigen::VectorXd peak;
  /// max_t |y_i(t)| simulated with the worst-case input w(t) = sqrt(energy)·h_iᵀ(T − t)/‖h_i‖₂
  /// on [0, T] (NaN if not simulated); equals `peak` up to the discretisation error.
  Eigen::VectorXd simulated_peak;
  double step_s = 0.0;     ///< h/2 of the reported values [s]
  double horizon_s = 0.0;  ///< T [s]
  double discrepancy = std::numeric_limits<double>::quiet_NaN();    ///< max_i |g(h) − g(h/2)|/g
  double tail_fraction = std::numeric_limits<double>::quiet_NaN();  ///< energy in [0.9T, T]/total
  bool converged = false;
};

/// Energy-to-peak gains of the retarded system `sys` (its C0, C1 are the peak outputs; F must be
/// zero or empty: a feed-through makes the gain unbounded) for ‖w‖₂² ≤ `energy`: impulse responses
/// by fixed-step RK4 with the method of steps (history zero before t = 0, x(0⁺) = E e_j; the
/// delayed state from a ring buffer of the last τ/h steps, cubic Hermite at the half step, so the
/// scheme keeps order 4 across the derivative jumps at t = kτ), energies integrated in the RK4
/// stages, then the worst-case input simulated with step h on the h/2 samples. `decay_rate` α > 0
/// [1/s] sets the automatic horizon (e.g. −Re of DelayRightmostRoot). Throws ConfigError.
EnergyToPeakResult DelayEnergyToPeak(const DelaySystem& sys, double tau_s, double energy,
                                     double decay_rate_per_s,
                                     const EnergyToPeakOptions& options = {});

// ---- The seat check -----------------------------------------------------------------------------

/// Options of CheckPosterior.
struct PosteriorCheckOptions {
  /// τ grid for the stability check: τ_k = k·τ̄/(P − 1), k = 0 … P − 1 (only {0} if τ̄ = 0), >= 2.
  /// [A] 11.
  int tau_grid_points = 11;
  /// Certified γ to compare with (L2 gain w̃ → z); NaN = none (hinf_within_gamma is then false and
  /// does not enter the status). [-]
  double gamma = std::numeric_limits<double>::quiet_NaN();
  /// Per-vertex flags (order of EnumerateVertices(spec)): the vertices the certificate covers. If
  /// empty, `certified_spec` decides; if that is unset too, every vertex is covered.
  std::vector<bool> covered;
  /// The box of the certificate: a vertex is covered iff its (ρ, m_d, k_s, c_s, k_u) lie in
  /// RhoBounds(certified_spec) and its intervals (relative slack 1e-12).
  std::optional<DesignSpec> certified_spec;
  /// Sweep the H∞ norm at every τ of the grid (max over the grid, worst τ reported); otherwise
  /// only at τ = τ̄. [A] true: the certificate covers every τ ∈ [0, τ̄], and the norm need not
  /// grow with τ (for the nominal gain of the tests the worst delay is τ = 0).
  bool hinf_on_tau_grid = true;
  /// Also compute the worst-case peaks at τ = 0 (besides τ̄). [A] true.
  bool peak_at_zero_delay = true;
  /// x_max of the stroke check [m]; NaN = spec.x_max_m. u_max is UMax(spec).
  double x_max_m = std::numeric_limits<double>::quiet_NaN();
  SpectralOptions spectral;
  FrequencySweepOptions sweep;
  EnergyToPeakOptions peak;
};

/// Outcome of CheckPosterior. Starts at kNotRun.
enum class PosteriorStatus {
  kNotRun,
  kPassed,  ///< every vertex stable on the grid, H∞ ≤ γ where covered (if γ given), peaks within
            ///< u_max and x_max, every computation converged
  kFailed,        ///< at least one check failed (see the flags and the message)
  kNotConverged,  ///< no check failed, but a spectral or time-domain computation did not converge
};

/// Short lower-case name of `status`, e.g. "not_converged".
const char* PosteriorStatusName(PosteriorStatus status);

/// Worst-case peaks at one delay (DelayEnergyToPeak on the outputs u = K x and x = C_x x).
struct PosteriorPeak {
  double tau_s = 0.0;
  double u_peak_V = std::numeric_limits<double>::quiet_NaN();  ///< energy-to-peak bound of |u|
  double x_peak_m = std::numeric_limits<double>::quiet_NaN();  ///< energy-to-peak bound of |x|
  double u_peak_simulated_V = std::numeric_limits<double>::quiet_NaN();  ///< worst-case input sim
  double x_peak_simulated_m = std::numeric_limits<double>::quiet_NaN();
  double step_s = 0.0, horizon_s = 0.0;
  double discrepancy = std::numeric_limits<double>::quiet_NaN();
  bool converged = false;
};

/// Checks at one vertex of the box.
struct PosteriorVertexResult {
  ParameterPoint point;  ///< ρ, m = m_d + m_s, k_s, c_s, k_u
  double m_d_kg = 0.0;
  bool covered = false;              ///< covered by the certificate (H∞ ≤ γ required)
  std::vector<RightmostRoot> roots;  ///< one per τ of PosteriorCheckResult::tau_grid_s
  double max_real = std::numeric_limits<double>::quiet_NaN();  ///< max over the grid [1/s]
  bool stable = false;                                         ///< every rightmost real part < 0
  /// ‖T_zw̃‖∞ with the exact delay (max over the swept delays; +inf if unstable).
  double hinf = std::numeric_limits<double>::quiet_NaN();
  double hinf_omega_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  double hinf_tau_s = std::numeric_limits<double>::quiet_NaN();
  /// One per τ of the grid (NaN where not swept or unstable).
  std::vector<double> hinf_per_tau;
  std::vector<PosteriorPeak> peaks;  ///< at τ̄ (first) and τ = 0 (if asked, τ̄ > 0)
  double u_peak_V = std::numeric_limits<double>::quiet_NaN();  ///< max over `peaks` (+inf unstable)
  double x_peak_m = std::numeric_limits<double>::quiet_NaN();
  bool within_limits = false;  ///< u_peak ≤ u_max and x_peak ≤ x_max
  bool converged = false;      ///< every root and peak computation converged
};

/// Result of CheckPosterior.
struct PosteriorCheckResult {
  PosteriorStatus status = PosteriorStatus::kNotRun;
  std::string message = "posterior check not run";
  Eigen::RowVector4d K = Eigen::RowVector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<double> tau_grid_s;
  double gamma = std::numeric_limits<double>::quiet_NaN();
  double u_max_V = std::numeric_limits<double>::quiet_NaN();
  double x_max_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<PosteriorVertexResult> vertices;
  int covered_count = 0;
  bool all_stable = false;
  /// γ given and ‖T_zw̃‖∞ ≤ γ at every covered vertex (false if γ is NaN).
  bool hinf_within_gamma = false;
  bool within_limits = false;  ///< every vertex within u_max and x_max
  bool all_converged = false;
  double max_real = std::numeric_limits<double>::quiet_NaN();  ///< worst rightmost real part
  double max_hinf_covered = std::numeric_limits<double>::quiet_NaN();
  double max_hinf = std::numeric_limits<double>::quiet_NaN();
  double max_u_peak_V = std::numeric_limits<double>::quiet_NaN();
  double max_x_peak_m = std::numeric_limits<double>::quiet_NaN();
  double stability_time_s = 0.0, hinf_time_s = 0.0, peak_time_s = 0.0, elapsed_s = 0.0;

  bool passed() const { return status == PosteriorStatus::kPassed; }
};

/// The a posteriori checks of issue 3 for the physical gain K (u = K x) at every vertex of
/// EnumerateVertices(spec): (1) rightmost root on the τ grid (DelayRightmostRoot, A0 = A,
/// A1 = B K); (2) ‖T_zw̃‖∞ (DelayHinfNorm with E W, C, D K, F W) at τ̄ (or on the grid), compared
/// with `options.gamma` where covered; (3) energy-to-peak |u| = |K x| and |x| = |C_x x| for
/// ‖w̃‖₂² ≤ spec.w_max at τ̄ (and 0), compared with UMax(spec) and x_max. Unstable vertices get
/// +inf norms and peaks. Throws ConfigError for an invalid K (field "K"), spec or options
/// (fields "options.tau_grid_points", "options.covered", …); findings are statuses.
PosteriorCheckResult CheckPosterior(const Eigen::RowVector4d& K, const DesignSpec& spec,
                                    const PosteriorCheckOptions& options = {});

/// Throws ConfigError naming the first invalid field of `options` ("options.spectral.n_initial",
/// …).
void Validate(const PosteriorCheckOptions& options);

}  // namespace activeseat
