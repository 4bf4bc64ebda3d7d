#include "plant/iso7096_spectrum.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

#include "common/config_error.hpp"
#include "common/dsp.hpp"
#include "plant/spectral_synthesis.hpp"

namespace activeseat {
namespace {

// standards.md §2.2, from HVLab hvtestspectrum.m / hvtestsignal.m (EM7 target: see Iso7096Spec).
constexpr Iso7096ClassSpec kSpecs[] = {
    {"EM1", 1.5, 4, 2.5, 4, 2.82, 1.71, 0.89, 11.22},
    {"EM2", 1.5, 4, 3.0, 4, 2.72, 2.05, 0.89, 11.22},
    {"EM3", 1.5, 4, 3.0, 4, 1.93, 1.73, 0.89, 11.22},
    {"EM4", 1.5, 4, 3.0, 4, 0.60, 0.96, 0.89, 11.22},
    {"EM5", 1.5, 4, 3.5, 1, 1.11, 1.94, 0.89, 17.78},
    {"EM6", 6.5, 2, 9.0, 2, 0.79, 1.65, 0.89, 17.78},
    {"EM7", 3.0, 8, 3.5, 8, 9.25, 2.26, 0.89, 11.22},
    {"EM8", 3.0, 4, 3.0, 2, 1.45, 1.05, 0.89, 17.78},
    {"EM9", 3.5, 4, 4.0, 2, 2.10, 1.63, 0.89, 17.78},
};

constexpr double kQ2[] = {0.7071};
constexpr double kQ4[] = {0.541, 1.306};
constexpr double kQ8[] = {0.510, 0.601, 0.900, 2.563};

// |H|² of a 2-pole section at f for corner fc and quality Q: numerator f⁴ (high-pass) or fc⁴.
double SectionGain2(double f, double fc, double q, bool highpass) {
  const double d = fc * fc - f * f;
  const double denominator = d * d + (f * fc / q) * (f * fc / q);
  return (highpass ? f * f * f * f : fc * fc * fc * fc) / denominator;
}

// |H(f)|² of a Butterworth cascade of `poles` (1, 2, 4 or 8) with the HVLab Q values.
double ButterworthGain2(double f, double fc, int poles, bool highpass) {
  if (poles == 1) return highpass ? f * f / (f * f + fc * fc) : fc * fc / (f * f + fc * fc);
  const double* q = poles == 2 ? kQ2 : poles == 4 ? kQ4 : kQ8;
  double g = 1.0;
  for (int i = 0; i < poles / 2; ++i) g *= SectionGain2(f, fc, q[i], highpass);
  return g;
}

double TargetPsdOf(const Iso7096ClassSpec& s, double f_hz) {
  return s.g_max_m2_per_s4_per_hz * ButterworthGain2(f_hz, s.highpass_hz, s.highpass_poles, true) *
         ButterworthGain2(f_hz, s.lowpass_hz, s.lowpass_poles, false);
}

double BandGainOf(const Iso7096ClassSpec& s, double f_hz) {
  return std::sqrt(ButterworthGain2(f_hz, s.band_low_hz, 8, true) *
                   ButterworthGain2(f_hz, s.band_high_hz, 8, false));
}

SampledExcitation Build(const Iso7096Params& p) {
  const Iso7096ClassSpec& spec = Iso7096Spec(p.em_class);
  if (!(p.sample_rate_hz >= 100.0)) {
    throw ConfigError("sample_rate_hz", "= " + FormatValue(p.sample_rate_hz) +
                                            " (must be >= 100 Hz for seat testing)");
  }
  const std::size_t n = RecordNodes(p.duration_s, p.sample_rate_hz);
  SynthesizedRecord record =
      SynthesizeGaussianRecord([&spec](double f) { return TargetPsdOf(spec, f); },
                               SpectrumQuantity::kAcceleration, n, p.sample_rate_hz, p.seed);
  const double band_rms = Rms(ZeroPhaseFilter(record.acceleration_m_per_s2, p.sample_rate_hz,
                                              [&spec](double f) { return BandGainOf(spec, f); }));
  const double scale = spec.target_rms_m_per_s2 / band_rms;
  for (double& x : record.displacement_m) x *= scale;
  char name[96];
  std::snprintf(name, sizeof(name), "ISO 7096 %s, %g m/s² band rms, seed %llu", spec.name,
                spec.target_rms_m_per_s2, static_cast<unsigned long long>(p.seed));
  return SampledExcitation::FromDisplacement(std::move(record.displacement_m),
                                             1.0 / p.sample_rate_hz, p.taper_s, name);
}

}  // namespace

const Iso7096ClassSpec& Iso7096Spec(Iso7096Class em_class) {
  const int i = static_cast<int>(em_class);
  if (i < 1 || i > 9)
    throw ConfigError("em_class", "= " + std::to_string(i) + " (must be EM1 … EM9)");
  return kSpecs[i - 1];
}

double Iso7096TargetPsd(Iso7096Class em_class, double f_hz) {
  return TargetPsdOf(Iso7096Spec(em_class), f_hz);
}

double Iso7096BandGain(Iso7096Class em_class, double f_hz) {
  return BandGainOf(Iso7096Spec(em_class), f_hz);
}

Iso7096Excitation::Iso7096Excitation(const Iso7096Params& params)
    : SampledExcitation(Build(params)), params_(params), spec_(&Iso7096Spec(params.em_class)) {}

double Iso7096Excitation::TargetPsd(double f_hz) const noexcept {
  return TargetPsdOf(*spec_, f_hz);
}

}  // namespace activeseat
