#include "plant/iso8608_road.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

#include "common/config_error.hpp"
#include "plant/spectral_synthesis.hpp"

namespace activeseat {
namespace {

constexpr double kN0CyclesPerM = 0.1;  // ISO 8608 reference spatial frequency n0

double TemporalPsd(const Iso8608RoadParams& p, double f_hz) {
  if (!(f_hz > 0.0) || f_hz > p.max_frequency_hz) return 0.0;
  const double f_c = p.cutoff_cycles_per_m * p.speed_m_per_s;
  return Iso8608ReferencePsd(p.road_class) * kN0CyclesPerM * kN0CyclesPerM * p.speed_m_per_s /
         (f_hz * f_hz + f_c * f_c);
}

SampledExcitation Build(const Iso8608RoadParams& p) {
  const int index = static_cast<int>(p.road_class);
  if (index < 0 || index > static_cast<int>(Iso8608Class::kH)) {
    throw ConfigError("road_class", "= " + std::to_string(index) + " (must be A … H)");
  }
  RequirePositive("speed_m_per_s", p.speed_m_per_s);
  const std::size_t n = RecordNodes(p.duration_s, p.sample_rate_hz);
  RequireNonNegative("cutoff_cycles_per_m", p.cutoff_cycles_per_m);
  RequireInRange("max_frequency_hz", p.max_frequency_hz, 0.0, 0.5 * p.sample_rate_hz);
  if (!(p.max_frequency_hz > p.cutoff_cycles_per_m * p.speed_m_per_s)) {
    throw ConfigError("max_frequency_hz", "= " + FormatValue(p.max_frequency_hz) +
                                              " (must exceed the cut-off cutoff_cycles_per_m·"
                                              "speed_m_per_s = " +
                                              FormatValue(p.cutoff_cycles_per_m * p.speed_m_per_s) +
                                              " Hz)");
  }
  SynthesizedRecord record =
      SynthesizeGaussianRecord([&p](double f) { return TemporalPsd(p, f); },
                               SpectrumQuantity::kDisplacement, n, p.sample_rate_hz, p.seed);
  char name[128];
  std::snprintf(name, sizeof(name), "ISO 8608 class %s road at %g m/s, seed %llu",
                Iso8608ClassName(p.road_class), p.speed_m_per_s,
                static_cast<unsigned long long>(p.seed));
  return SampledExcitation::FromDisplacement(std::move(record.displacement_m),
                                             1.0 / p.sample_rate_hz, p.taper_s, name);
}

}  // namespace

const char* Iso8608ClassName(Iso8608Class road_class) noexcept {
  static constexpr const char* kNames[] = {"A", "B", "C", "D", "E", "F", "G", "H"};
  const int i = static_cast<int>(road_class);
  return i >= 0 && i < 8 ? kNames[i] : "?";
}

double Iso8608ReferencePsd(Iso8608Class road_class) noexcept {
  return 16e-6 * std::pow(4.0, static_cast<int>(road_class));
}

double Iso8608SpatialPsd(Iso8608Class road_class, double n_cycles_per_m) noexcept {
  const double ratio = n_cycles_per_m / kN0CyclesPerM;
  return Iso8608ReferencePsd(road_class) / (ratio * ratio);
}

Iso8608RoadExcitation::Iso8608RoadExcitation(const Iso8608RoadParams& params)
    : SampledExcitation(Build(params)), params_(params) {}

double Iso8608RoadExcitation::TargetDisplacementPsd(double f_hz) const noexcept {
  return TemporalPsd(params_, f_hz);
}

}  // namespace activeseat
