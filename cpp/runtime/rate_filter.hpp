// Band-limited differentiator: the deformation-rate estimate of the runtime controllers.
#pragma once

#include <cmath>

namespace activeseat {

/// Rate estimate ẋ̂ of a sampled displacement x_k: the Tustin (bilinear) discretisation of the
/// band-limited differentiator
///
///   H(s) = ω_f·s / (s + ω_f),     ω_f = 2π·f_f,
///
///   ẋ̂_k = ((2 − ω_f·T)·ẋ̂_{k−1} + 2·ω_f·(x_k − x_{k−1})) / (2 + ω_f·T).
///
/// The rig has no velocity sensor (math.md §1.2: ẋ "by differentiation"), so ẋ is estimated from
/// the laser displacement sensors. Accuracy: Tustin maps the analog frequency ω_a = (2/T)·tan(ωT/2)
/// to ω, so for a sine of angular frequency ω the estimate is
///
///   ẋ̂ / (jω·x) = (ω_a/ω) / (1 + j·ω_a/ω_f)       (exactly, in steady state),
///
/// i.e. gain 1/√(1 + (ω/ω_f)²) (times the warping factor ω_a/ω ≥ 1, 1.0013 at 10 Hz, T = 2 ms)
/// and phase lag atan(ω_a/ω_f). At f_f = 50 Hz and T = 2 ms: gain −0.5 %, lag 5.7° at 5 Hz;
/// −1.8 %, lag 11.3° at 10 Hz; at low frequency the lag is a time delay of 1/ω_f = 3.2 ms. The gain
/// at Nyquist is ω_f (sensor noise is amplified by at most ω_f, not by 2/T as for a raw
/// difference). Filters of this kind are stable for any ω_f·T > 0 (pole (2 − ω_f T)/(2 + ω_f T)
/// inside the unit circle).
///
/// The first Step after construction or Reset primes the filter (x_{k−1} := x_k, ẋ̂ = 0), so a
/// sensor offset produces no derivative kick. RT-safe: Step and Reset are noexcept and
/// allocation-free. The sample time is passed per step, so a caller with a varying T works.
class BandLimitedDifferentiator {
 public:
  /// `cutoff_hz` = f_f > 0 (validated by the owner; not checked here).
  explicit BandLimitedDifferentiator(double cutoff_hz = 50.0) noexcept
      : omega_f_(2.0 * M_PI * cutoff_hz) {}

  /// Back to rest: the next Step primes the filter. RT-safe.
  void Reset() noexcept {
    primed_ = false;
    x_prev_ = rate_ = 0.0;
  }

  /// One sample x_k [m] with sample time T = `sample_time_s` > 0 [s]; returns ẋ̂_k [m/s]. RT-safe.
  double Step(double x, double sample_time_s) noexcept {
    if (!primed_) {
      x_prev_ = x;
      rate_ = 0.0;
      primed_ = true;
      return rate_;
    }
    const double c = omega_f_ * sample_time_s;
    rate_ = ((2.0 - c) * rate_ + 2.0 * omega_f_ * (x - x_prev_)) / (2.0 + c);
    x_prev_ = x;
    return rate_;
  }

  /// The latest estimate ẋ̂_k [m/s].
  double rate() const noexcept { return rate_; }
  /// ω_f [rad/s].
  double cutoff_rad_per_s() const noexcept { return omega_f_; }

 private:
  double omega_f_;
  bool primed_ = false;
  double x_prev_ = 0.0;
  double rate_ = 0.0;
};

}  // namespace activeseat
