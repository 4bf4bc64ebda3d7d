// A posteriori checks of a state-feedback gain with the exact constant delay (issue 3, "A
// posteriori checks"; math.md §2.5, §3.3, §3.5): closed-loop stability on a τ grid, the true H∞
// norm w̃ → z, and the worst-case (energy-to-peak) |u| and |x|, at every vertex of a DesignSpec
// box.
//
// The building blocks act on a general linear retarded system (delay_system.hpp) and live in
// delay_spectrum.hpp and energy_to_peak.hpp, usable (and tested) on their own. The seat closed loop
// u = K x, actuator force k_u u(t − τ), is A0 = A, A1 = B K, E = E W, C0 = C, C1 = D K, F = F W
// (physical state, scaled disturbance w = W w̃, math.md §3.5), so that ‖T_zw̃‖∞ is the quantity γ
// bounds.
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
#include "synthesis/delay_spectrum.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/energy_to_peak.hpp"

namespace activeseat {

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
  SpectralOptions spectral;     ///< options of the rightmost roots
  FrequencySweepOptions sweep;  ///< options of the H∞ sweep
  EnergyToPeakOptions peak;     ///< options of the energy-to-peak bounds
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
  double tau_s = 0.0;                                          ///< delay τ [s]
  double u_peak_V = std::numeric_limits<double>::quiet_NaN();  ///< energy-to-peak bound of |u|
  double x_peak_m = std::numeric_limits<double>::quiet_NaN();  ///< energy-to-peak bound of |x|
  double u_peak_simulated_V = std::numeric_limits<double>::quiet_NaN();  ///< worst-case input sim
  /// Worst-case input sim of |x|.
  double x_peak_simulated_m = std::numeric_limits<double>::quiet_NaN();
  double step_s = 0.0;     ///< h/2 of the reported bounds [s]
  double horizon_s = 0.0;  ///< T of the bounds [s]
  /// max_i |g(h) − g(h/2)|/g of the energy-to-peak bounds [-].
  double discrepancy = std::numeric_limits<double>::quiet_NaN();
  bool converged = false;  ///< the bounds converged
};

/// Checks at one vertex of the box.
struct PosteriorVertexResult {
  ParameterPoint point;              ///< ρ, m = m_d + m_s, k_s, c_s, k_u
  double m_d_kg = 0.0;               ///< driver mass of the vertex [kg]
  bool covered = false;              ///< covered by the certificate (H∞ ≤ γ required)
  std::vector<RightmostRoot> roots;  ///< one per τ of PosteriorCheckResult::tau_grid_s
  double max_real = std::numeric_limits<double>::quiet_NaN();  ///< max over the grid [1/s]
  bool stable = false;                                         ///< every rightmost real part < 0
  /// ‖T_zw̃‖∞ with the exact delay (max over the swept delays; +inf if unstable).
  double hinf = std::numeric_limits<double>::quiet_NaN();
  /// Frequency of `hinf` [rad/s]
  double hinf_omega_rad_per_s = std::numeric_limits<double>::quiet_NaN();
  double hinf_tau_s = std::numeric_limits<double>::quiet_NaN();  ///< delay of `hinf` [s]
  /// One per τ of the grid (NaN where not swept or unstable).
  std::vector<double> hinf_per_tau;
  std::vector<PosteriorPeak> peaks;  ///< at τ̄ (first) and τ = 0 (if asked, τ̄ > 0)
  double u_peak_V = std::numeric_limits<double>::quiet_NaN();  ///< max over `peaks` (+inf unstable)
  double x_peak_m = std::numeric_limits<double>::quiet_NaN();  ///< max over `peaks` (+inf unstable)
  bool within_limits = false;  ///< u_peak ≤ u_max and x_peak ≤ x_max
  bool converged = false;      ///< every root and peak computation converged
};

/// Result of CheckPosterior.
struct PosteriorCheckResult {
  PosteriorStatus status = PosteriorStatus::kNotRun;  ///< outcome of the checks
  std::string message = "posterior check not run";    ///< what happened, in words
  /// The checked gain.
  Eigen::RowVector4d K = Eigen::RowVector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<double> tau_grid_s;                             ///< the τ grid [s]
  double gamma = std::numeric_limits<double>::quiet_NaN();    ///< γ compared with (NaN: none)
  double u_max_V = std::numeric_limits<double>::quiet_NaN();  ///< command bound u_max [V]
  double x_max_m = std::numeric_limits<double>::quiet_NaN();  ///< stroke bound x_max [m]
  std::vector<PosteriorVertexResult> vertices;                ///< checks at every vertex
  int covered_count = 0;    ///< vertices covered by the certificate
  bool all_stable = false;  ///< every vertex stable on the τ grid
  /// γ given and ‖T_zw̃‖∞ ≤ γ at every covered vertex (false if γ is NaN).
  bool hinf_within_gamma = false;
  bool within_limits = false;  ///< every vertex within u_max and x_max
  bool all_converged = false;  ///< every computation converged
  double max_real = std::numeric_limits<double>::quiet_NaN();  ///< worst rightmost real part
  /// Max ‖T_zw̃‖∞ over covered vertices [-]
  double max_hinf_covered = std::numeric_limits<double>::quiet_NaN();
  double max_hinf = std::numeric_limits<double>::quiet_NaN();      ///< max ‖T_zw̃‖∞ [-]
  double max_u_peak_V = std::numeric_limits<double>::quiet_NaN();  ///< worst-case peak |u| [V]
  double max_x_peak_m = std::numeric_limits<double>::quiet_NaN();  ///< worst-case peak |x| [m]
  double stability_time_s = 0.0;  ///< wall time of the stability checks [s]
  double hinf_time_s = 0.0;       ///< wall time of the H∞ sweeps [s]
  double peak_time_s = 0.0;       ///< wall time of the peak bounds [s]
  double elapsed_s = 0.0;         ///< wall time of the whole check [s]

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
