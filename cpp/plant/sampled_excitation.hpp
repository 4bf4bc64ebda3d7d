// Platform motion from acceleration samples on a uniform grid, integrated exactly.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "plant/excitation.hpp"

namespace activeseat {

/// Piecewise-linear platform acceleration through samples a_k at t_k = k·h, k = 0 … N−1, with the
/// velocity and displacement obtained by exact integration, so x, ẋ, ẍ are exact derivatives of
/// one another. On [t_k, t_k + h], with τ = t − t_k and s_k = (a_{k+1} − a_k)/h:
///   ẍ = a_k + s_k τ,   ẋ = v_k + a_k τ + s_k τ²/2,   x = x_k + v_k τ + a_k τ²/2 + s_k τ³/6,
/// where the node values follow from x_0, v_0 by v_{k+1} = v_k + h(a_k + a_{k+1})/2 and
/// x_{k+1} = x_k + h v_k + h²(2a_k + a_{k+1})/6. The displacement is therefore the C² cubic spline
/// through the x_k, and the acceleration its second derivative.
///
/// Outside [0, T], T = (N−1)h, the platform is at rest at x_0 (t < 0) or x_{N−1} (t > T); whether
/// that joins smoothly depends on how the object was built (see the factories). Immutable after
/// construction; Evaluate is O(1), RT-safe. Also the base of the random and replay generators.
class SampledExcitation : public Excitation {
 public:
  /// Integrates `acceleration_m_per_s2` (N ≥ 2 finite samples a_k [m/s²], spacing
  /// `sample_period_s` h > 0 [s]) from x_0 = `initial_displacement_m` [m] and
  /// v_0 = `initial_velocity_m_per_s` [m/s] as is: no drift removal. A non-zero v_0 is a velocity
  /// jump at t = 0. @throws ConfigError naming the offending argument. Not RT-safe.
  SampledExcitation(std::vector<double> acceleration_m_per_s2, double sample_period_s,
                    double initial_displacement_m = 0.0, double initial_velocity_m_per_s = 0.0,
                    std::string name = "sampled acceleration");

  /// From acceleration samples (N ≥ 4) with drift removal, in this order:
  ///  1. ẍ is integrated exactly from rest (x_0 = v_0 = 0), giving node displacements X_k;
  ///  2. the least-squares cubic P(t) = c0 + c1 t + c2 t² + c3 t³ through (t_k, X_k) is subtracted
  ///     exactly: a_k −= 2c2 + 6c3 t_k, v_0 = −c1, x_0 = −c0. This removes a constant sensor offset
  ///     and a linear offset drift of ẍ (the quadratic and cubic drift they cause in x), the
  ///     record's unknown initial velocity (linear drift) and its mean position. Fitting x rather
  ///     than detrending ẍ is deliberate: ∫₀ᵀ ẍ dt = Δv and ∫₀ᵀ t ẍ dt = T v(T) − Δx are not zero
  ///     for a record of ongoing motion, so a mean or line removed from ẍ would itself add a drift
  ///     of order v·T, whereas the fit only takes out the record's content at the lowest
  ///     frequencies (≈ 1/T);
  ///  3. if `taper_s` > 0, the displacement nodes are multiplied by the cosine taper
  ///     FadeEnvelope(taper_s, taper_s, T) and rebuilt with FromDisplacement, so the motion starts
  ///     and ends at rest at 0 (continuous x, ẋ, ẍ ≈ 0 at the ends). Tapering the displacement
  ///     rather than the acceleration is deliberate: a tapered acceleration alone would keep the
  ///     record's velocity, i.e. a displacement drift.
  /// Slow drift that is not a polynomial is not removed (high-pass first, e.g.
  /// ReplayParams::highpass_hz). With taper_s = 0 the result has the velocity jump v_0 at t = 0.
  /// Accuracy: a piecewise-linear ẍ through samples of a smooth signal integrates to a displacement
  /// whose amplitude at frequency f is off by ≈ (2πf h)²/12 (relative).
  /// @throws ConfigError if N < 4, a sample is not finite, h ≤ 0, or 2·taper_s > T.
  static SampledExcitation FromAcceleration(std::vector<double> acceleration_m_per_s2,
                                            double sample_period_s, double taper_s = 0.5,
                                            std::string name = "sampled acceleration");

  /// From displacement samples x_k [m] (N ≥ 4): the motion is the natural cubic spline through the
  /// (optionally tapered) x_k, i.e. its second derivatives M_k solve
  /// M_{k−1} + 4M_k + M_{k+1} = 6(x_{k+1} − 2x_k + x_{k−1})/h² with M_0 = M_{N−1} = 0, and it is
  /// represented exactly as a_k = M_k, v_0 = (x_1 − x_0)/h − h(2M_0 + M_1)/6. If `taper_s` > 0 the
  /// x_k are first multiplied by the cosine taper FadeEnvelope(taper_s, taper_s, T), so the motion
  /// starts and ends at rest at 0 (v_0 and v_{N−1} are then O(h²/taper_s³)·|x|, i.e. ≈ 0). With
  /// taper_s = 0 the record is reproduced at every node and v_0 is the spline slope (a velocity
  /// jump at t = 0 unless the record starts at rest).
  /// @throws ConfigError if N < 4, a sample is not finite, h ≤ 0, or 2·taper_s > T.
  static SampledExcitation FromDisplacement(std::vector<double> displacement_m,
                                            double sample_period_s, double taper_s = 0.0,
                                            std::string name = "sampled displacement");

  PlatformMotion Evaluate(double t_s) const noexcept override;
  double duration_s() const noexcept override { return duration_s_; }
  std::string name() const override { return name_; }

  /// Grid spacing h [s].
  double sample_period_s() const noexcept { return sample_period_s_; }
  /// Number of nodes N.
  std::size_t size() const noexcept { return acceleration_.size(); }
  /// Node accelerations a_k [m/s²].
  const std::vector<double>& acceleration_samples() const noexcept { return acceleration_; }
  /// Node velocities v_k [m/s].
  const std::vector<double>& velocity_samples() const noexcept { return velocity_; }
  /// Node displacements x_k [m].
  const std::vector<double>& displacement_samples() const noexcept { return displacement_; }

 private:
  std::vector<double> acceleration_;
  std::vector<double> velocity_;
  std::vector<double> displacement_;
  double sample_period_s_ = 0.0;
  double inverse_period_per_s_ = 0.0;
  double duration_s_ = 0.0;
  std::string name_;
};

}  // namespace activeseat
