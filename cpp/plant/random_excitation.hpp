// Seeded Gaussian random platform acceleration with a flat PSD in a frequency band.
#pragma once

#include <cstdint>

#include "plant/sampled_excitation.hpp"

namespace activeseat {

/// Parameters of BandLimitedRandomExcitation.
struct BandLimitedRandomParams {
  /// Target r.m.s. acceleration of the untapered record [m/s²], (0, ∞). Default 1.5 m/s² as the
  /// sine tests (math.md §5).
  double rms_acceleration_m_per_s2 = 1.5;
  /// f_lo: lower band edge [Hz], (0, f_hi). Default 0.5 Hz (math.md §5 test range).
  double low_frequency_hz = 0.5;
  /// f_hi: upper band edge [Hz], (f_lo, fs/2). Default 10 Hz (math.md §5 test range).
  double high_frequency_hz = 10.0;
  /// Record length T [s], rounded to the sample grid; T·fs ≥ 3.
  double duration_s = 60.0;
  /// fs: grid rate [Hz], (0, ∞). Default 200 Hz (≥ 10× the band; ISO 7096 needs ≥ 100 Hz).
  double sample_rate_hz = 200.0;
  /// Cosine taper of the displacement at each end [s], [0, T/2]
  /// (SampledExcitation::FromDisplacement).
  double taper_s = 0.5;
  /// Random seed; equal seeds give identical records (see SynthesizeGaussianRecord).
  std::uint64_t seed = 1;
};

/// Stationary Gaussian platform acceleration whose one-sided PSD is flat,
/// G = a_rms²/(f_hi − f_lo), for f_lo ≤ f ≤ f_hi and zero elsewhere. Built by
/// SynthesizeGaussianRecord (random Fourier coefficients, so the band edges are sharp to the
/// frequency resolution fs/M), then scaled so that the r.m.s. of the N = round(T·fs) + 1 untapered
/// acceleration samples equals the target exactly; the displacement that comes with it (the
/// spectrally double-integrated record, bounded and drift-free because the band excludes DC) is
/// tapered and represented by SampledExcitation::FromDisplacement. The platform therefore starts
/// and ends at rest at 0; inside the record the acceleration is the synthesized one. Immutable;
/// RT-safe Evaluate.
class BandLimitedRandomExcitation : public SampledExcitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit BandLimitedRandomExcitation(const BandLimitedRandomParams& params);

  /// The parameters as given.
  const BandLimitedRandomParams& params() const noexcept { return params_; }
  /// The target one-sided acceleration PSD G(f) [(m/s²)²/Hz].
  double TargetPsd(double f_hz) const noexcept;

 private:
  BandLimitedRandomParams params_;
};

}  // namespace activeseat
