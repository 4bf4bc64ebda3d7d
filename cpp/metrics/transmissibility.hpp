// Transmissibility estimation from platform (input x) and seat (output y) signals: stepped-sine
// lock-in ratio, Welch H1 estimator with coherence, and the reduction ratio of math.md Eq. 47.
#pragma once

#include <complex>
#include <limits>
#include <vector>

namespace activeseat {

/// Complex amplitude X of the component of x at frequency f_hz, by a lock-in (single-bin DFT):
///   X = (2/N) Σ_{n=n0}^{n0+N−1} x[n] e^{−j2πf n/fs},
/// so that x(t) ≈ Re(X e^{j2πf t}) = |X| cos(2πft + ∠X),
/// with t = n/fs measured from the first sample of the record. The window starts at the first
/// sample at or after t0_s and spans N = round(P fs/f) samples, P being the largest integer number
/// of periods that fits in [t0_s, t1_s]. Exact (DC and harmonics rejected) when P fs/f is an
/// integer; otherwise the residual leakage is of order 1/(2πP).
/// @param x samples of a record [any unit], uniformly sampled at fs_hz [Hz].
/// @param f_hz analysis frequency f [Hz], 0 < f < fs/2.
/// @param t0_s, t1_s analysis window [s], 0 <= t0 < t1 <= N_record/fs; t1_s = +inf means the end.
/// @return X [unit of x]; |X| is the amplitude (peak), not the r.m.s.
/// @throws ConfigError on bad samples, frequencies or a window shorter than one period.
std::complex<double> LockInAmplitude(const std::vector<double>& x, double fs_hz, double f_hz,
                                     double t0_s = 0.0,
                                     double t1_s = std::numeric_limits<double>::infinity());

/// Result of SteppedSineRatio(): steady-state response at one drive frequency.
struct SteppedSineResult {
  double frequency_hz = 0.0;                ///< drive frequency f [Hz]
  std::complex<double> input_amplitude{};   ///< lock-in complex amplitude X of x [unit of x]
  std::complex<double> output_amplitude{};  ///< lock-in complex amplitude Y of y [unit of y]
  std::complex<double> ratio{};             ///< transmissibility T = Y/X [unit of y / unit of x]
  double magnitude = 0.0;                   ///< |T|, the steady-state amplitude (or r.m.s.) ratio
  double phase_rad = 0.0;                   ///< ∠T in (−π, π] [rad]; negative = output lags
  int periods = 0;                          ///< number P of whole periods analysed
  double window_start_s = 0.0;              ///< start of the analysed window [s]
  double window_end_s = 0.0;                ///< end of the analysed window (exclusive) [s]
};

/// Stepped-sine (sine-dwell) transmissibility at the drive frequency f_hz: T = Y/X with X, Y the
/// LockInAmplitude() of input x (platform) and output y (seat) over the same window [t0_s, t1_s]
/// trimmed to whole periods. Choose t0_s after the transient has settled. The magnitude is the
/// ratio of math.md Eq. 47 and the ISO 10326-1 damping-test T = a_S(f_r)/a_P(f_r).
/// @throws ConfigError on mismatched lengths, bad samples, a bad window or a zero input amplitude.
SteppedSineResult SteppedSineRatio(const std::vector<double>& x, const std::vector<double>& y,
                                   double fs_hz, double f_hz, double t0_s = 0.0,
                                   double t1_s = std::numeric_limits<double>::infinity());

/// Segment window of the Welch estimator (periodic forms, as scipy.signal.get_window).
enum class WelchWindow {
  kHann,     ///< w[n] = 0.5 − 0.5 cos(2πn/L) (scipy default)
  kHamming,  ///< w[n] = 0.54 − 0.46 cos(2πn/L) (HVLab default)
  kBoxcar,   ///< w[n] = 1
};

/// Per-segment detrending before windowing (scipy.signal detrend).
enum class Detrend {
  kNone,      ///< no detrending
  kConstant,  ///< remove the segment mean (scipy default 'constant')
  kLinear,    ///< remove the least-squares straight line
};

/// Options of the Welch averaged-periodogram estimator (defaults as scipy.signal.csd).
struct WelchOptions {
  int nperseg = 256;                        ///< segment length L [samples], 2 <= L <= record length
  int noverlap = -1;                        ///< overlap [samples], 0 <= noverlap < L; −1 = L/2
  WelchWindow window = WelchWindow::kHann;  ///< segment window
  Detrend detrend = Detrend::kConstant;     ///< per-segment detrending
};

/// Result of H1Transmissibility(); one entry per frequency bin f_k = k fs/L, k = 0..L/2.
struct H1Result {
  std::vector<double> frequency_hz;        ///< bin frequencies f_k [Hz]
  std::vector<std::complex<double>> h1;    ///< H1 = G_xy/G_xx [unit y / unit x]; NaN if G_xx = 0
  std::vector<double> coherence;           ///< γ² = |G_xy|²/(G_xx G_yy) in [0, 1]; NaN if 0/0
  std::vector<double> g_xx;                ///< input auto-spectral density [(unit x)²/Hz]
  std::vector<double> g_yy;                ///< output auto-spectral density [(unit y)²/Hz]
  std::vector<std::complex<double>> g_xy;  ///< cross-spectral density conj(X)·Y [x·y unit/Hz]
  int nperseg = 0;                         ///< segment length L used [samples]
  int noverlap = 0;                        ///< overlap used [samples]
  int num_segments = 0;                    ///< number K of averaged segments
};

/// H1 transmissibility estimate from random records x (platform, input) and y (seat, output):
/// Welch averaging over K segments of length L (step L − noverlap, trailing samples unused), each
/// detrended then windowed by w, with X_k, Y_k their DFTs;
///   G_xy = c Σ_k conj(X_k) Y_k / K,  c = 2/(fs Σ w²) (1/(fs Σ w²) at DC and, L even, Nyquist),
/// i.e. one-sided densities scaled exactly as scipy.signal.welch/csd(scaling='density'), and
///   H1 = G_xy/G_xx (unbiased for noise on the output),  γ² = |G_xy|²/(G_xx G_yy).
/// Not RT-safe (allocates, FFT).
/// @throws ConfigError on mismatched lengths, bad samples, bad fs_hz or options.
H1Result H1Transmissibility(const std::vector<double>& x, const std::vector<double>& y,
                            double fs_hz, const WelchOptions& options = WelchOptions{});

/// Transmissibility reduction ratio, math.md Eq. 47: R = (T_p − T_a)/T_p × 100 [%], with T_p the
/// passive and T_a the active transmissibility magnitude at the same frequency. Positive = better.
/// @throws ConfigError unless t_passive > 0 and t_active >= 0 (both finite).
double ReductionRatio(double t_passive, double t_active);

/// Element-wise ReductionRatio() over matching frequency grids [%].
/// @throws ConfigError on mismatched lengths or invalid entries (named with their index).
std::vector<double> ReductionRatio(const std::vector<double>& t_passive,
                                   const std::vector<double>& t_active);

}  // namespace activeseat
