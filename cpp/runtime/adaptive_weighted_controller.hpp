// The runtime controller of the deformation-weighted H∞ design (math.md §2.2–2.5, §3.7).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <string>

#include "plant/plant_params.hpp"
#include "plant/scissor.hpp"
#include "runtime/deformation_weight.hpp"
#include "runtime/rate_filter.hpp"
#include "sim/controller.hpp"

namespace activeseat {

/// Which accelerometer feeds the acceleration filter G1 (the signal a of eq. 9).
enum class AccelerationSource {
  /// ẍ_d, an accelerometer on the driver mass (sandbag / seat-pan top). Default: math.md §6 item 5
  /// (feeding back the light seat frame's acceleration excites the unmodelled cushion mode).
  kDriver,
  kSeat,  ///< ẍ_s, an accelerometer on the seat frame.
};

/// Configuration of AdaptiveWeightedController: the gain K of Theorem 2 (K = Y X⁻¹, unscaled), the
/// weighting filters (7)–(8) and ρ(x) of the design it came from, the optional gain schedule
/// (issue 13), and the runtime limits. AdaptiveWeightedConfigFromSpec
/// (controller_files/controller_file.hpp) fills the design fields from a DesignSpec.
struct AdaptiveWeightedConfig {
  /// K = [K1, K2, K3, K4] of u = K·[x, ẋ, x3, x4] (math.md §2.5), physical units
  /// [V/m, V·s/m, V·s²/m, V/m] (x3 = G1·a is an acceleration, x4 = G2·x a displacement), finite.
  /// Default 0 (no action).
  std::array<double, 4> K = {0.0, 0.0, 0.0, 0.0};
  /// T_s, the sample period the controller is discretised for [s], finite and > 0. Step reports
  /// kInvalidInput (command 0) if SensorSignals::sample_time_s differs from it by more than
  /// 1e-9·T_s. [T] 500 Hz.
  double sample_time_s = 0.002;

  // ---- Weighting filters (7)–(8) of the design ------------------------------------------------
  double omega_c_rad_per_s = 2.0 * M_PI * 8.0;  ///< ω_c [rad/s], > 0. [A] 2π·8.
  double k1 = 1.0;                              ///< k1, G1 gain factor [-], > 0. [A]
  double k2 = 1.0;                              ///< k2, G1 pole factor [-], > 0. [A]
  double k3 = 1.0;                              ///< k3, G2 gain factor [-], > 0. [A]
  double k4 = 1.0;                              ///< k4, G2 pole factor [-], > 0. [A]
  /// kA: ẋ3 = −k2ρω_c·x3 + k1ρω_c·a (eq. 9); kB: ẋ3 = −k2ω_c·x3 + k1ω_c·ρ·a. [R] kA.
  FilterVariant filter_variant = FilterVariant::kA;

  // ---- Deformation weight ρ(x), math.md §2.3 ----------------------------------------------------
  RhoForm rho_form = RhoForm::kGaussian;  ///< form of ρ(x). [R] Gaussian.
  double a_rho = 0.10;                    ///< a_ρ, lower bound of ρ [-], in (0, 1]. [A]
  double b_rho_m = 0.02;                  ///< b_ρ, deformation scale of ρ [m], > 0. [A]
  /// true: ρ = ρ(x_k) each sample (the adaptive design). false: ρ ≡ fixed_rho, the fixed-weight
  /// baseline of the same synthesis (ρ ≡ 1 by default), to show what the adaptive weight buys.
  bool adaptive_rho = true;
  /// The constant ρ used when adaptive_rho is false [-], finite and > 0. Default 1.
  double fixed_rho = 1.0;

