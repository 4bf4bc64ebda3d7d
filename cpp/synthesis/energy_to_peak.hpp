// Energy-to-peak gains of a retarded system (delay_system.hpp) and the worst-case input that
// attains them: impulse responses by RK4 with the method of steps (math.md §3.5).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "synthesis/delay_system.hpp"

namespace activeseat {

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
  double min_horizon_s = 1.0;  ///< lower bound of the automatic T [s], > 0. [A] 1 s.
  double max_horizon_s =
      120.0;  ///< upper bound of the automatic T [s], >= min_horizon_s. [A] 120 s.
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
  bool converged = false;  ///< discrepancy within tolerance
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

/// Throws ConfigError (fields `<prefix>.max_step_s`, …) for out-of-range options.
void Validate(const EnergyToPeakOptions& options, const std::string& prefix = "options.peak");

}  // namespace activeseat
