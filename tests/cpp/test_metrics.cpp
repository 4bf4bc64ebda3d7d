// Tests of cpp/metrics against independent references: ISO 2631-1 Table 3, ISO 8041-1 Annex B and
// the ISO 8041-1 signal-burst table (all as transcribed in standards.md), plus analytic oracles.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "metrics/iso2631_weighting.hpp"
#include "metrics/transmissibility.hpp"
#include "metrics/vibration_metrics.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::vector<double> Sine(double amplitude, double f_hz, double fs_hz, double duration_s,
                         double phase_rad = 0.0) {
  const auto n = static_cast<std::size_t>(std::llround(duration_s * fs_hz));
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = amplitude * std::sin(2.0 * kPi * f_hz * static_cast<double>(i) / fs_hz + phase_rad);
  }
  return x;
}

/// Steady-state gain of `filter` at f_hz: filters a unit sine for settle_s, then fits
/// y ≈ p sin + q cos by least squares over the next fit_s seconds and returns √(p² + q²).
double MeasuredSineGain(WeightingFilter filter, double f_hz, double settle_s = 30.0,
                        double fit_s = 10.0) {
  const double fs = filter.coefficients().fs_hz;
  const auto n_settle = static_cast<long>(settle_s * fs);
  const auto n_fit = static_cast<long>(fit_s * fs);
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
  for (long n = 0; n < n_settle + n_fit; ++n) {
    const double ph = 2.0 * kPi * f_hz * static_cast<double>(n) / fs;
    const double y = filter.Step(std::sin(ph));
    if (n < n_settle) continue;
    const double s = std::sin(ph), c = std::cos(ph);
    ss += s * s;
    sc += s * c;
    cc += c * c;
    ys += y * s;
    yc += y * c;
  }
  const double det = ss * cc - sc * sc;
  const double p = (ys * cc - yc * sc) / det;
  const double q = (yc * ss - ys * sc) / det;
  return std::hypot(p, q);
}