  // ---- Gain schedule K(σ) = σ·K + (1 − σ)·K_stroke (issue 13; format version 2) ---------------
  /// What schedules the gain. kConstant (default) is the constant-K law of format version 1,
  /// bit for bit; K_stroke and the schedule fields are then unused.
  GainSchedule gain_schedule = GainSchedule::kConstant;
  /// K_stroke, the gain at σ = 0 (stroke keeping: relative stiffness and damping that let the
  /// seat follow the platform's slow motion) [V/m, V·s/m, V·s²/m, V/m], finite. At σ = 1 the
  /// law is u = K·ξ (isolation). Default 0.
  std::array<double, 4> K_stroke = {0.0, 0.0, 0.0, 0.0};
  /// b_σ, width of the schedule σ = exp(−(|s|/b_σ)^p) [m], finite and > 0. [study] 0.028 m.
  double schedule_width_m = 0.028;
  /// p, exponent of the schedule [-], finite and in [1, 16]. [study] 4 (flat near 0, then fast).
  double schedule_exponent = 4.0;
  /// a_p, deceleration of the predicted stopping point x_p = x + ẋ|ẋ|/(2a_p) [m/s²], finite and
  /// > 0 (kStoppingPoint only). [study] 3 m/s² (F_max/m = 5 m/s² less a margin for the delay).
  double stopping_deceleration_m_per_s2 = 3.0;

  // ---- Measurement ---------------------------------------------------------------------------
  /// f_f, cut-off of the band-limited differentiator that estimates ẋ from x (see
  /// BandLimitedDifferentiator) [Hz], > 0 and < the Nyquist frequency 1/(2T_s). Default 50 Hz: 5×
  /// the top of the 0.5–10 Hz evaluation band (gain −1.8 %, lag 11° at 10 Hz; at low frequency
  /// a 3.2 ms lag that adds to the loop delay τ̄ = 10 ms the design is certified for), and 1/5 of
  /// Nyquist, so the laser-sensor noise is amplified by at most ω_f = 314 s⁻¹. A lower cut-off
  /// (30 Hz: 5.3 ms lag, 18° at 10 Hz) buys noise suppression at the price of delay margin.
  double rate_filter_hz = 50.0;
  /// The accelerometer that feeds x3. [R] driver (math.md §6 item 5).
  AccelerationSource acceleration_source = AccelerationSource::kDriver;

  // ---- Friction compensation (outside the certificate) ---------------------------------------
  /// f̂_c/k_u, amplitude of the Coulomb-friction feed-forward u_f = f̂_c/k_u·tanh(ẋ̂/v_f) added to
  /// the law before saturation [V], finite and >= 0; 0 (default) disables it. It is *not* part of
  /// the LMI design or its certificate: a bounded (|u_f| ≤ f̂_c/k_u) nonlinear term that cancels
  /// the scissor's Coulomb friction, which otherwise locks the seat at small relative velocity
  /// and transmits the platform motion (an isolation study found R over 2.5–3 Hz of 0.54–0.58
  /// without it and 0.80–0.82 with f̂_c = 40 N on the nominal plant). Set it from identified f_c.
  double friction_compensation_V = 0.0;
  /// v_f, velocity scale of the tanh in the friction feed-forward [m/s], > 0. [A] 0.01 m/s.
  double friction_compensation_velocity_m_per_s = 0.01;

