// ISO 7096 (earth-moving machinery) seat-test input spectral classes EM1–EM9.
#pragma once

#include <cstdint>

#include "plant/sampled_excitation.hpp"

namespace activeseat {

/// ISO 7096 input spectral classes.
enum class Iso7096Class { kEM1 = 1, kEM2, kEM3, kEM4, kEM5, kEM6, kEM7, kEM8, kEM9 };

/// Definition of one class: G(f) = G_max·|H_HP(f)|²·|H_LP(f)|² and its r.m.s. target.
/// Source: HVLab HRV Toolbox hvtestspectrum.m / hvtestsignal.m, which implement EN ISO 7096:2000
/// (standards.md §2.2). Butterworth sections use HVLab's Q values: 2 poles 0.7071; 4 poles 0.541,
/// 1.306; 8 poles 0.510, 0.601, 0.900, 2.563; EM5's low-pass is first order.
struct Iso7096ClassSpec {
  const char* name;               ///< "EM1" … "EM9"
  double highpass_hz;             ///< high-pass corner [Hz]
  int highpass_poles;             ///< high-pass order (2, 4 or 8)
  double lowpass_hz;              ///< low-pass corner [Hz]
  int lowpass_poles;              ///< low-pass order (1, 2, 4 or 8)
  double g_max_m2_per_s4_per_hz;  ///< G_max [(m/s²)²/Hz]
  double target_rms_m_per_s2;     ///< unweighted r.m.s. inside the band [m/s²]
  double band_low_hz;             ///< lower edge of the 8-pole r.m.s. band [Hz] (0.89)
  double band_high_hz;            ///< upper edge of the 8-pole r.m.s. band [Hz] (11.22 or 17.78)
};

/// The specification of `em_class`. EM7: hvtestsignal.m targets 2.36 m/s², but its own PSD
/// (G_max = 9.25, 8-pole 3.0 / 3.5 Hz, identical to ISO 5007 AG1, whose target is 2.26) integrates
/// to 2.26 m/s² in the band; we use 2.26 so that the generated PSD matches G(f) (standards.md §2.2
/// flags the inconsistency). @throws ConfigError("em_class") for a value outside EM1 … EM9.
const Iso7096ClassSpec& Iso7096Spec(Iso7096Class em_class);

/// Target one-sided acceleration PSD G(f) [(m/s²)²/Hz] of `em_class` at `f_hz` ≥ 0.
/// @throws ConfigError("em_class") for an invalid class.
double Iso7096TargetPsd(Iso7096Class em_class, double f_hz);

/// |H_band(f)| of the class's r.m.s. band: 8-pole Butterworth high-pass at band_low_hz times 8-pole
/// low-pass at band_high_hz (HVLab `bandrms`). @throws ConfigError("em_class") for an invalid
/// class.
double Iso7096BandGain(Iso7096Class em_class, double f_hz);

/// Parameters of Iso7096Excitation.
struct Iso7096Params {
  /// Input spectral class. Default EM3 (wheel loaders, the only confirmed mapping, standards.md
  /// §2.2).
  Iso7096Class em_class = Iso7096Class::kEM3;
  /// Record length T [s], rounded to the sample grid. Default 60 s.
  double duration_s = 60.0;
  /// fs: grid rate [Hz], ≥ 100 (HVLab's minimum for seat testing). Default 200 Hz.
  double sample_rate_hz = 200.0;
  /// Cosine taper at each end [s], [0, T/2]. Default 0.5 s (HVLab hvtestsignal.m).
  double taper_s = 0.5;
  /// Random seed; equal seeds give identical records (see SynthesizeGaussianRecord).
  std::uint64_t seed = 1;
};

/// Seeded Gaussian platform acceleration with the PSD of an ISO 7096 class. As in HVLab, the record
/// is shaped with the class filters and then scaled so that its unweighted r.m.s. inside the band
/// (Iso7096BandGain, applied as a zero-phase filter to the N = round(T·fs) + 1 untapered samples)
/// equals target_rms_m_per_s2 exactly; then the taper is applied. Differences from hvtestsignal.m:
/// the shaping is done exactly in the frequency domain (SynthesizeGaussianRecord with G(f), no
/// bilinear-filter warping), and the 0.5 s cosine taper is applied to the displacement that comes
/// with the record (SampledExcitation::FromDisplacement) instead of to the acceleration, so the
/// platform starts and ends at rest at 0 with no velocity or displacement drift. Inside the record
/// the acceleration is the shaped, scaled one. Immutable; RT-safe Evaluate.
class Iso7096Excitation : public SampledExcitation {
 public:
  /// @throws ConfigError naming the offending field of `params`.
  explicit Iso7096Excitation(const Iso7096Params& params);

  /// The parameters as given.
  const Iso7096Params& params() const noexcept { return params_; }
  /// The class specification.
  const Iso7096ClassSpec& spec() const noexcept { return *spec_; }
  /// Iso7096TargetPsd of this class [(m/s²)²/Hz].
  double TargetPsd(double f_hz) const noexcept;

 private:
  Iso7096Params params_;
  const Iso7096ClassSpec* spec_;
};

}  // namespace activeseat
