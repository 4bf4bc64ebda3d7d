#include "metrics/iso2631_weighting.hpp"

#include <cmath>
#include <limits>

#include "common/config_error.hpp"

namespace activeseat {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrtHalf = 0.70710678118654752440;  // Q1 = Q2 = 1/√2

/// One analog 2nd-order section N(s)/D(s), N = n0 + n1 s + n2 s², D = d0 + d1 s + d2 s².
struct AnalogSection {
  double n0, n1, n2, d0, d1, d2;
  double prewarp_rad_s;      // characteristic frequency ω_p used for prewarping
  bool band_limit_low_pass;  // the H_l stage (may sit above Nyquist)
  const char* corner_name;   // for error messages
  double corner_hz;          // highest corner of the section (must be < fs/2 unless band limit)
};

/// The non-trivial stages of the ISO 8041-1 cascade, in the order H_h, H_l, H_t, H_s.
int AnalogSections(const WeightingParameters& p, std::array<AnalogSection, 4>* out) {
  int n = 0;
  if (std::isfinite(p.f1_hz)) {  // H_h = (s/ω1)² / (1 + s/(Q1 ω1) + (s/ω1)²)
    const double w1 = 2.0 * kPi * p.f1_hz;
    (*out)[n++] = {0.0,   0.0,  1.0 / (w1 * w1), 1.0, 1.0 / (kSqrtHalf * w1), 1.0 / (w1 * w1), w1,
                   false, "f1", p.f1_hz};
  }
  if (std::isfinite(p.f2_hz)) {  // H_l = 1 / (1 + s/(Q2 ω2) + (s/ω2)²)
    const double w2 = 2.0 * kPi * p.f2_hz;
    (*out)[n++] = {1.0, 0.0,  0.0,  1.0,    1.0 / (kSqrtHalf * w2), 1.0 / (w2 * w2),
                   w2,  true, "f2", p.f2_hz};
  }
  if (std::isfinite(p.f3_hz) || std::isfinite(p.f4_hz) || p.k != 1.0) {
    // H_t = K (1 + s/ω3) / (1 + s/(Q4 ω4) + (s/ω4)²); 1/∞ = 0 removes an absent corner.
    const double w3 = 2.0 * kPi * p.f3_hz;
    const double w4 = 2.0 * kPi * p.f4_hz;
    const double inv_w4 = std::isfinite(w4) ? 1.0 / w4 : 0.0;
    const double inv_w3 = std::isfinite(w3) ? 1.0 / w3 : 0.0;
    const bool f4_finite = std::isfinite(p.f4_hz);
    // With both corners absent the stage is the pure gain K: any ω_p works, no corner to check.
    const double wp = f4_finite ? w4 : (std::isfinite(w3) ? w3 : 2.0 * kPi);
    double corner = 0.0;
    if (std::isfinite(p.f3_hz)) corner = p.f3_hz;
    if (f4_finite) corner = std::fmax(corner, p.f4_hz);
    (*out)[n++] = {p.k,   p.k * inv_w3,  0.0,
                   1.0,   inv_w4 / p.q4, inv_w4 * inv_w4,
                   wp,    false,         f4_finite ? "f4" : "f3",
                   corner};
  }
  if (std::isfinite(p.f5_hz) && std::isfinite(p.f6_hz)) {
    // H_s = (ω5/ω6)² (1 + s/(Q5 ω5) + (s/ω5)²) / (1 + s/(Q6 ω6) + (s/ω6)²)
    const double w5 = 2.0 * kPi * p.f5_hz;
    const double w6 = 2.0 * kPi * p.f6_hz;
    const double g = (w5 / w6) * (w5 / w6);
    (*out)[n++] = {g,
                   g / (p.q5 * w5),
                   g / (w5 * w5),
                   1.0,
                   1.0 / (p.q6 * w6),
                   1.0 / (w6 * w6),
                   std::sqrt(w5 * w6),
                   false,
                   p.f5_hz > p.f6_hz ? "f5" : "f6",
                   std::fmax(p.f5_hz, p.f6_hz)};
  }
  return n;
}

std::complex<double> EvalSection(const AnalogSection& s, std::complex<double> sv) {
  return (s.n0 + sv * (s.n1 + sv * s.n2)) / (s.d0 + sv * (s.d1 + sv * s.d2));
}

}  // namespace

std::string WeightingName(Weighting weighting) {
  switch (weighting) {
    case Weighting::kWk:
      return "Wk";
    case Weighting::kWd:
      return "Wd";
    case Weighting::kWc:
      return "Wc";
    case Weighting::kWe:
      return "We";
    case Weighting::kWf:
      return "Wf";
    case Weighting::kWj:
      return "Wj";
    case Weighting::kWb:
      return "Wb";
  }
  throw ConfigError("weighting",
                    "= " + std::to_string(static_cast<int>(weighting)) + " (unknown weighting)");
}

WeightingParameters GetWeightingParameters(Weighting weighting) {
  // ISO 8041-1 Table 3 (via standards.md §1.2): f1 f2 f3 f4 Q4 f5 Q5 f6 Q6 K.
  switch (weighting) {
    case Weighting::kWk:
      return {0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0};
    case Weighting::kWd:
      return {0.4, 100.0, 2.0, 2.0, 0.63, kInf, 1.0, kInf, 1.0, 1.0};
    case Weighting::kWc:
      return {0.4, 100.0, 8.0, 8.0, 0.63, kInf, 1.0, kInf, 1.0, 1.0};
    case Weighting::kWe:
      return {0.4, 100.0, 1.0, 1.0, 0.63, kInf, 1.0, kInf, 1.0, 1.0};
    case Weighting::kWf:
      return {0.08, 0.63, kInf, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0};
    case Weighting::kWj:
      return {0.4, 100.0, kInf, kInf, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0};
    case Weighting::kWb:
      return {0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024};
  }
  throw ConfigError("weighting",
                    "= " + std::to_string(static_cast<int>(weighting)) + " (unknown weighting)");
}