/// Expects `fn` to throw ConfigError whose field() is `field`.
void ExpectConfigError(const std::function<void()>& fn, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "expected ConfigError for " << field;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

// ---- analog weighting ---------------------------------------------------------------------------

struct GainPoint {
  double f_hz;
  double gain;
};

TEST(WeightingResponse, MatchesIso2631Table3AtNominalFrequencies) {
  // ISO 2631-1:1997 Table 3 (×1000, nominal one-third-octave frequencies) via standards.md §1.3.
  const std::vector<GainPoint> wk = {{0.5, 0.418}, {1, 0.482}, {2, 0.531},  {4, 0.967},
                                     {6.3, 1.054}, {8, 1.036}, {16, 0.768}, {31.5, 0.405},
                                     {63, 0.186},  {80, 0.132}};
  const std::vector<GainPoint> wd = {{0.5, 0.853}, {1, 1.011},  {2, 0.890},  {4, 0.512},
                                     {6.3, 0.323}, {8, 0.253},  {16, 0.125}, {31.5, 0.0632},
                                     {63, 0.0295}, {80, 0.0211}};
  for (const auto& p : wk) {
    EXPECT_NEAR(std::abs(WeightingResponse(Weighting::kWk, p.f_hz)) / p.gain, 1.0, 0.005)
        << "Wk at " << p.f_hz << " Hz";
  }
  for (const auto& p : wd) {
    EXPECT_NEAR(std::abs(WeightingResponse(Weighting::kWd, p.f_hz)) / p.gain, 1.0, 0.005)
        << "Wd at " << p.f_hz << " Hz";
  }
}

TEST(WeightingResponse, MatchesIso8041AnnexBAtTrueBandCentres) {
  // ISO 8041-1 Annex B at f = 10^(n/10) Hz (phonometry tests/reference_data/vibration.py via
  // standards.md §1.3).
  const std::vector<std::pair<int, double>> wk = {{0, 0.4825}, {6, 0.9648},  {8, 1.054},
                                                  {9, 1.037},  {12, 0.7743}, {20, 0.08873}};
  const std::vector<std::pair<int, double>> wd = {
      {0, 1.011}, {3, 0.8913}, {6, 0.5143}, {9, 0.255}, {12, 0.1266}};
  for (const auto& [n, g] : wk) {
    const double f = std::pow(10.0, n / 10.0);
    EXPECT_NEAR(std::abs(WeightingResponse(Weighting::kWk, f)) / g, 1.0, 0.005) << "Wk n=" << n;
  }
  for (const auto& [n, g] : wd) {
    const double f = std::pow(10.0, n / 10.0);
    EXPECT_NEAR(std::abs(WeightingResponse(Weighting::kWd, f)) / g, 1.0, 0.005) << "Wd n=" << n;
  }
}

TEST(WeightingResponse, WkPhaseMatchesIso8041TableB8) {
  // ISO 8041-1 Table B.8 (Wk phase in degrees at 10^(n/10) Hz) via standards.md §1.3.
  const std::vector<std::pair<int, double>> phase = {
      {0, 40.06}, {6, 20.35}, {9, -19.73}, {12, -61.84}, {20, -174.8}};
  for (const auto& [n, deg] : phase) {
    const double f = std::pow(10.0, n / 10.0);
    const double got = std::arg(WeightingResponse(Weighting::kWk, f)) * 180.0 / kPi;
    EXPECT_NEAR(got, deg, n == 20 ? 0.06 : 0.006) << "n=" << n;
  }
}

TEST(WeightingResponse, ReferenceFrequency100RadPerSecond) {
  // Wk: 0.7718 (standards.md §1.6 analytic oracle); Wd: 0.1261 (ISO 8041-1 Table 1, §1.3).
  const double f = 100.0 / (2.0 * kPi);
  EXPECT_NEAR(std::abs(WeightingResponse(Weighting::kWk, f)), 0.7718, 0.00006);
  EXPECT_NEAR(std::abs(WeightingResponse(Weighting::kWd, f)), 0.1261, 0.00006);
}

TEST(WeightingResponse, DcIsZeroAndNegativeFrequencyIsConjugate) {
  // H_h(0) = 0 for every weighting (band-limiting high-pass, ISO 8041-1 Formula (5)).
  for (Weighting w : {Weighting::kWk, Weighting::kWd, Weighting::kWc, Weighting::kWe,
                      Weighting::kWf, Weighting::kWj, Weighting::kWb}) {
    EXPECT_EQ(std::abs(WeightingResponse(w, 0.0)), 0.0) << WeightingName(w);
    const auto h = WeightingResponse(w, 3.0);
    const auto hn = WeightingResponse(w, -3.0);
    EXPECT_NEAR(std::abs(h - std::conj(hn)), 0.0, 1e-14) << WeightingName(w);
  }
}

// ---- discrete filter ----------------------------------------------------------------------------

TEST(WeightingFilter, Prewarped500HzWithinStandardsTableErrors) {
  // standards.md §1.4: magnitude error of per-section prewarped bilinear Wk at fs = 500 Hz is
  // ~0 at 8 Hz, −0.09 % at 16, −0.9 % at 31.5, −3.1 % at 63 and −5.7 % at 80 Hz. Allow 0.15 %
  // more. Also the ISO 8041-1 Tables 4/5 class tolerance (+12/−11 % central, +26/−21 % skirts).
  const std::vector<std::pair<double, double>> table = {
      {1.0, 0.0}, {4.0, 0.0}, {8.0, 0.0}, {16.0, -0.09}, {31.5, -0.9}, {63.0, -3.1}, {80.0, -5.7}};
  const WeightingFilter filter(Weighting::kWk, 500.0);
  for (const auto& [f, err_pct] : table) {
    const double analog = std::abs(WeightingResponse(Weighting::kWk, f));
    const double err = (MeasuredSineGain(filter, f) / analog - 1.0) * 100.0;
    EXPECT_LE(std::abs(err), std::abs(err_pct) + 0.15) << f << " Hz: error " << err << " %";
    const bool central = f <= 63.1;
    EXPECT_LE(err, central ? 12.0 : 26.0) << f << " Hz";
    EXPECT_GE(err, central ? -11.0 : -21.0) << f << " Hz";
  }
}

TEST(WeightingFilter, PlainBilinear1kHzWithinStandardsTableErrors) {
  // standards.md §1.4, fs = 1000 Hz plain bilinear: −0.06 % at 16, −0.34 % at 31.5, −1.7 % at 63,
  // −3.4 % at 80 Hz. Allow 0.15 % more.
  const std::vector<std::pair<double, double>> table = {
      {8.0, 0.0}, {16.0, -0.06}, {31.5, -0.34}, {63.0, -1.7}, {80.0, -3.4}};
  const WeightingFilter filter(Weighting::kWk, 1000.0, Discretization::kBilinear);
  for (const auto& [f, err_pct] : table) {
    const double analog = std::abs(WeightingResponse(Weighting::kWk, f));
    const double err = (MeasuredSineGain(filter, f) / analog - 1.0) * 100.0;
    EXPECT_LE(std::abs(err), std::abs(err_pct) + 0.15) << f << " Hz: error " << err << " %";
  }
}

TEST(WeightingFilter, SeatBandAt200HzBelowTwoPercent) {
  // standards.md §1.4: for seat work (1–20 Hz) fs >= 200 Hz keeps the Wk error below 2 % up to
  // 16 Hz (the statement is for Wk; Wd is 2.1 % low at 16 Hz, so it is not asserted here).
  const WeightingFilter filter(Weighting::kWk, 200.0);
  for (double f : {1.0, 2.0, 4.0, 8.0, 12.5, 16.0}) {
    const double analog = std::abs(WeightingResponse(Weighting::kWk, f));
    EXPECT_NEAR(MeasuredSineGain(filter, f) / analog, 1.0, 0.02) << f << " Hz";
  }
}

TEST(WeightingFilter, DigitalResponseMatchesMeasuredGainAndAnalogAtF4) {
  // A prewarped Wd cascade at fs = 250 Hz: the transition section is matched exactly at its own
  // frequency f4 = 2 Hz, so the cascade error there comes only from the band-limiting sections
  // (tiny at 2 Hz). Also checks FrequencyResponse() against the measured sine gain.
  const WeightingFilter filter(Weighting::kWd, 250.0);
  const double measured = MeasuredSineGain(filter, 2.0);
  EXPECT_NEAR(measured / std::abs(WeightingResponse(Weighting::kWd, 2.0)), 1.0, 2e-4);
  EXPECT_NEAR(measured / std::abs(filter.FrequencyResponse(2.0)), 1.0, 1e-9);
}

TEST(WeightingFilter, StepMatchesFilterAndResetRestoresZeroState) {
  WeightingFilter filter(Weighting::kWk, 500.0);
  const std::vector<double> x = Sine(1.0, 5.0, 500.0, 2.0);
  const std::vector<double> y = filter.Filter(x);
  ASSERT_EQ(y.size(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) ASSERT_EQ(filter.Step(x[i]), y[i]) << i;
  filter.Reset();
  EXPECT_EQ(filter.Step(x[0]), y[0]);
  EXPECT_EQ(filter.Step(x[1]), y[1]);
  EXPECT_EQ(filter.coefficients().num_sections, 4);
  EXPECT_EQ(WeightingFilter(Weighting::kWd, 500.0).coefficients().num_sections, 3);
  EXPECT_TRUE(noexcept(filter.Step(0.0)));
}

TEST(WeightingFilter, RejectsTooLowSampleRate) {
  // Wk's transition corner f4 = 12.5 Hz cannot be represented below fs = 25 Hz.
  ExpectConfigError([] { WeightingFilter(Weighting::kWk, 20.0); }, "fs_hz");
  ExpectConfigError([] { WeightingFilter(Weighting::kWk, 0.0); }, "fs_hz");
  ExpectConfigError([] { WeightingFilter(Weighting::kWk, kNan); }, "fs_hz");
  // The band limit f2 = 100 Hz may sit at or above Nyquist: prewarped, it becomes unity gain.
  EXPECT_EQ(WeightingFilter(Weighting::kWk, 100.0).coefficients().num_sections, 3);
  EXPECT_EQ(
      WeightingFilter(Weighting::kWk, 100.0, Discretization::kBilinear).coefficients().num_sections,
      4);
}

// ---- metrics: analytic oracles -----------------------------------------------------------------

TEST(VibrationMetrics, SineOracles) {
  // standards.md §1.6: a sine of amplitude A has r.m.s. A/√2, crest factor √2 and
  // VDV/(a_w T^¼) = √2 (3/8)^¼ = 1.1067. 5 Hz, fs = 1 kHz, 10 s = 50 whole periods.
  const double a = 2.0;
  const std::vector<double> x = Sine(a, 5.0, 1000.0, 10.0);
  EXPECT_NEAR(Rms(x), a / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(Peak(x), a, 1e-12);
  EXPECT_NEAR(CrestFactor(x), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(VdvRatio(x, 1000.0), 1.1067, 0.00005);
  // VDV = A (3T/8)^¼ for the same sine.
  EXPECT_NEAR(Vdv(x, 1000.0), a * std::pow(3.0 * 10.0 / 8.0, 0.25), 1e-12);
  EXPECT_NEAR(MtvvRatio(x, 1000.0), 1.0, 1e-9);  // steady sine: running r.m.s. = r.m.s.
}

TEST(VibrationMetrics, WeightedRmsOfSineIsTable3GainTimesRms) {
  // a_w = |W(f)| A/√2 (standards.md §1.6) with |Wk(8 Hz)| = 1.036 and |Wd(2 Hz)| = 0.890 from
  // ISO 2631-1 Table 3 (standards.md §1.3). 120 s record so the start-up transient is negligible.
  EXPECT_NEAR(WeightedRms(Sine(2.0, 8.0, 1000.0, 120.0), 1000.0, Weighting::kWk),
              1.036 * 2.0 / std::sqrt(2.0), 0.005 * 1.036 * 2.0 / std::sqrt(2.0));
  EXPECT_NEAR(WeightedRms(Sine(2.0, 2.0, 1000.0, 120.0), 1000.0, Weighting::kWd),
              0.890 * 2.0 / std::sqrt(2.0), 0.005 * 0.890 * 2.0 / std::sqrt(2.0));
}

TEST(VibrationMetrics, OneRmsSineAt100RadPerSecondGives0p7718) {
  // standards.md §1.6: a 1 m/s² r.m.s. sinusoid at 100 rad/s gives a Wk-weighted a_w of 0.7718.
  const std::vector<double> x = Sine(std::sqrt(2.0), 100.0 / (2.0 * kPi), 1000.0, 200.0);
  EXPECT_NEAR(WeightedRms(x, 1000.0, Weighting::kWk), 0.7718, 0.0015);
}

TEST(VibrationMetrics, GaussianNoiseVdvRatioTendsToFourthRootOfThree) {
  // standards.md §1.6: stationary Gaussian noise gives VDV/(a_w T^¼) → 3^¼ = 1.316.
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(1000000);
  for (double& v : x) v = normal(rng);
  EXPECT_NEAR(VdvRatio(x, 500.0), std::pow(3.0, 0.25), 0.005);
}

TEST(VibrationMetrics, RunningRmsOfRectangularPulse) {
  // A pulse of level 2 lasting 0.5 s, τ = 1 s: linear MTVV = √(4·0.5/1) = √2; exponential MTVV
  // = 2 √(1 − e^{−0.5}) (closed form of Eq. 3 for a step of a², ending at the pulse end).
  const double fs = 1000.0;
  std::vector<double> x(3000, 0.0);
  for (int i = 0; i < 500; ++i) x[i] = 2.0;
  EXPECT_NEAR(Mtvv(x, fs, 1.0, RunningRmsMethod::kLinear), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(Mtvv(x, fs, 1.0, RunningRmsMethod::kExponential),
              2.0 * std::sqrt(1.0 - std::exp(-0.5)), 1e-12);
  const std::vector<double> r = RunningRms(x, fs, 1.0);
  ASSERT_EQ(r.size(), x.size());
  EXPECT_NEAR(r[1499], 0.0, 1e-12);  // the pulse has left the 1 s window
  EXPECT_NEAR(r[999], std::sqrt(2.0), 1e-12);
}

TEST(VibrationMetrics, DailyExposureA8) {
  // A(8) = a √(T/8 h) (Directive 2002/44/EC via standards.md §1.5): 1 m/s² for 2 h → 0.5.
  EXPECT_NEAR(DailyExposureA8(1.0, 2.0 * 3600.0), 0.5, 1e-15);
  EXPECT_NEAR(DailyExposureA8(0.7, 8.0 * 3600.0), 0.7, 1e-15);
}

TEST(VibrationMetrics, SeatOfScaledSignalIsTheScale) {
  // The weighting filter is linear: a seat signal 0.4 × platform gives SEAT = 0.4 (time domain);
  // a flat |T| = 0.4 gives 0.4 spectrally (§2.1 formula), for any floor PSD.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> p(20000), s(20000);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p[i] = normal(rng);
    s[i] = 0.4 * p[i];
  }
  EXPECT_NEAR(Seat(p, s, 500.0), 0.4, 1e-12);
  std::vector<double> f, t, g;
  for (int i = 0; i <= 200; ++i) {
    f.push_back(0.1 * i);
    t.push_back(0.4);
    g.push_back(1.0 + std::sin(0.3 * i) * 0.5);
  }
  EXPECT_NEAR(SeatFromTransmissibility(f, t, g, Weighting::kWk), 0.4, 1e-12);
}

TEST(VibrationMetrics, SpectralSeatIsWeightedPowerRatio) {
  // Two-point grid, trapezoid: SEAT² = (T0² G W0² + T1² G W1²)/(G W0² + G W1²) (§2.1 formula with
  // W from ISO 2631-1 Table 3: |Wk(4 Hz)| = 0.967, |Wk(8 Hz)| = 1.036).
  const double w0 = 0.967, w1 = 1.036;
  const double expected = std::sqrt((0.25 * w0 * w0 + 4.0 * w1 * w1) / (w0 * w0 + w1 * w1));
  EXPECT_NEAR(SeatFromTransmissibility({4.0, 8.0}, {0.5, 2.0}, {3.0, 3.0}), expected,
              0.001 * expected);
}

// ---- ISO 8041-1 signal-burst test ---------------------------------------------------------------

/// ISO 8041-1 5.9 burst signal (standards.md §1.6): bipolar saw-tooth of amplitude 1 m/s² at
/// ω = 100 rad/s (linear rise, vertical fall), bursts of `cycles` periods starting at upward zero
/// crossings at 1 s, 11 s, ... 51 s of a 60 s record; cycles = 0 means continuous from t = 0.
std::vector<double> SawToothBursts(int cycles, double fs) {
  const double period = 2.0 * kPi / 100.0;
  const auto n = static_cast<std::size_t>(60.0 * fs);
  std::vector<double> x(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    double tau;  // time since the start of the burst
    if (cycles == 0) {
      tau = t;
    } else {
      if (t < 1.0) continue;
      tau = std::fmod(t - 1.0, 10.0);
      if (tau >= cycles * period) continue;
    }
    const double phase = tau / period + 0.5;
    x[i] = 2.0 * (phase - std::floor(phase)) - 1.0;  // 0 at burst start, rising
  }
  return x;
}

struct BurstRow {
  int cycles;
  double rms, vdv, mtvv_lin, mtvv_exp;
};

void CheckBursts(Weighting w, const std::vector<BurstRow>& rows) {
  const double fs = 5000.0;
  for (const BurstRow& row : rows) {
    const std::vector<double> a_w = ApplyWeighting(SawToothBursts(row.cycles, fs), fs, w);
    const std::string what = WeightingName(w) + " cycles=" + std::to_string(row.cycles);
    const double got[4] = {Rms(a_w), Vdv(a_w, fs), Mtvv(a_w, fs, 1.0, RunningRmsMethod::kLinear),
                           Mtvv(a_w, fs, 1.0, RunningRmsMethod::kExponential)};
    const double expected[4] = {row.rms, row.vdv, row.mtvv_lin, row.mtvv_exp};
    const char* column[4] = {"r.m.s.", "VDV", "MTVV lin", "MTVV exp"};
    for (int c = 0; c < 4; ++c) {
      // ISO 8041-1 tolerance: 10 % on every column except VDV (12 %).
      EXPECT_NEAR(got[c] / expected[c], 1.0, c == 1 ? 0.12 : 0.10) << what << " " << column[c];
      // The table is printed to 2–3 significant figures; the exact signal reproduces it to within
      // that rounding, so a tighter 1.5 % check guards against drifting inside the ISO tolerance.
      EXPECT_NEAR(got[c] / expected[c], 1.0, 0.015) << what << " " << column[c];
    }
  }
}

TEST(SignalBurst, WkMatchesIso8041Table) {
  // ISO 8041-1:2017 Tables 6 and 8 (Wk), via phonometry signal_burst.py and standards.md §1.6:
  // cycles, r.m.s., VDV, MTVV linear, MTVV exponential.
  CheckBursts(Weighting::kWk, {{1, 0.0299, 0.323, 0.0944, 0.0922},
                               {2, 0.0411, 0.380, 0.130, 0.125},
                               {4, 0.0577, 0.455, 0.182, 0.171},
                               {8, 0.0814, 0.543, 0.257, 0.228},
                               {16, 0.115, 0.648, 0.363, 0.289},
                               {0, 0.362, 1.15, 0.364, 0.363}});
}

TEST(SignalBurst, WdMatchesIso8041Table) {
  // Same source, Wd rows (1 cycle and continuous).
  CheckBursts(Weighting::kWd,
              {{1, 0.00669, 0.0779, 0.0212, 0.0197}, {0, 0.059, 0.197, 0.0611, 0.0594}});
}

// ---- transmissibility --------------------------------------------------------------------------

TEST(SteppedSine, LockInRecoversAmplitudeAndPhaseExactlyOnWholePeriods) {
  // x = 1.5 cos(2π 2 t + 0.3) + 0.2, y = 0.6 cos(2π 2 t + 0.3 − 0.8) + 0.1 cos(2π 6 t):
  // T = 0.4 e^{−0.8 j}; DC and the 3rd harmonic are rejected on whole periods (fs/f = 500).
  const double fs = 1000.0, f = 2.0;
  std::vector<double> x(6000), y(6000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / fs;
    x[i] = 1.5 * std::cos(2 * kPi * f * t + 0.3) + 0.2;
    y[i] = 0.6 * std::cos(2 * kPi * f * t + 0.3 - 0.8) + 0.1 * std::cos(2 * kPi * 3 * f * t);
  }
  const SteppedSineResult r = SteppedSineRatio(x, y, fs, f, 1.0, 5.3);
  EXPECT_NEAR(r.magnitude, 0.4, 1e-12);
  EXPECT_NEAR(r.phase_rad, -0.8, 1e-12);
  EXPECT_NEAR(std::abs(r.input_amplitude - std::polar(1.5, 0.3)), 0.0, 1e-12);
  EXPECT_EQ(r.periods, 8);  // 4.3 s × 2 Hz → 8 whole periods
  EXPECT_NEAR(r.window_start_s, 1.0, 1e-12);
  EXPECT_NEAR(r.window_end_s, 5.0, 1e-12);
  // Sine convention: A sin(ωt) = Re(−jA e^{jωt}).
  const auto xs = LockInAmplitude(Sine(2.0, f, fs, 3.0), fs, f);
  EXPECT_NEAR(std::abs(xs - std::complex<double>(0.0, -2.0)), 0.0, 1e-12);
}

TEST(SteppedSine, NonIntegerSamplesPerPeriodIsStillAccurate) {
  // fs/f = 434.78...: the window holds P periods to within half a sample; leakage ~ 1/(2πP).
  const double fs = 1000.0, f = 2.3;
  const std::vector<double> x = Sine(1.0, f, fs, 20.0);
  const std::vector<double> y = Sine(0.25, f, fs, 20.0, -1.0);
  const SteppedSineResult r = SteppedSineRatio(x, y, fs, f, 2.0);
  EXPECT_NEAR(r.magnitude, 0.25, 0.25 * 1e-3);
  EXPECT_NEAR(r.phase_rad, -1.0, 1e-3);
  EXPECT_EQ(r.periods, 41);  // floor(18 s × 2.3 Hz)
}

TEST(H1Transmissibility, RecoversKnownFirFilterWithUnitCoherence) {
  // y[n] = 0.5 x[n] + 0.25 x[n−1]: H(f) = 0.5 + 0.25 e^{−j2πf/fs} exactly; x white Gaussian.
  // Parseval: ∫ G_xx df = var(x) = 1 for the one-sided density.
  const double fs = 100.0;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(200000), y(200000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = normal(rng);
    y[i] = 0.5 * x[i] + (i > 0 ? 0.25 * x[i - 1] : 0.0);
  }
  WelchOptions opt;
  opt.nperseg = 512;
  const H1Result r = H1Transmissibility(x, y, fs, opt);
  ASSERT_EQ(r.frequency_hz.size(), 257u);
  EXPECT_EQ(r.noverlap, 256);
  EXPECT_EQ(r.num_segments, static_cast<int>((x.size() - 512) / 256 + 1));
  EXPECT_NEAR(r.frequency_hz[1], fs / 512.0, 1e-12);
  double power = 0.0;
  for (std::size_t k = 1; k < r.frequency_hz.size(); ++k) {
    const double f = r.frequency_hz[k];
    const auto h = 0.5 + 0.25 * std::polar(1.0, -2.0 * kPi * f / fs);
    EXPECT_NEAR(std::abs(r.h1[k] - h), 0.0, 0.01) << f;
    EXPECT_GT(r.coherence[k], 0.99) << f;
    EXPECT_LE(r.coherence[k], 1.0 + 1e-12) << f;
    power += 0.5 * (r.g_xx[k] + r.g_xx[k - 1]) * (r.frequency_hz[k] - r.frequency_hz[k - 1]);
  }
  EXPECT_NEAR(power, 1.0, 0.02);
}

TEST(H1Transmissibility, LinearDetrendRemovesRampAndBoxcarWorks) {
  // A pure ramp has zero spectrum after per-segment linear detrending; with boxcar windows the
  // density of a sinusoid on a bin is A²/2 / Δf at that bin (one-sided, scipy 'density').
  std::vector<double> ramp(1024), sine(1024);
  const double fs = 64.0;
  for (std::size_t i = 0; i < ramp.size(); ++i) {
    ramp[i] = 3.0 + 0.01 * static_cast<double>(i);
    sine[i] = 2.0 * std::cos(2 * kPi * 8.0 * static_cast<double>(i) / fs);  // bin 32 of 256
  }
  WelchOptions opt;
  opt.nperseg = 256;
  opt.detrend = Detrend::kLinear;
  const H1Result linear = H1Transmissibility(sine, ramp, fs, opt);
  double max_gyy = 0.0;
  for (double v : linear.g_yy) max_gyy = std::max(max_gyy, v);
  EXPECT_LT(max_gyy, 1e-20);
  opt.detrend = Detrend::kNone;
  opt.window = WelchWindow::kBoxcar;
  const H1Result boxcar = H1Transmissibility(sine, ramp, fs, opt);
  EXPECT_NEAR(boxcar.g_xx[32], 2.0 / (fs / 256.0), 1e-9);  // A²/2 / Δf with A = 2
  EXPECT_NEAR(boxcar.g_xx[31], 0.0, 1e-9);
}

TEST(ReductionRatio, Equation47) {
  // math.md Eq. 47: R = (T_p − T_a)/T_p × 100 %.
  EXPECT_NEAR(ReductionRatio(1.2, 0.3), 75.0, 1e-12);
  EXPECT_NEAR(ReductionRatio(0.5, 1.0), -100.0, 1e-12);
  const std::vector<double> r = ReductionRatio({1.0, 2.0}, {0.2, 2.0});
  EXPECT_NEAR(r[0], 80.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
}

// ---- bad input ----------------------------------------------------------------------------------

TEST(MetricsBadInput, NamesTheOffendingArgument) {
  const std::vector<double> empty;
  const std::vector<double> ok = Sine(1.0, 5.0, 100.0, 4.0);
  std::vector<double> with_nan = ok;
  with_nan[3] = kNan;
  const std::vector<double> shorter(ok.begin(), ok.end() - 1);

  ExpectConfigError([&] { Rms(empty); }, "a");
  ExpectConfigError([&] { Peak(with_nan); }, "a");
  ExpectConfigError([&] { WeightedRms(ok, -1.0); }, "fs_hz");
  ExpectConfigError([&] { RunningRms(ok, 100.0, 0.0); }, "tau_s");
  ExpectConfigError([&] { Vdv(empty, 100.0); }, "a_w");
  ExpectConfigError([&] { CrestFactor(std::vector<double>(10, 0.0)); }, "a_w");
  ExpectConfigError([&] { DailyExposureA8(1.0, -5.0); }, "exposure_duration_s");
  ExpectConfigError([&] { Seat(ok, shorter, 100.0); }, "a_seat");
  ExpectConfigError([&] { Seat(std::vector<double>(400, 0.0), ok, 100.0); }, "a_platform");
  ExpectConfigError([&] { SeatFromTransmissibility({1.0, 1.0}, {1.0, 1.0}, {1.0, 1.0}); }, "f_hz");
  ExpectConfigError(
      [&] {
        SeatFromTransmissibility({1.0, 2.0}, {1.0}, {1.0, 1.0});
      },
      "transmissibility");
  ExpectConfigError(
      [&] {
        SeatFromTransmissibility({1.0, 2.0}, {1.0, 1.0}, {1.0, -1.0});
      },
      "floor_psd");
  ExpectConfigError([&] { LockInAmplitude(ok, 100.0, 60.0); }, "f_hz");
  ExpectConfigError([&] { LockInAmplitude(ok, 100.0, 5.0, 0.0, 9.0); }, "t1_s");
  ExpectConfigError([&] { LockInAmplitude(ok, 100.0, 5.0, 3.9, 4.0); }, "t1_s");
  ExpectConfigError([&] { LockInAmplitude(ok, 100.0, 5.0, -1.0); }, "t0_s");
  ExpectConfigError([&] { SteppedSineRatio(ok, shorter, 100.0, 5.0); }, "y");
  ExpectConfigError([&] { SteppedSineRatio(std::vector<double>(400, 0.0), ok, 100.0, 5.0); }, "x");
  WelchOptions opt;
  opt.nperseg = 1000;
  ExpectConfigError([&] { H1Transmissibility(ok, ok, 100.0, opt); }, "nperseg");
  opt.nperseg = 64;
  opt.noverlap = 64;
  ExpectConfigError([&] { H1Transmissibility(ok, ok, 100.0, opt); }, "noverlap");
  ExpectConfigError([&] { H1Transmissibility(ok, with_nan, 100.0); }, "y");
  ExpectConfigError([&] { ReductionRatio(0.0, 1.0); }, "t_passive");
  ExpectConfigError([&] { ReductionRatio({1.0, 1.0}, {1.0}); }, "t_active");
  ExpectConfigError([&] { ReductionRatio({1.0, kNan}, {1.0, 1.0}); }, "t_passive");
  try {
    Rms(with_nan);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("a: [3] = nan"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace activeseat
