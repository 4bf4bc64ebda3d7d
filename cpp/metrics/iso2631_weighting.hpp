// ISO 8041-1 / ISO 2631-1 frequency weightings: analog reference response and discrete IIR filter.
#pragma once

#include <array>
#include <complex>
#include <string>
#include <vector>

namespace activeseat {

/// Frequency weightings of ISO 8041-1:2017 Table 3 (ISO 2631-1:1997 Annex A; Wb from ISO 2631-4).
/// Whole-body use: Wk vertical z on the seat surface, Wd horizontal x/y, Wc seat-back x, We
/// rotational, Wf motion sickness, Wj recumbent head, Wb rail vehicles.
enum class Weighting { kWk, kWd, kWc, kWe, kWf, kWj, kWb };

/// Short name of a weighting ("Wk", "Wd", ...).
std::string WeightingName(Weighting weighting);

/// Parameters of the ISO 8041-1 weighting cascade H = H_h·H_l·H_t·H_s (ISO 8041-1 Table 3).
/// A stage whose corner frequency is +infinity collapses to 1. Q1 = Q2 = 1/√2 for every weighting.
struct WeightingParameters {
  double f1_hz;  ///< band-limiting high-pass corner f1 [Hz] (2nd-order Butterworth, Q1 = 1/√2)
  double f2_hz;  ///< band-limiting low-pass corner f2 [Hz] (2nd-order Butterworth, Q2 = 1/√2)
  double f3_hz;  ///< acceleration-velocity transition numerator corner f3 [Hz]
  double f4_hz;  ///< acceleration-velocity transition denominator corner f4 [Hz]
  double q4;     ///< transition quality factor Q4 [-]
  double f5_hz;  ///< upward-step numerator corner f5 [Hz]
  double q5;     ///< upward-step numerator quality factor Q5 [-]
  double f6_hz;  ///< upward-step denominator corner f6 [Hz]
  double q6;     ///< upward-step denominator quality factor Q6 [-]
  double k;      ///< gain factor K of the transition stage [-]
};

/// Table-3 parameters of `weighting` (ISO 8041-1 Table 3 via phonometry `_WEIGHTINGS` and the
/// Larson Davis HVM200 manual Table 3.1; absent stages have corner frequency +infinity).
WeightingParameters GetWeightingParameters(Weighting weighting);

/// Analog reference response H(j2πf) of the weighting, ISO 8041-1 Formula (5):
///   H = H_h·H_l·H_t·H_s with s = j2πf, ω_i = 2πf_i,
///   H_h = s²/(s² + ω1 s/Q1 + ω1²),  H_l = 1/(1 + s/(Q2 ω2) + (s/ω2)²),
///   H_t = K (1 + s/ω3)/(1 + s/(Q4 ω4) + (s/ω4)²),
///   H_s = (ω5/ω6)² (1 + s/(Q5 ω5) + (s/ω5)²)/(1 + s/(Q6 ω6) + (s/ω6)²).
/// @param f_hz frequency f [Hz], any finite value (negative f gives the complex conjugate).
/// @return the complex gain [-]; |H| is the ISO 2631-1 Table 3 weighting factor, arg H its phase.
/// @throws ConfigError if f_hz is not finite.
std::complex<double> WeightingResponse(Weighting weighting, double f_hz);

/// How each analog 2nd-order section is mapped to a digital biquad, s = c·(1 − z⁻¹)/(1 + z⁻¹).
enum class Discretization {
  /// c = ω_p / tan(ω_p/(2 fs)), matching each section exactly at its own characteristic frequency
  /// ω_p (HVLab practice). Default.
  kPrewarpedBilinear,
  /// c = 2 fs for every section (plain Tustin; Project Chrono practice).
  kBilinear,
};

/// One digital 2nd-order section y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x.
struct Biquad {
  double b0 = 1.0;  ///< numerator coefficient of z⁰ [-]
  double b1 = 0.0;  ///< numerator coefficient of z⁻¹ [-]
  double b2 = 0.0;  ///< numerator coefficient of z⁻² [-]
  double a1 = 0.0;  ///< denominator coefficient of z⁻¹ (a0 = 1) [-]
  double a2 = 0.0;  ///< denominator coefficient of z⁻² [-]
};

/// Maximum number of biquads of a weighting filter (one per cascade stage).
inline constexpr int kMaxWeightingSections = 4;

/// Constant coefficients of a discrete weighting filter: a cascade of `num_sections` biquads.
struct WeightingFilterCoefficients {
  Weighting weighting = Weighting::kWk;                        ///< the weighting realised
  double fs_hz = 0.0;                                          ///< sample rate fs [Hz]
  Discretization method = Discretization::kPrewarpedBilinear;  ///< the discretization used
  int num_sections = 0;  ///< number of used entries of `sections` (stages equal to 1 are omitted)
  std::array<Biquad, kMaxWeightingSections> sections{};  ///< the biquads, applied in order
};

/// Designs the discrete weighting filter: each non-trivial stage H_h, H_l, H_t, H_s of
/// WeightingResponse() becomes one biquad by the bilinear transform (see Discretization).
/// Prewarp frequencies: ω1 for H_h, ω2 for H_l, ω4 (ω3 if ω4 = ∞) for H_t, √(ω5 ω6) for H_s.
/// A band-limiting low-pass whose corner f2 is at or above Nyquist (fs/2) cannot be prewarped; in
/// kPrewarpedBilinear it takes the limit c → 0 of the prewarp formula, i.e. unity gain, and is
/// omitted from the cascade.
///
/// Sample-rate guidance (standards.md §1.4, magnitude error of Wk against the analog response):
/// ISO-8041-class accuracy over the whole 0.5–80 Hz range needs fs >= 500 Hz prewarped (−3.1 % at
/// 63 Hz, −5.7 % at 80 Hz) or fs >= 1 kHz plain bilinear; for seat work (1–20 Hz, ISO 7096) fs >=
/// 200 Hz keeps the error below 2 % up to 16 Hz.
/// @param fs_hz sample rate fs [Hz]; must exceed twice every shaping corner frequency (f1, f3, f4,
///   f5, f6; not the band limit f2).
/// @return the coefficients; the initial filter state is zero.
/// @throws ConfigError if fs_hz is not finite and > 0 or is too low for the weighting.
WeightingFilterCoefficients DesignWeightingFilter(
    Weighting weighting, double fs_hz, Discretization method = Discretization::kPrewarpedBilinear);

/// Discrete ISO 8041-1 weighting filter: a biquad cascade (transposed direct form II) designed by
/// DesignWeightingFilter(). Holds constant coefficients plus a small fixed-size state.
class WeightingFilter {
 public:
  /// Designs the filter for `weighting` at sample rate fs_hz [Hz]; see DesignWeightingFilter().
  /// Not RT-safe (validates, may throw ConfigError).
  WeightingFilter(Weighting weighting, double fs_hz,
                  Discretization method = Discretization::kPrewarpedBilinear);
  /// Wraps already designed coefficients; state starts at zero.
  /// @throws ConfigError if coefficients.num_sections is outside [0, kMaxWeightingSections].
  explicit WeightingFilter(const WeightingFilterCoefficients& coefficients);