  // ---- Output -----------------------------------------------------------------------------------
  /// u_max, command saturation |u| ≤ u_max [V], finite and > 0. Default F_max/k̄_u = 400 N /
  /// k_u(h0 + x_max) = 9.26 V (math.md §1.4, §5), which enforces |F_a| ≤ F_max.
  double u_max_V =
      400.0 / Scissor(ScissorParams{}).ForceGain(ScissorParams{}.h0_m + EndStopParams{}.x_max_m);
  /// Optional slew limit |u_k − u_{k−1}| ≤ slew·T_s [V/s], > 0; +inf (default) disables it.
  double slew_rate_V_per_s = INFINITY;
  /// T_ramp, time over which SetEnabled ramps the output gain between 0 and 1 [s], finite and
  /// >= 0 (0: switch at once). [A] 0.5 s (one period of the 2 Hz band, well below the settling of
  /// a rig).
  double enable_ramp_s = 0.5;
  /// Whether the controller is enabled after construction and Reset (simulation: true; the rig
  /// daemon starts disabled and calls SetEnabled(true)).
  bool start_enabled = true;
};

/// Throws ConfigError naming the first invalid field of `config` and its value (e.g. "K[2]",
/// "a_rho", "rate_filter_hz" at or above Nyquist, "slew_rate_V_per_s" <= 0 or NaN,
/// "K_stroke[1]", "schedule_width_m", "schedule_exponent", "gain_schedule").
void Validate(const AdaptiveWeightedConfig& config);

/// Internal signals of the latest Step, for logging (a fixed struct, no allocation).
struct AdaptiveWeightedSignals {
  double time_s = 0.0;                    ///< t_k of the sensors [s]
  double deformation_m = 0.0;             ///< x_k = x_s − x_b [m]
  double deformation_rate_m_per_s = 0.0;  ///< ẋ̂_k, band-limited derivative of x [m/s]
  double acceleration_m_per_s2 = 0.0;     ///< a_k, the accelerometer signal fed to G1 [m/s²]
  double rho = 1.0;                       ///< ρ_k = ρ(x_k), or fixed_rho [-]
  double schedule_signal_m = 0.0;         ///< s_k: x_p (stopping point) or x_k; 0 if constant
  double sigma = 1.0;                     ///< σ_k of the gain schedule (1 for kConstant) [-]
  double x3_m_per_s2 = 0.0;               ///< virtual state x3 = G1·a [m/s²]
  double x4_m = 0.0;                      ///< virtual state x4 = G2·x [m]
  double command_unsaturated_V = 0.0;     ///< K·[x, ẋ̂, x3, x4] before saturation and ramp [V]
  double enable_gain = 1.0;               ///< α_k ∈ [0, 1], the bumpless-enable ramp [-]
  double command_V = 0.0;                 ///< u_k sent to the drive [V]
  bool saturated = false;                 ///< |K·x| exceeded u_max
  bool slew_limited = false;              ///< the slew limit clipped the command
  ControlStatus status = ControlStatus::kOk;  ///< status of the latest step
};

/// u = sat(K·[x, ẋ, x3, x4]) with the virtual filter states of eq. (9), run once per sample.
/// Both the simulator and the rig daemon use this class.
///
/// Each Step (RT-safe: noexcept, allocation-free, no locks):
///  1. x_k = x_s − x_b from the two displacement sensors; a_k from the chosen accelerometer.
///  2. ẋ̂_k by BandLimitedDifferentiator (Tustin, cut-off rate_filter_hz).
///  3. ρ_k = ρ(x_k) (Rho of runtime/deformation_weight.hpp), or fixed_rho.
///  4. The filters ẋ3 = −p3·x3 + g3·a, ẋ4 = −p4·x4 + g4·x (variant A: p3 = k2ρω_c, g3 = k1ρω_c;
///     variant B: p3 = k2ω_c and the input is ρ·a; p4 = k4ω_c, g4 = k3ω_c) are advanced by their
///     exact solution over one sample with the input held at its newest sample:
///       x3_k = x3_{k−1} + (1 − e^{−p3·T})·((g3/p3)·a_k − x3_{k−1})     (ρ frozen at ρ_k),
///       x4_k = x4_{k−1} + (1 − e^{−p4·T})·((g4/p4)·x_k − x4_{k−1}).
///     This zero-order-hold (step-invariant) discretisation is exact for piecewise-constant
///     inputs, keeps the DC gain k1/k2 (k3/k4) and its pole e^{−pT} ∈ (0, 1) is stable and
///     non-oscillating for any ρ·ω_c·T (Euler needs k2ρω_cT ≪ 1 and is unstable beyond 2,
///     Tustin's pole tends to −1 and rings). Holding the newest sample makes the
///     filter lead the continuous one by T/2 for slowly varying inputs (1.8° at 5 Hz at
///     T = 2 ms), where the forward hold (a_{k−1} held over [t_{k−1}, t_k)) lags it by T/2.
///  5. The gain: K for kConstant; otherwise σ_k = StrokeSchedule(s_k) of s_k = x_p (the predicted
///     stopping point of x_k, ẋ̂_k) or x_k, and K(σ_k) = σ_k·K + (1 − σ_k)·K_stroke.
///  6. u_law = K(σ_k)·[x_k, ẋ̂_k, x3_k, x4_k]; u_sat = clamp(u_law, ±u_max); u = α_k·u_sat, then the
///     optional slew limit |u_k − u_{k−1}| ≤ slew·T. Status kSaturated when either limit changed
///     the command sent.
///
/// Start-up and bumpless enable. Reset returns every state to rest (and α to 1 if start_enabled,
/// else 0). The first Step after Reset (or after invalid input) initialises the filters at the
/// equilibrium of its measurements (ẋ̂ = 0, x3 = (k1/k2)·a, for variant B (k1/k2)·ρ·a,
/// x4 = (k3/k4)·x), so a sensor offset starts no filter transient. The filters keep running
/// while the controller is disabled, so their states are current at the moment of enabling.
/// "Bumpless" means: the command never jumps. SetEnabled(true) ramps α linearly from its current
/// value to 1 over enable_ramp_s (and SetEnabled(false) back to 0 over the same time), so from
/// the disabled output 0 the command changes per sample by at most
/// |Δu| ≤ u_max·T/T_ramp + |Δu_sat|, the change of the law's own output.
///
/// Invalid input: a non-finite x_b, x_s or used acceleration, a sample time other than T_s, or a
/// non-finite K·x give command 0 (the safe value, even if the slew limit would forbid the jump)
/// and status kInvalidInput. The filter states are held (not poisoned), α is set to 0, and the
/// next valid sample re-initialises the filters and ramps the command in again.
class AdaptiveWeightedController final : public Controller {
 public:
  /// Validates `config` (ConfigError naming the field).
  explicit AdaptiveWeightedController(const AdaptiveWeightedConfig& config);

