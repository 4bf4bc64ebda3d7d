// Velocity- and displacement-compensated half-sine shock pulse.
#pragma once

#include <string>

#include "plant/excitation.hpp"

namespace activeseat {

/// Parameters of HalfSineShockExcitation. Exactly one of the two peaks must be non-zero; both are
/// signed (positive = upward).
struct HalfSineShockParams {
  /// A: peak acceleration of the main half-sine [m/s²], finite; 0 = use peak_displacement_m.
  double peak_acceleration_m_per_s2 = 0.0;
  /// x_peak: extreme platform displacement [m], finite; 0 = use peak_acceleration_m_per_s2.
  /// x_peak = −A·D²(k/(2π) + 1/π²), so an upward bump (x_peak > 0) has a downward main pulse.
  double peak_displacement_m = 0.0;
  /// D: duration of the main half-sine [s], (0, ∞). Default 0.1 s, a typical bump or end-stop
  /// event.
  double pulse_duration_s = 0.1;
  /// k ≥ 1: each compensating half-sine lasts k·D at peak −A/(2k). Default 4 (12.5 % of A).
  double compensation_ratio = 4.0;
  /// t_0: start of the first compensating pulse [s], ≥ 0.
  double start_s = 0.5;
  /// T: total duration [s], ≥ t_0 + (2k + 1)·D.
  double duration_s = 3.0;
};

/// A half-sine acceleration pulse of peak A and duration D, framed by two compensating half-sines
/// of opposite sign, each of duration L = kD and peak A/(2k), so that the platform starts and ends
/// at rest at x = 0. With b = A/(2k), u = t − t_0:
///   pre-pulse   0 ≤ u < L:         ẍ = −b sin(πu/L)
///   main pulse  L ≤ u < L + D:     ẍ =  A sin(π(u − L)/D)
///   post-pulse  L + D ≤ u ≤ 2L + D: ẍ = −b sin(π(u − L − D)/L)
/// and ẍ = 0 elsewhere; ẋ and x are its exact integrals (closed form per piece). Each compensating
/// pulse carries velocity change −AD/π and the main one +2AD/π, so the net velocity change is zero;
/// the acceleration is symmetric about the main pulse's centre, so the net displacement is zero
/// too. The platform is monotonic on each side of the centre, where it reaches
///   x_peak = −A·D²(k/(2π) + 1/π²)
/// (for A > 0 a dip with the upward shock at its bottom, as when a wheel drops into a pothole; for
/// A < 0 a bump). ẍ is continuous (ẋ is C¹, x is C²). Immutable; RT-safe Evaluate.
class HalfSineShockExcitation : public Excitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit HalfSineShockExcitation(const HalfSineShockParams& params);

  PlatformMotion Evaluate(double t_s) const noexcept override;
  double duration_s() const noexcept override { return params_.duration_s; }
  std::string name() const override;

  /// The parameters as given.
  const HalfSineShockParams& params() const noexcept { return params_; }
  /// A [m/s²], from whichever peak was given.
  double peak_acceleration_m_per_s2() const noexcept { return peak_acceleration_m_per_s2_; }
  /// x_peak [m] = −A·D²(k/(2π) + 1/π²).
  double peak_displacement_m() const noexcept;
  /// Time of the acceleration peak [s], t_0 + kD + D/2.
  double peak_time_s() const noexcept;

 private:
  HalfSineShockParams params_;
  double peak_acceleration_m_per_s2_ = 0.0;
};

}  // namespace activeseat
