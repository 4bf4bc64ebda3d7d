// Frequency-domain tools for the random and replayed excitations: Gaussian record synthesis from a
// one-sided PSD, zero-phase FFT filtering, Butterworth gains. Setup-time only (allocates; not
// RT-safe).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace activeseat {

/// Which quantity a PSD passed to SynthesizeGaussianRecord describes.
enum class SpectrumQuantity {
  kAcceleration,  ///< PSD of ẍ [(m/s²)²/Hz]
  kDisplacement,  ///< PSD of x [m²/Hz]
};

/// Node values of a synthesized record on t_k = k/fs: the displacement x_k and the acceleration a_k
/// with which a piecewise-linear ẍ integrates exactly to the cubic spline through the x_k (see
/// SplineSecondDerivativeGain). Neither is tapered.
struct SynthesizedRecord {
  std::vector<double> displacement_m;         ///< x_k [m]
  std::vector<double> acceleration_m_per_s2;  ///< a_k [m/s²]
};

/// Number of grid nodes N = round(T·fs) + 1 for a record of `duration_s` T at `sample_rate_hz` fs.
/// @throws ConfigError (fields "duration_s", "sample_rate_hz") unless both are positive and N ≥ 4.
std::size_t RecordNodes(double duration_s, double sample_rate_hz);

/// Smallest m ≥ max(n, 4) with m = 4·2^a·3^b·5^c (a size Eigen's FFT handles fast).
std::size_t FastFftSize(std::size_t n);

/// Gain of the second-difference operator that maps the node values of a periodic cubic spline to
/// its second derivatives at frequency `f_hz` on a grid of spacing h = 1/fs:
/// D(f) = (6/h²)·(cos θ − 1)/(cos θ + 2), θ = 2π f h. It follows from the spline relation
/// M_{k−1} + 4M_k + M_{k+1} = (6/h²)(x_{k+1} − 2x_k + x_{k−1}); D → −(2πf)² as f·h → 0.
double SplineSecondDerivativeGain(double f_hz, double sample_rate_hz);

/// Synthesizes `num_samples` nodes of a stationary zero-mean Gaussian process with one-sided PSD
/// `psd(f)` (of the quantity `quantity`) at `sample_rate_hz`.
///
/// Method: a periodic record of M = FastFftSize(num_samples) points (Δf = fs/M) is the sum over
/// bins k = 1 … M/2 − 1 of A_k cos(2π f_k t) + B_k sin(2π f_k t), f_k = kΔf, with independent
/// A_k, B_k ~ N(0, psd(f_k)·Δf), so E[x²] = Σ psd(f_k)Δf. DC and Nyquist are zero. A_k and B_k are
/// drawn in that order from GaussianRng(seed) for every bin, whatever its PSD, so one bin's
/// coefficients do not depend on the band limits. Displacement and acceleration bins are related by
/// SplineSecondDerivativeGain; the first `num_samples` points of both inverse FFTs are returned.
/// Reproducibility: the same seed gives bit-identical records with the same build; across compilers
/// and C libraries the random integers are identical and the records agree to rounding (libm's
/// log/sin/cos enter the normals and the FFT twiddle factors).
/// @throws ConfigError if `psd` returns a negative or non-finite value.
SynthesizedRecord SynthesizeGaussianRecord(const std::function<double(double)>& psd,
                                           SpectrumQuantity quantity, std::size_t num_samples,
                                           double sample_rate_hz, std::uint64_t seed);

/// Zero-phase filter: multiplies the spectrum of `signal` (zero-padded to FastFftSize(2n)) by the
/// real gain `gain(f)` and returns the first n samples of the inverse. Energy that spreads past the
/// record's end is dropped, and the record should start and end near zero to avoid wrap effects.
std::vector<double> ZeroPhaseFilter(const std::vector<double>& signal, double sample_rate_hz,
                                    const std::function<double(double)>& gain);

/// |H(f)| = 1/√(1 + (f/f_c)^(2n)) of an n-th order Butterworth low-pass.
double ButterworthLowpassGain(double f_hz, double cutoff_hz, int order);
/// |H(f)| = 1/√(1 + (f_c/f)^(2n)) of an n-th order Butterworth high-pass (0 at f = 0).
double ButterworthHighpassGain(double f_hz, double cutoff_hz, int order);

}  // namespace activeseat
