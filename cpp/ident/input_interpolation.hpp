// Reconstruction of a sampled input between its samples, for the RK4 sub-steps of the fits and
// the simulations of cpp/ident (the same grid feeds both, so the fit's model is the simulator).
#pragma once

#include <string>
#include <vector>

namespace activeseat {

/// How a logged input u_k = u(t_k) (uniform step T) is continued between its samples. The
/// inputs are data, not parameters, so every model keeps the fit's autodiff exact.
///
/// A sinusoid of frequency f is reconstructed with a gain |H(f)| and a delay τ(f) (its
/// fundamental; the rest goes into images above the Nyquist frequency), ν = f·T:
///
/// | model                | H(ν)              | delay | ν = 0.1   | ν = 0.2   | ν = 0.3   |
/// |----------------------|-------------------|-------|-----------|-----------|-----------|
/// | kZoh                 | sinc(ν)·e^(−iπν)  | T/2   | −0.143 dB | −0.579 dB | −1.33 dB  |
/// | kLinear              | sinc²(ν)          | 0     | −0.287 dB | −1.16 dB  | −2.65 dB  |
/// | kCubic (Catmull–Rom) | kernel transform  | 0     | −0.016 dB | −0.238 dB | −1.06 dB  |
/// | kBandlimited…        | 1 (ν < ½)         | 0     | 0         | 0         | 0         |
///
/// (sinc(ν) = sin(πν)/(πν); kCubic: the Fourier transform of its kernel; the gains and delays
/// are checked in tests/python/test_identify_inputs.py). kZoh is exact for a DAC command
/// held by the drive; for a measured, band-limited signal it is a half-sample delay, which
/// biases a fit (damping most). kBandlimited is the trigonometric (FFT) interpolant, exact for
/// signals band-limited below the Nyquist frequency: kBandlimitedPeriodic treats the record as
/// one period (exact for a multisine with an integer number of periods in the record);
/// kBandlimited removes the straight line through the first and last sample, pads with zeros to
/// at least twice the length and adds the line back, so it does not wrap around (a few samples
/// at each end see the ringing of the truncation; drop them with skip_s).
enum class InputInterpolation : int {
  kZoh = 0,                  ///< zero-order hold: u(t) = u_k on [t_k, t_k+1)
  kLinear = 1,               ///< first-order hold: the straight line between samples
  kCubic = 2,                ///< Catmull–Rom cubic (linear in the first and last interval)
  kBandlimited = 3,          ///< FFT interpolation, detrended and zero-padded
  kBandlimitedPeriodic = 4,  ///< FFT interpolation, the record is one period
};

/// Lower-case name of a model ("zoh", "linear", "cubic", "bandlimited", "bandlimited_periodic").
const char* InputInterpolationName(InputInterpolation kind);

/// Values of u on a grid of P + 1 points per sample interval, τ = j/P (j = 0..P), the last point
/// of interval k being the limit from the left (u_k for kZoh): `intervals` × (P + 1) values,
/// interval k at [k·(P + 1), (k + 1)·(P + 1)). `intervals` is N − 1, or N for a periodic record
/// (the last interval runs from u_{N−1} back to u_0; every model then wraps around). Exact at the
/// samples. Needs N >= 2 and 1 <= P <= 256; throws ConfigError(field, ...) for an unknown kind,
/// or a periodic bandlimited record whose length has a prime factor above 1000 (its FFT would
/// be slow: trim the record or use kBandlimited).
std::vector<double> InterpolateInput(const std::vector<double>& u, InputInterpolation kind,
                                     int points_per_interval, bool periodic,
                                     const std::string& field = "interpolation");

}  // namespace activeseat