  /// The constant coefficients.
  const WeightingFilterCoefficients& coefficients() const noexcept { return coefficients_; }

  /// Sets the state to zero (as at construction). RT-safe.
  void Reset() noexcept;

  /// Filters one sample: returns the weighted value a_w[n] [input unit] of input sample x = a[n]
  /// and advances the state. RT-safe: noexcept, allocation-free, O(num_sections).
  double Step(double x) noexcept;

  /// Filters a whole record a[0..N) from zero state and returns a_w[0..N) [input unit]. Does not
  /// touch this object's state. Not RT-safe (allocates the result).
  std::vector<double> Filter(const std::vector<double>& x) const;

  /// Digital frequency response H(e^{j2πf/fs}) of the cascade at f_hz [Hz] [-].
  std::complex<double> FrequencyResponse(double f_hz) const;

 private:
  WeightingFilterCoefficients coefficients_;
  std::array<std::array<double, 2>, kMaxWeightingSections> state_{};
};

/// Convenience: weights a whole record a [m/s²] sampled at fs_hz [Hz] from zero filter state,
/// a_w = WeightingFilter(weighting, fs_hz, method).Filter(a). Returns a_w [m/s²].
/// @throws ConfigError as DesignWeightingFilter().
std::vector<double> ApplyWeighting(const std::vector<double>& a, double fs_hz, Weighting weighting,
                                   Discretization method = Discretization::kPrewarpedBilinear);

}  // namespace activeseat
