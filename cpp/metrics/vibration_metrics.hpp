// ISO 2631-1 whole-body vibration metrics (r.m.s., running r.m.s., MTVV, VDV, crest factor, A(8))
// and the ISO 10326-1 SEAT factor, in time-domain and spectral form.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/dsp.hpp"  // RequireSignal, Rms, Peak
#include "metrics/iso2631_weighting.hpp"

namespace activeseat {

/// ISO 2631-1 6.2.2: the basic r.m.s. method is normally sufficient for a crest factor <= 9 [-].
inline constexpr double kBasicMethodMaxCrestFactor = 9.0;
/// ISO 2631-1 6.3.3: additional methods are needed when MTVV/a_w exceeds 1.5 [-].
inline constexpr double kMtvvRatioThreshold = 1.5;
/// ISO 2631-1 6.3.3: additional methods are needed when VDV/(a_w T^¼) exceeds 1.75 [-].
inline constexpr double kVdvRatioThreshold = 1.75;
/// Reference duration of the daily exposure A(8): 8 h = 28800 s.
inline constexpr double kA8ReferenceDurationS = 8.0 * 3600.0;
/// Directive 2002/44/EC whole-body exposure action value A(8) = 0.5 m/s².
inline constexpr double kWbvA8ActionValue = 0.5;
/// Directive 2002/44/EC whole-body exposure limit value A(8) = 1.15 m/s².
inline constexpr double kWbvA8LimitValue = 1.15;
/// Directive 2002/44/EC whole-body VDV action value 9.1 m/s^1.75.
inline constexpr double kWbvVdvActionValue = 9.1;
/// Directive 2002/44/EC whole-body VDV limit value 21 m/s^1.75.
inline constexpr double kWbvVdvLimitValue = 21.0;

/// Weighted r.m.s. a_w = [(1/T) ∫₀ᵀ a_w²(t) dt]^½ (ISO 2631-1 Eq. 1) of acceleration `a` [m/s²]
/// sampled at fs_hz [Hz]: weights with WeightingFilter from zero state, then takes Rms(). [m/s²]
/// @throws ConfigError on an empty/non-finite `a` or an invalid fs_hz.
double WeightedRms(const std::vector<double>& a, double fs_hz, Weighting weighting = Weighting::kWk,
                   Discretization method = Discretization::kPrewarpedBilinear);

/// Integration of the running r.m.s.
enum class RunningRmsMethod {
  /// Eq. 2: a_w(t0) = [(1/τ) ∫_{t0−τ}^{t0} a_w² dt]^½; a rectangular window of M = round(τ fs)
  /// samples (effective τ = M/fs), samples before the record taken as zero.
  kLinear,
  /// Eq. 3: a_w(t0) = [(1/τ) ∫_{−∞}^{t0} a_w² e^{(t−t0)/τ} dt]^½, discretized as
  /// y[n] = (1 − α) y[n−1] + α a_w[n]², α = 1 − exp(−1/(τ fs)), y[−1] = 0.
  kExponential,
};

/// Running r.m.s. a_w(t0) at every sample t0 = n/fs of the **already weighted** signal a_w [m/s²]
/// (ISO 2631-1 Eq. 2 or 3, see RunningRmsMethod). tau_s is the integration time τ [s] (1 s =
/// "slow", ISO 2631-1 6.3.1). Returns one value per input sample [m/s²].
/// @throws ConfigError on an empty/non-finite a_w or non-positive fs_hz / tau_s.
std::vector<double> RunningRms(const std::vector<double>& a_w, double fs_hz, double tau_s = 1.0,
                               RunningRmsMethod method = RunningRmsMethod::kLinear);

/// Maximum transient vibration value MTVV = max_t0 a_w(t0) (ISO 2631-1 Eq. 4) of the already
/// weighted a_w [m/s²], from RunningRms(). [m/s²]
double Mtvv(const std::vector<double>& a_w, double fs_hz, double tau_s = 1.0,
            RunningRmsMethod method = RunningRmsMethod::kLinear);

/// Vibration dose value VDV = [∫₀ᵀ a_w⁴ dt]^¼ ≈ (Σ a_w[n]⁴ Δt)^¼, Δt = 1/fs (ISO 2631-1 Eq. 5) of
/// the already weighted a_w [m/s²]. Not divided by T. [m/s^1.75]
double Vdv(const std::vector<double>& a_w, double fs_hz);

/// Crest factor max|a_w| / a_w (ISO 2631-1 6.2.1) of the **weighted** signal a_w [-].
/// @throws ConfigError if a_w is identically zero.
double CrestFactor(const std::vector<double>& a_w);

/// Ratio MTVV/a_w of the already weighted a_w (ISO 2631-1 6.3.3; compare kMtvvRatioThreshold) [-].
/// @throws ConfigError if a_w is identically zero.
double MtvvRatio(const std::vector<double>& a_w, double fs_hz, double tau_s = 1.0,
                 RunningRmsMethod method = RunningRmsMethod::kLinear);

/// Ratio VDV/(a_w T^¼), T = N/fs the record duration, of the already weighted a_w (ISO 2631-1
/// 6.3.3; compare kVdvRatioThreshold). A sinusoid gives √2 (3/8)^¼ = 1.1067, Gaussian noise
/// 3^¼ = 1.316. [-]
/// @throws ConfigError if a_w is identically zero.
double VdvRatio(const std::vector<double>& a_w, double fs_hz);

/// Daily exposure A(8) = a √(T / 8 h) (Directive 2002/44/EC) for a weighted r.m.s. a [m/s²]
/// (e.g. max(1.4 a_wx, 1.4 a_wy, a_wz)) lasting exposure_duration_s T [s]. [m/s²]
double DailyExposureA8(double a, double exposure_duration_s);

/// SEAT factor in the time domain, ISO 10326-1 Formula 2: SEAT = a_wS / a_wP, the weighted r.m.s.
/// of the seat acceleration a_seat over that of the platform acceleration a_platform [m/s²], both
/// sampled at fs_hz [Hz] and weighted by the same `weighting` from zero state. [-]
/// @throws ConfigError on mismatched lengths, bad samples, bad fs_hz or a zero platform a_wP.
double Seat(const std::vector<double>& a_platform, const std::vector<double>& a_seat, double fs_hz,
            Weighting weighting = Weighting::kWk,
            Discretization method = Discretization::kPrewarpedBilinear);

/// SEAT factor predicted from a transmissibility (van Niekerk et al. 2003; standards.md §2.1):
///   SEAT = [∫ |T(f)|² G_pp(f) W²(f) df / ∫ G_pp(f) W²(f) df]^½,
/// with W = |WeightingResponse(weighting, f)| (analog) and both integrals by the trapezoid rule on
/// the given grid. [-]
/// @param f_hz frequency grid [Hz], strictly increasing, >= 0, at least 2 points.
/// @param transmissibility |T(f)| on the grid [-], >= 0.
/// @param floor_psd one-sided floor (platform) acceleration PSD G_pp(f) [(m/s²)²/Hz], >= 0.
/// @throws ConfigError on bad grids, mismatched lengths or a zero weighted floor power.
double SeatFromTransmissibility(const std::vector<double>& f_hz,
                                const std::vector<double>& transmissibility,
                                const std::vector<double>& floor_psd,
                                Weighting weighting = Weighting::kWk);

}  // namespace activeseat
