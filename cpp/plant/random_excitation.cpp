#include "plant/random_excitation.hpp"

#include <cstdio>
#include <utility>

#include "common/config_error.hpp"
#include "common/dsp.hpp"
#include "plant/spectral_synthesis.hpp"

namespace activeseat {
namespace {

double FlatPsd(const BandLimitedRandomParams& p, double f_hz) {
  if (f_hz < p.low_frequency_hz || f_hz > p.high_frequency_hz) return 0.0;
  return p.rms_acceleration_m_per_s2 * p.rms_acceleration_m_per_s2 /
         (p.high_frequency_hz - p.low_frequency_hz);
}

SampledExcitation Build(const BandLimitedRandomParams& p) {
  RequirePositive("rms_acceleration_m_per_s2", p.rms_acceleration_m_per_s2);
  RequirePositive("low_frequency_hz", p.low_frequency_hz);
  const std::size_t n = RecordNodes(p.duration_s, p.sample_rate_hz);
  RequireInRange("high_frequency_hz", p.high_frequency_hz, p.low_frequency_hz,
                 0.5 * p.sample_rate_hz);
  if (p.high_frequency_hz == p.low_frequency_hz) {
    throw ConfigError("high_frequency_hz",
                      "= " + FormatValue(p.high_frequency_hz) + " (must exceed low_frequency_hz)");
  }
  SynthesizedRecord record =
      SynthesizeGaussianRecord([&p](double f) { return FlatPsd(p, f); },
                               SpectrumQuantity::kAcceleration, n, p.sample_rate_hz, p.seed);
  const double rms = Rms(record.acceleration_m_per_s2);
  if (!(rms > 0.0)) {
    throw ConfigError("high_frequency_hz", "= " + FormatValue(p.high_frequency_hz) +
                                               " (the band holds no frequency bin; widen it or "
                                               "lengthen duration_s)");
  }
  const double scale = p.rms_acceleration_m_per_s2 / rms;
  for (double& x : record.displacement_m) x *= scale;
  char name[128];
  std::snprintf(name, sizeof(name), "band-limited random %g-%g Hz, %g m/s² rms, seed %llu",
                p.low_frequency_hz, p.high_frequency_hz, p.rms_acceleration_m_per_s2,
                static_cast<unsigned long long>(p.seed));
  return SampledExcitation::FromDisplacement(std::move(record.displacement_m),
                                             1.0 / p.sample_rate_hz, p.taper_s, name);
}

}  // namespace

BandLimitedRandomExcitation::BandLimitedRandomExcitation(const BandLimitedRandomParams& params)
    : SampledExcitation(Build(params)), params_(params) {}

double BandLimitedRandomExcitation::TargetPsd(double f_hz) const noexcept {
  return FlatPsd(params_, f_hz);
}

}  // namespace activeseat