  /// States to rest, α to start_enabled. RT-safe.
  void Reset() noexcept override;
  /// One sample. RT-safe.
  ControlOutput Step(const SensorSignals& sensors) noexcept override;
  /// "adaptive_weighted", or "fixed_weight" when adaptive_rho is false.
  std::string name() const override;
  /// The configured T_s (config().sample_time_s) [s]. RT-safe.
  double sample_time_s() const noexcept override { return cfg_.sample_time_s; }

  /// Requests enable (α ramps to 1) or disable (α ramps to 0), see the class comment. RT-safe
  /// and lock-free; may be called from another thread than Step (the request is an atomic flag
  /// that the next Step reads).
  void SetEnabled(bool enabled) noexcept { enabled_.store(enabled, std::memory_order_relaxed); }
  /// The requested state (α may still be ramping).
  bool enabled() const noexcept { return enabled_.load(std::memory_order_relaxed); }
  /// Internal signals of the latest Step. RT-safe.
  const AdaptiveWeightedSignals& signals() const noexcept { return sig_; }
  const AdaptiveWeightedConfig& config() const noexcept { return cfg_; }

 private:
  ControlOutput Invalid(const SensorSignals& s, double x, double a) noexcept;

  AdaptiveWeightedConfig cfg_;
  // Constants derived from cfg_ (fixed after construction).
  double x3_gain_;              // k1/k2, DC gain of G1
  double x4_gain_;              // k3/k4, DC gain of G2
  double p3_unit_T_;            // k2·ω_c·T (variant A: times ρ per step)
  double g3_fixed_;             // 1 − e^{−k2 ω_c T} (variant B)
  double g4_;                   // 1 − e^{−k4 ω_c T}
  double alpha_step_;           // Δα per sample, T/T_ramp (inf for T_ramp = 0)
  double slew_step_V_;          // slew·T (inf if off)
  std::array<double, 4> dK_{};  // K_stroke − K (the schedule's increment)
  // Working memory (reset by Reset()).
  BandLimitedDifferentiator rate_;
  std::atomic<bool> enabled_{true};
  bool primed_ = false;
  double alpha_ = 1.0;
  double x3_ = 0.0, x4_ = 0.0;
  double u_prev_ = 0.0;
  AdaptiveWeightedSignals sig_;
};

}  // namespace activeseat
