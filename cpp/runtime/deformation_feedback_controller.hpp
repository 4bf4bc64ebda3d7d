// Linear feedback on measured deformation, its filtered rate and absolute seat velocity.
#pragma once

#include "runtime/rate_filter.hpp"
#include "sim/controller.hpp"

namespace activeseat {

/// Gains and filters of DeformationFeedbackController. Units: V per SI unit.
struct DeformationFeedbackParams {
  double k_x_V_per_m = 0.0;          ///< gain on deformation x = x_s − x_b [V/m]
  double k_xdot_V_s_per_m = 0.0;     ///< gain on the filtered deformation rate [V·s/m]
  double k_skyhook_V_s_per_m = 0.0;  ///< gain on the absolute seat velocity estimate [V·s/m]
  /// Cut-off f_f of the band-limited differentiator ω_f·s/(s + ω_f) (Tustin) that estimates the
  /// deformation rate [Hz], > 0: the rig has no velocity sensor (see BandLimitedDifferentiator).
  double rate_filter_hz = 50.0;
  /// Corner of the leaky integrator that turns seat acceleration into absolute velocity [Hz] > 0
  /// (a high-pass at this frequency removes the integrator drift).
  double leak_hz = 0.3;
  double u_max_V = 10.0;  ///< command saturation |u| <= u_max [V], > 0
};

/// u = sat(k_x·x + k_ẋ·ẋ̂ + k_sky·v̂_s): a PD/skyhook state feedback on the signals a rig
/// measures. Negative k_ẋ adds damping, negative k_sky adds skyhook damping. Step is RT-safe.
class DeformationFeedbackController final : public Controller {
 public:
  /// Throws ConfigError naming the field if a parameter is invalid.
  explicit DeformationFeedbackController(const DeformationFeedbackParams& params);
  void Reset() noexcept override;
  ControlOutput Step(const SensorSignals& sensors) noexcept override;
  std::string name() const override { return "deformation_feedback"; }
  const DeformationFeedbackParams& params() const noexcept { return p_; }
  /// The current filtered deformation-rate estimate ẋ̂ [m/s].
  double rate_estimate() const noexcept { return rate_.rate(); }

 private:
  DeformationFeedbackParams p_;
  // Working memory (reset by Reset()).
  BandLimitedDifferentiator rate_;
  bool primed_ = false;
  double v_abs_ = 0.0, a_prev_ = 0.0;
};

}  // namespace activeseat