std::complex<double> WeightingResponse(Weighting weighting, double f_hz) {
  RequireFinite("f_hz", f_hz);
  std::array<AnalogSection, 4> sections;
  const int n = AnalogSections(GetWeightingParameters(weighting), &sections);
  const std::complex<double> s(0.0, 2.0 * kPi * f_hz);
  std::complex<double> h(1.0, 0.0);
  for (int i = 0; i < n; ++i) h *= EvalSection(sections[i], s);
  return h;
}

WeightingFilterCoefficients DesignWeightingFilter(Weighting weighting, double fs_hz,
                                                  Discretization method) {
  RequirePositive("fs_hz", fs_hz);
  std::array<AnalogSection, 4> sections;
  const int n = AnalogSections(GetWeightingParameters(weighting), &sections);
  WeightingFilterCoefficients out;
  out.weighting = weighting;
  out.fs_hz = fs_hz;
  out.method = method;
  const double nyquist_hz = 0.5 * fs_hz;
  for (int i = 0; i < n; ++i) {
    const AnalogSection& s = sections[i];
    if (!s.band_limit_low_pass && s.corner_hz >= nyquist_hz) {
      throw ConfigError("fs_hz", "= " + FormatValue(fs_hz) + " (must exceed 2*" + s.corner_name +
                                     " = " + FormatValue(2.0 * s.corner_hz) + " Hz for " +
                                     WeightingName(weighting) + ")");
    }
    double c = 2.0 * fs_hz;
    if (method == Discretization::kPrewarpedBilinear) {
      const double half_angle = s.prewarp_rad_s / (2.0 * fs_hz);
      // A band limit at/above Nyquist: the limit c -> 0 maps the section to N(0)/D(0) = 1, so it is
      // omitted instead of emitting a biquad with cancelling pole/zero pairs at z = -1.
      if (half_angle >= 0.5 * kPi) continue;
      c = s.prewarp_rad_s / std::tan(half_angle);
    }
    // N(s)(1 + z⁻¹)² with s = c (1 − z⁻¹)/(1 + z⁻¹), likewise D.
    const double c2 = c * c;
    const double b0 = s.n0 + s.n1 * c + s.n2 * c2;
    const double b1 = 2.0 * (s.n0 - s.n2 * c2);
    const double b2 = s.n0 - s.n1 * c + s.n2 * c2;
    const double a0 = s.d0 + s.d1 * c + s.d2 * c2;
    const double a1 = 2.0 * (s.d0 - s.d2 * c2);
    const double a2 = s.d0 - s.d1 * c + s.d2 * c2;
    out.sections[out.num_sections++] = {b0 / a0, b1 / a0, b2 / a0, a1 / a0, a2 / a0};
  }
  return out;
}

WeightingFilter::WeightingFilter(Weighting weighting, double fs_hz, Discretization method)
    : coefficients_(DesignWeightingFilter(weighting, fs_hz, method)) {}

WeightingFilter::WeightingFilter(const WeightingFilterCoefficients& coefficients)
    : coefficients_(coefficients) {
  if (coefficients.num_sections < 0 || coefficients.num_sections > kMaxWeightingSections) {
    throw ConfigError("coefficients.num_sections",
                      "= " + std::to_string(coefficients.num_sections) + " (must be in [0, " +
                          std::to_string(kMaxWeightingSections) + "])");
  }
}

void WeightingFilter::Reset() noexcept {
  for (auto& s : state_) s = {0.0, 0.0};
}

double WeightingFilter::Step(double x) noexcept {
  double v = x;
  for (int i = 0; i < coefficients_.num_sections; ++i) {
    const Biquad& q = coefficients_.sections[i];
    std::array<double, 2>& z = state_[i];
    const double y = q.b0 * v + z[0];
    z[0] = q.b1 * v - q.a1 * y + z[1];
    z[1] = q.b2 * v - q.a2 * y;
    v = y;
  }
  return v;
}

std::vector<double> WeightingFilter::Filter(const std::vector<double>& x) const {
  WeightingFilter work(coefficients_);  // zero state; this object is left untouched
  std::vector<double> y(x.size());
  for (std::size_t n = 0; n < x.size(); ++n) y[n] = work.Step(x[n]);
  return y;
}

std::complex<double> WeightingFilter::FrequencyResponse(double f_hz) const {
  RequireFinite("f_hz", f_hz);
  const std::complex<double> zi = std::polar(1.0, -2.0 * kPi * f_hz / coefficients_.fs_hz);
  std::complex<double> h(1.0, 0.0);
  for (int i = 0; i < coefficients_.num_sections; ++i) {
    const Biquad& q = coefficients_.sections[i];
    h *= (q.b0 + zi * (q.b1 + zi * q.b2)) / (1.0 + zi * (q.a1 + zi * q.a2));
  }
  return h;
}

std::vector<double> ApplyWeighting(const std::vector<double>& a, double fs_hz, Weighting weighting,
                                   Discretization method) {
  return WeightingFilter(weighting, fs_hz, method).Filter(a);
}

}  // namespace activeseat
