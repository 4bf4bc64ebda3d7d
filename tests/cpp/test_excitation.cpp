// Tests of the excitation generators against analytic references, finite differences and inputs
// that must be rejected. Reference values are derived in the comments; none is taken from the code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "plant/iso7096_spectrum.hpp"
#include "plant/iso8608_road.hpp"
#include "plant/random_excitation.hpp"
#include "plant/replay_excitation.hpp"
#include "plant/sampled_excitation.hpp"
#include "plant/shock_excitation.hpp"
#include "plant/sine_excitation.hpp"
#include "plant/stepped_sine_excitation.hpp"
#include "plant/sweep_excitation.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Expects `f()` to throw ConfigError whose field() is `field`.
void ExpectConfigError(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "expected ConfigError on " << field;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

// Times spread over (t0, t1), from a fixed generator.
std::vector<double> TimesIn(double t0, double t1, int count) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(t0, t1);
  std::vector<double> out(static_cast<std::size_t>(count));
  for (double& t : out) t = u(gen);
  return out;
}

// Times inside grid intervals, away from the nodes k·h where the piecewise-linear acceleration has
// a kink (a central difference of ẋ across a kink is off by O(step·jump of the jerk)).
std::vector<double> TimesBetweenNodes(double h, double duration_s, int count) {
  std::vector<double> out;
  for (double t : TimesIn(0.0, duration_s - h, count)) out.push_back((std::floor(t / h) + 0.5) * h);
  return out;
}

// Central differences of x and ẋ must match ẋ and ẍ: |Δx/2δ − ẋ| ≤ tol·max|ẋ| and likewise for ẍ.
void ExpectConsistent(const Excitation& e, const std::vector<double>& times, double tol = 1e-6) {
  const double step = 1e-6;
  double v_scale = 0.0;
  double a_scale = 0.0;
  for (double t : times) {
    v_scale = std::max(v_scale, std::abs(e.Evaluate(t).velocity_m_per_s));
    a_scale = std::max(a_scale, std::abs(e.Evaluate(t).acceleration_m_per_s2));
  }
  ASSERT_GT(v_scale, 0.0) << e.name();
  ASSERT_GT(a_scale, 0.0) << e.name();
  double worst_v = 0.0;
  double worst_a = 0.0;
  for (double t : times) {
    const PlatformMotion lo = e.Evaluate(t - step);
    const PlatformMotion mid = e.Evaluate(t);
    const PlatformMotion hi = e.Evaluate(t + step);
    const double dx = (hi.displacement_m - lo.displacement_m) / (2.0 * step);
    const double dv = (hi.velocity_m_per_s - lo.velocity_m_per_s) / (2.0 * step);
    worst_v = std::max(worst_v, std::abs(dx - mid.velocity_m_per_s) / v_scale);
    worst_a = std::max(worst_a, std::abs(dv - mid.acceleration_m_per_s2) / a_scale);
  }
  EXPECT_LT(worst_v, tol) << e.name();
  EXPECT_LT(worst_a, tol) << e.name();
}

// x, ẋ, ẍ continuous at the grid nodes of a sampled excitation.
void ExpectContinuousAtNodes(const SampledExcitation& e) {
  const double h = e.sample_period_s();
  const double eps = 1e-9 * h;
  double worst = 0.0;
  double a_scale = 0.0;
  for (double a : e.acceleration_samples()) a_scale = std::max(a_scale, std::abs(a));
  for (std::size_t k = 1; k + 1 < e.size(); k += 97) {
    const double t = h * static_cast<double>(k);
    const PlatformMotion lo = e.Evaluate(t - eps);
    const PlatformMotion hi = e.Evaluate(t + eps);
    worst =
        std::max(worst, std::abs(hi.acceleration_m_per_s2 - lo.acceleration_m_per_s2) / a_scale);
  }
  EXPECT_LT(worst, 1e-6) << e.name();
}

// Largest |difference| of the displacement of two excitations over `times`.
double MaxDisplacementDifference(const Excitation& a, const Excitation& b,
                                 const std::vector<double>& times) {
  double worst = 0.0;
  for (double t : times) {
    worst = std::max(worst, std::abs(a.Evaluate(t).displacement_m - b.Evaluate(t).displacement_m));
  }
  return worst;
}

// ---------------------------------------------------------------------------------------------
// Sine

TEST(SineExcitation, MatchesAnalyticSine) {
  SineParams p;
  p.frequency_hz = 2.0;
  p.acceleration_amplitude_m_per_s2 = 1.5;
  p.duration_s = 10.0;
  const SineExcitation sine(p);
  const double w = 2.0 * kPi * 2.0;
  // x = (A/ω²) sin ωt, ẋ = (A/ω) cos ωt, ẍ = −A sin ωt.
  for (double t : {0.0, 0.0625, 0.13, 1.7, 9.99}) {
    const PlatformMotion m = sine.Evaluate(t);
    EXPECT_NEAR(m.displacement_m, 1.5 / (w * w) * std::sin(w * t), 1e-14);
    EXPECT_NEAR(m.velocity_m_per_s, 1.5 / w * std::cos(w * t), 1e-13);
    EXPECT_NEAR(m.acceleration_m_per_s2, -1.5 * std::sin(w * t), 1e-12);
  }
  // A quarter period (t = 0.125 s): the displacement peak X = 1.5/(4π)² = 9.4989 mm.
  EXPECT_NEAR(sine.Evaluate(0.125).displacement_m, 1.5 / (16.0 * kPi * kPi), 1e-15);
  EXPECT_NEAR(sine.acceleration_amplitude_m_per_s2(), 1.5, 1e-15);
  // Outside [0, T]: at rest.
  EXPECT_EQ(sine.Evaluate(-1.0).velocity_m_per_s, 0.0);
  EXPECT_EQ(sine.Evaluate(11.0).velocity_m_per_s, 0.0);
}

TEST(SineExcitation, DisplacementAmplitude) {
  SineParams p;
  p.frequency_hz = 0.5;
  p.displacement_amplitude_m = 0.01;
  const SineExcitation sine(p);
  // A = Xω² = 0.01·π² = 0.098696 m/s²; x(T/4 of a period = 0.5 s) = X.
  EXPECT_NEAR(sine.acceleration_amplitude_m_per_s2(), 0.01 * kPi * kPi, 1e-15);
  EXPECT_NEAR(sine.Evaluate(0.5).displacement_m, 0.01, 1e-15);
  EXPECT_NEAR(sine.Evaluate(0.5).acceleration_m_per_s2, -0.01 * kPi * kPi, 1e-14);
}

TEST(SineExcitation, FadeStartsAndEndsAtRestAndIsPureBetween) {
  SineParams p;
  p.frequency_hz = 1.0;
  p.acceleration_amplitude_m_per_s2 = 1.0;
  p.duration_s = 10.0;
  p.fade_in_s = 2.0;
  p.fade_out_s = 3.0;
  const SineExcitation sine(p);
  for (double t : {0.0, 10.0}) {
    const PlatformMotion m = sine.Evaluate(t);
    EXPECT_NEAR(m.displacement_m, 0.0, 1e-15);
    EXPECT_NEAR(m.velocity_m_per_s, 0.0, 1e-15);
    EXPECT_NEAR(m.acceleration_m_per_s2, 0.0, 1e-14);
  }
  const double w = 2.0 * kPi;
  for (double t : {2.0, 3.3, 6.9}) {
    EXPECT_NEAR(sine.Evaluate(t).acceleration_m_per_s2, -std::sin(w * t), 1e-12);
  }
  // Half-way through the fade-in (t = 1 s) the envelope is w(1/2) = 1/2 − sin(π)/(2π) = 1/2 and
  // sin ωt = 0, so ẋ = X·e·ω cos ωt = (1/ω²)(1/2)ω = 1/(2ω).
  EXPECT_NEAR(sine.Evaluate(1.0).velocity_m_per_s, 0.5 / w, 1e-14);
  ExpectConsistent(sine, TimesIn(0.0, 10.0, 300));
}

// ---------------------------------------------------------------------------------------------
// Sweep

TEST(LogSweepExcitation, MatchesAnalyticSweep) {
  LogSweepParams p;
  p.start_frequency_hz = 0.5;
  p.end_frequency_hz = 10.0;
  p.acceleration_amplitude_m_per_s2 = 1.5;
  p.duration_s = 60.0;
  p.fade_in_s = 0.0;
  p.fade_out_s = 0.0;
  const LogSweepExcitation sweep(p);
  const double r = 20.0;
  const double kappa = std::log(r) / 60.0;
  for (double t : {0.0, 0.77, 12.5, 30.0, 59.0}) {
    // f(t) = f0 r^{t/T}; φ(t) = 2π f0 T/ln r (r^{t/T} − 1); x = (A/ω²) sin φ.
    const double w = 2.0 * kPi * 0.5 * std::pow(r, t / 60.0);
    const double phi = 2.0 * kPi * 0.5 * 60.0 / std::log(r) * (std::pow(r, t / 60.0) - 1.0);
    // With g = A/ω², ġ = −2κg, g̈ = 4κ²g (ω = ω0 e^{κt}):
    // ẍ = g̈ sin φ + (2ġω + gκω) cos φ − gω² sin φ = −A[sin φ + 3(κ/ω) cos φ − 4(κ/ω)² sin φ].
    const double q = kappa / w;
    const PlatformMotion m = sweep.Evaluate(t);
    EXPECT_NEAR(m.displacement_m, 1.5 / (w * w) * std::sin(phi), 1e-12);
    EXPECT_NEAR(m.velocity_m_per_s, 1.5 / w * (std::cos(phi) - 2.0 * q * std::sin(phi)), 1e-11);
    EXPECT_NEAR(m.acceleration_m_per_s2,
                -1.5 * (std::sin(phi) + 3.0 * q * std::cos(phi) - 4.0 * q * q * std::sin(phi)),
                1e-10);
  }
  // Geometric mean frequency at T/2: √(0.5·10) = 2.2361 Hz.
  EXPECT_NEAR(sweep.FrequencyAt(30.0), std::sqrt(5.0), 1e-12);
}

TEST(LogSweepExcitation, SoftDisplacementLimitAndFades) {
  LogSweepParams p;
  p.start_frequency_hz = 0.5;
  p.end_frequency_hz = 10.0;
  p.acceleration_amplitude_m_per_s2 = 1.5;
  p.max_displacement_m = 0.010;
  p.duration_s = 60.0;
  const LogSweepExcitation sweep(p);
  double peak = 0.0;
  for (double t = 0.0; t <= 60.0; t += 1e-3) {
    peak = std::max(peak, std::abs(sweep.Evaluate(t).displacement_m));
  }
  // X = A/√(ω⁴ + (A/X_max)²) < X_max everywhere; at 0.5 Hz it is 1.5/√(π⁴ + 150²) = 9.978 mm.
  EXPECT_LT(peak, 0.010);
  EXPECT_GT(peak, 0.0099);
  // Above the knee (ω² ≫ A/X_max = 150 s⁻², i.e. f ≫ 1.95 Hz) the acceleration amplitude → A:
  // near the end (before the fade-out) |ẍ| peaks within 1 % of 1.5 m/s².
  double a_peak = 0.0;
  for (double t = 55.0; t <= 57.0; t += 1e-4) {
    a_peak = std::max(a_peak, std::abs(sweep.Evaluate(t).acceleration_m_per_s2));
  }
  EXPECT_NEAR(a_peak, 1.5, 0.015);
  const PlatformMotion start = sweep.Evaluate(0.0);
  EXPECT_EQ(start.displacement_m, 0.0);
  EXPECT_EQ(start.velocity_m_per_s, 0.0);
  EXPECT_NEAR(sweep.Evaluate(60.0).displacement_m, 0.0, 1e-15);
  ExpectConsistent(sweep, TimesIn(0.0, 60.0, 400));
}

// ---------------------------------------------------------------------------------------------
// Stepped sine

TEST(SteppedSine, LogSpacedFrequencies) {
  const std::vector<double> f = LogSpacedFrequencies(0.5, 10.0, 5);
  ASSERT_EQ(f.size(), 5u);
  // Ratio (10/0.5)^(1/4) = 2.1147.
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_NEAR(f[i], 0.5 * std::pow(20.0, i / 4.0), 1e-12);
  }
  EXPECT_EQ(f.back(), 10.0);
}

TEST(SteppedSine, DwellsAreSteadySinesWithCap) {
  SteppedSineParams p;
  p.frequencies_hz = {0.5, 4.0};
  p.acceleration_amplitude_m_per_s2 = 1.5;
  p.max_displacement_m = 0.010;
  p.settle_periods = 3;
  p.min_settle_s = 2.0;
  p.measure_periods = 4;
  p.min_measure_s = 0.0;
  p.fade_periods = 1;
  const SteppedSineExcitation e(p);
  const std::vector<SineDwell> d = e.dwells();
  ASSERT_EQ(d.size(), 2u);
  // 0.5 Hz: 1.5/π² = 0.152 m > 10 mm, so X = 10 mm and A = 0.01·π² m/s². Settle = max(3, ⌈2·0.5⌉) =
  // 3 periods = 6 s, measure 4 periods = 8 s, fade 1 period = 2 s: the dwell lasts 16 s.
  EXPECT_NEAR(d[0].acceleration_amplitude_m_per_s2, 0.01 * kPi * kPi, 1e-14);
  EXPECT_DOUBLE_EQ(d[0].start_s, 0.0);
  EXPECT_DOUBLE_EQ(d[0].settle_s, 6.0);
  EXPECT_DOUBLE_EQ(d[0].end_s, 14.0);
  // 4 Hz: X = 1.5/(8π)² = 2.37 mm < 10 mm, A = 1.5. Settle = max(3, ⌈8⌉) = 8 periods = 2 s,
  // measure 1 s, fade 0.25 s; it starts at 16 s.
  EXPECT_NEAR(d[1].acceleration_amplitude_m_per_s2, 1.5, 1e-14);
  EXPECT_DOUBLE_EQ(d[1].start_s, 16.0);
  EXPECT_DOUBLE_EQ(d[1].settle_s, 2.0);
  EXPECT_DOUBLE_EQ(d[1].end_s, 19.0);
  EXPECT_DOUBLE_EQ(e.duration_s(), 19.25);
  // In the measure windows: pure sines of phase ω(t − start).
  for (double t : {6.0, 9.1, 13.9}) {
    EXPECT_NEAR(e.Evaluate(t).displacement_m, 0.01 * std::sin(kPi * t), 1e-14);
  }
  const double w1 = 8.0 * kPi;
  for (double t : {18.0, 18.3, 18.97}) {
    EXPECT_NEAR(e.Evaluate(t).acceleration_m_per_s2, -1.5 * std::sin(w1 * (t - 16.0)), 1e-11);
  }
  // At rest at the dwell boundary (and C²: the envelope's derivatives vanish there).
  for (double t : {0.0, 16.0, 19.25}) {
    const PlatformMotion m = e.Evaluate(t);
    EXPECT_NEAR(m.displacement_m, 0.0, 1e-15);
    EXPECT_NEAR(m.velocity_m_per_s, 0.0, 1e-14);
    EXPECT_NEAR(m.acceleration_m_per_s2, 0.0, 1e-12);
  }
  ExpectConsistent(e, TimesIn(0.0, 19.25, 400));
}

// ---------------------------------------------------------------------------------------------
// Sampled base

TEST(SampledExcitation, IntegratesPolynomialsExactly) {
  // ẍ = 2 + 3t (linear: exactly piecewise linear on any grid) from x0 = 0.1, v0 = −0.2 gives
  // ẋ = −0.2 + 2t + 1.5t², x = 0.1 − 0.2t + t² + 0.5t³.
  const double h = 0.01;
  std::vector<double> a;
  for (int k = 0; k <= 100; ++k) a.push_back(2.0 + 3.0 * h * k);
  const SampledExcitation e(a, h, 0.1, -0.2);
  for (double t : {0.0, 0.005, 0.333, 0.999, 1.0}) {
    const PlatformMotion m = e.Evaluate(t);
    EXPECT_NEAR(m.acceleration_m_per_s2, 2.0 + 3.0 * t, 1e-12);
    EXPECT_NEAR(m.velocity_m_per_s, -0.2 + 2.0 * t + 1.5 * t * t, 1e-12);
    EXPECT_NEAR(m.displacement_m, 0.1 - 0.2 * t + t * t + 0.5 * t * t * t, 1e-12);
  }
  EXPECT_DOUBLE_EQ(e.duration_s(), 1.0);
  EXPECT_EQ(e.Evaluate(2.0).velocity_m_per_s, 0.0);
}

TEST(SampledExcitation, FromAccelerationRemovesOffsetAndTrend) {
  // Acceleration of x = X sin²(πt/T)·sin(ωt) (starts and ends at rest), with and without a sensor
  // offset 0.05 m/s² and a drift 0.01 m/s³·t, which alone would grow to 0.05·T²/2 + 0.01·T³/6 = 23
  // m.
  const double h = 0.005;
  const double T = 20.0;
  const double w = 2.0 * kPi * 1.3;
  const double q = kPi / T;
  const int n = static_cast<int>(T / h) + 1;
  auto x_true = [&](double t) { return 0.02 * std::pow(std::sin(q * t), 2) * std::sin(w * t); };
  // Second derivative of 0.02·(1 − cos 2qt)/2·sin ωt, by the product rule.
  auto a_true = [&](double t) {
    const double env = 0.5 * (1.0 - std::cos(2 * q * t));
    const double env_d = q * std::sin(2 * q * t);
    const double env_dd = 2 * q * q * std::cos(2 * q * t);
    return 0.02 * (env_dd * std::sin(w * t) + 2 * env_d * w * std::cos(w * t) -
                   env * w * w * std::sin(w * t));
  };
  std::vector<double> a(static_cast<std::size_t>(n));
  std::vector<double> a_biased(a.size());
  for (int k = 0; k < n; ++k) {
    a[static_cast<std::size_t>(k)] = a_true(k * h);
    a_biased[static_cast<std::size_t>(k)] = a_true(k * h) + 0.05 + 0.01 * k * h;
  }
  const SampledExcitation clean = SampledExcitation::FromAcceleration(a, h, 0.0);
  const SampledExcitation biased = SampledExcitation::FromAcceleration(a_biased, h, 0.0);
  const std::vector<double> times = TimesIn(0.0, T, 500);
  EXPECT_LT(MaxDisplacementDifference(clean, biased, times), 1e-10);
  // What is removed besides the offset is a cubic in t (the least-squares cubic of x): the fourth
  // difference of x_replayed − x_true on a 2 s grid vanishes up to the piecewise-linear
  // integration error, (ωh)²/12 = 1.4e-4 relative.
  auto diff = [&](double t) { return biased.Evaluate(t).displacement_m - x_true(t); };
  for (double t : {1.0, 5.5, 11.0}) {
    const double d4 = diff(t) - 4 * diff(t + 2) + 6 * diff(t + 4) - 4 * diff(t + 6) + diff(t + 8);
    EXPECT_LT(std::abs(d4), 16 * 2e-4 * 0.02);
  }
  double worst = 0.0;
  for (double t : times) worst = std::max(worst, std::abs(diff(t)));
  EXPECT_LT(worst, 0.05 * 0.02);  // and that cubic is small

  const SampledExcitation tapered = SampledExcitation::FromAcceleration(a_biased, h, 0.5);
  EXPECT_NEAR(tapered.Evaluate(0.0).displacement_m, 0.0, 1e-15);
  EXPECT_NEAR(tapered.Evaluate(0.0).velocity_m_per_s, 0.0, 1e-9);
  EXPECT_NEAR(tapered.Evaluate(T).displacement_m, 0.0, 1e-12);
  EXPECT_NEAR(tapered.Evaluate(T).velocity_m_per_s, 0.0, 1e-9);
  ExpectConsistent(tapered, TimesBetweenNodes(h, T, 300));
  ExpectContinuousAtNodes(tapered);
}

TEST(SampledExcitation, FromDisplacementReproducesNodes) {
  const double h = 0.01;
  std::vector<double> x;
  for (int k = 0; k <= 400; ++k) x.push_back(0.01 * std::sin(2.0 * kPi * 0.7 * k * h) + 0.003);
  const SampledExcitation e = SampledExcitation::FromDisplacement(x, h);
  for (std::size_t k = 0; k < x.size(); k += 13) {
    EXPECT_NEAR(e.Evaluate(h * static_cast<double>(k)).displacement_m, x[k], 1e-14);
  }
  // Interior: the spline's second derivative approximates −ω²·0.01 sin ωt, ω = 2π·0.7, with the
  // relative error (6/h²)(cos θ − 1)/(cos θ + 2)/(−ω²) − 1 ≈ θ²/12 = 1.6e-4, θ = ωh.
  const double w = 2.0 * kPi * 0.7;
  for (double t : {1.0, 2.0, 3.0}) {
    EXPECT_NEAR(e.Evaluate(t).acceleration_m_per_s2, -w * w * 0.01 * std::sin(w * t),
                2.5e-4 * w * w * 0.01);
  }
  ExpectConsistent(e, TimesBetweenNodes(h, 4.0, 300));
}

// ---------------------------------------------------------------------------------------------
// Random generators

TEST(BandLimitedRandom, RmsReproducibilityAndConsistency) {
  BandLimitedRandomParams p;
  p.rms_acceleration_m_per_s2 = 1.2;
  p.low_frequency_hz = 0.5;
  p.high_frequency_hz = 10.0;
  p.duration_s = 120.0;
  p.seed = 42;
  const BandLimitedRandomExcitation e(p);
  // Untapered interior: r.m.s. of the samples between the tapers ≈ target (exact before tapering).
  const std::vector<double>& a = e.acceleration_samples();
  double sum = 0.0;
  const std::size_t skip = 200;  // 1 s at 200 Hz, past the 0.5 s taper
  for (std::size_t k = skip; k + skip < a.size(); ++k) sum += a[k] * a[k];
  EXPECT_NEAR(std::sqrt(sum / static_cast<double>(a.size() - 2 * skip)), 1.2, 0.012);
  EXPECT_NEAR(e.TargetPsd(5.0), 1.44 / 9.5, 1e-15);
  EXPECT_EQ(e.TargetPsd(11.0), 0.0);
  // Starts and ends at rest at 0.
  EXPECT_EQ(e.Evaluate(0.0).displacement_m, 0.0);
  EXPECT_NEAR(e.Evaluate(0.0).velocity_m_per_s, 0.0, 1e-6);
  EXPECT_NEAR(e.Evaluate(e.duration_s()).displacement_m, 0.0, 1e-10);
  ExpectConsistent(e, TimesBetweenNodes(e.sample_period_s(), e.duration_s(), 400));
  ExpectContinuousAtNodes(e);

  const BandLimitedRandomExcitation same(p);
  const std::vector<double> times = TimesIn(0.0, 120.0, 1000);
  for (double t : times) {
    const PlatformMotion m1 = e.Evaluate(t);
    const PlatformMotion m2 = same.Evaluate(t);
    EXPECT_EQ(m1.displacement_m, m2.displacement_m);
    EXPECT_EQ(m1.velocity_m_per_s, m2.velocity_m_per_s);
    EXPECT_EQ(m1.acceleration_m_per_s2, m2.acceleration_m_per_s2);
  }
  p.seed = 43;
  const BandLimitedRandomExcitation other(p);
  EXPECT_GT(MaxDisplacementDifference(e, other, times), 1e-3);
}

TEST(Iso8608Road, ReproducibleConsistentAndClassScaled) {
  Iso8608RoadParams p;
  p.road_class = Iso8608Class::kC;
  p.speed_m_per_s = 10.0;
  p.duration_s = 60.0;
  p.seed = 5;
  const Iso8608RoadExcitation c(p);
  ExpectConsistent(c, TimesBetweenNodes(c.sample_period_s(), c.duration_s(), 400));
  ExpectContinuousAtNodes(c);
  // ISO 8608 geometric means (standards.md §2.3): A 16e-6 m³, C 256e-6 m³, H 262144e-6 m³.
  EXPECT_DOUBLE_EQ(Iso8608ReferencePsd(Iso8608Class::kA), 16e-6);
  EXPECT_DOUBLE_EQ(Iso8608ReferencePsd(Iso8608Class::kC), 256e-6);
  EXPECT_DOUBLE_EQ(Iso8608ReferencePsd(Iso8608Class::kH), 262144e-6);
  // G_d(n) = G_d(n0)(n/n0)^-2: at n = 1 cycle/m, class C gives 256e-6/100.
  EXPECT_DOUBLE_EQ(Iso8608SpatialPsd(Iso8608Class::kC, 1.0), 256e-8);
  // G_z(f) = G_d(n0) n0² V/(f² + (n_c V)²): at 2 Hz, 256e-6·0.01·10/(4 + 0.01).
  EXPECT_NEAR(c.TargetDisplacementPsd(2.0), 256e-7 / 4.01, 1e-18);

  const Iso8608RoadExcitation same(p);
  const std::vector<double> times = TimesIn(0.0, 60.0, 500);
  EXPECT_EQ(MaxDisplacementDifference(c, same, times), 0.0);
  // Same seed, class E: the PSD is 16× larger, so the displacement is exactly 4× larger.
  p.road_class = Iso8608Class::kE;
  const Iso8608RoadExcitation e(p);
  for (double t : {3.0, 17.2, 44.4}) {
    EXPECT_NEAR(e.Evaluate(t).displacement_m, 4.0 * c.Evaluate(t).displacement_m, 1e-12);
  }
  p.seed = 6;
  const Iso8608RoadExcitation other(p);
  EXPECT_GT(MaxDisplacementDifference(e, other, times), 1e-3);
}

TEST(Iso7096, SpecPsdAndGenerator) {
  // standards.md §2.2 table (HVLab): EM3 high-pass 1.5 Hz/4, low-pass 3.0 Hz/4, G_max 1.93,
  // target 1.73 m/s² in 0.89–11.22 Hz; computed G(f) peak 1.71 at 2.12 Hz. EM7: 2.26 (see header).
  const Iso7096ClassSpec& em3 = Iso7096Spec(Iso7096Class::kEM3);
  EXPECT_STREQ(em3.name, "EM3");
  EXPECT_EQ(em3.highpass_poles, 4);
  EXPECT_DOUBLE_EQ(em3.target_rms_m_per_s2, 1.73);
  EXPECT_DOUBLE_EQ(em3.band_high_hz, 11.22);
  EXPECT_NEAR(Iso7096TargetPsd(Iso7096Class::kEM3, 2.12), 1.71, 0.01);
  EXPECT_DOUBLE_EQ(Iso7096Spec(Iso7096Class::kEM7).target_rms_m_per_s2, 2.26);
  EXPECT_NEAR(Iso7096TargetPsd(Iso7096Class::kEM6, 7.65), 0.34, 0.005);
  // At its corner a 2-pole section has power gain Q², so the 4-pole 1.5 Hz high-pass gives
  // (0.541·1.306)² = 0.4992 (exact Butterworth: 1/2); the 4-pole 3 Hz low-pass at half its corner
  // gives the Butterworth 1/(1 + 0.5^8) to within 0.1 % with those rounded Q values.
  EXPECT_NEAR(Iso7096TargetPsd(Iso7096Class::kEM3, 1.5),
              1.93 * std::pow(0.541 * 1.306, 2) / (1.0 + std::pow(0.5, 8)), 1e-3);
  EXPECT_EQ(Iso7096TargetPsd(Iso7096Class::kEM3, 0.0), 0.0);

  Iso7096Params p;
  p.em_class = Iso7096Class::kEM1;
  p.duration_s = 60.0;
  p.seed = 3;
  const Iso7096Excitation e(p);
  EXPECT_NE(e.name().find("EM1"), std::string::npos);
  EXPECT_EQ(e.Evaluate(0.0).displacement_m, 0.0);
  EXPECT_NEAR(e.Evaluate(e.duration_s()).displacement_m, 0.0, 1e-10);
  ExpectConsistent(e, TimesBetweenNodes(e.sample_period_s(), e.duration_s(), 400));
  ExpectContinuousAtNodes(e);
  // No drift: the displacement stays within a few centimetres (EM1 displacement r.m.s. is about
  // 1.71/(2π·2)² ≈ 1 cm) over the whole minute.
  double peak = 0.0;
  for (double x : e.displacement_samples()) peak = std::max(peak, std::abs(x));
  EXPECT_LT(peak, 0.08);
  const Iso7096Excitation same(p);
  const std::vector<double> times = TimesIn(0.0, 60.0, 500);
  EXPECT_EQ(MaxDisplacementDifference(e, same, times), 0.0);
  p.seed = 4;
  EXPECT_GT(MaxDisplacementDifference(e, Iso7096Excitation(p), times), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Shock

TEST(HalfSineShock, PeakAndNetZeroMotion) {
  HalfSineShockParams p;
  p.peak_acceleration_m_per_s2 = 20.0;
  p.pulse_duration_s = 0.1;
  p.compensation_ratio = 4.0;
  p.start_s = 0.5;
  p.duration_s = 2.0;
  const HalfSineShockExcitation e(p);
  // Main pulse centred at 0.5 + 0.4 + 0.05 = 0.95 s with ẍ = A there; ẋ is 0 at the centre.
  EXPECT_DOUBLE_EQ(e.peak_time_s(), 0.95);
  EXPECT_NEAR(e.Evaluate(0.95).acceleration_m_per_s2, 20.0, 1e-12);
  EXPECT_NEAR(e.Evaluate(0.95).velocity_m_per_s, 0.0, 1e-12);
  // Velocity after the pre-pulse: −AD/π (its area −(A/8)·(2·0.4/π)).
  EXPECT_NEAR(e.Evaluate(0.9).velocity_m_per_s, -20.0 * 0.1 / kPi, 1e-12);
  // After the pulses (0.5 + 0.9 = 1.4 s): at rest at 0.
  for (double t : {1.4, 1.7}) {
    const PlatformMotion m = e.Evaluate(t);
    EXPECT_NEAR(m.displacement_m, 0.0, 1e-14);
    EXPECT_NEAR(m.velocity_m_per_s, 0.0, 1e-13);
    EXPECT_NEAR(m.acceleration_m_per_s2, 0.0, 1e-12);
  }
  // Extreme displacement, from dense sampling, against −A·D²(k/(2π) + 1/π²) = −0.14758 m.
  double lowest = 0.0;
  double highest = 0.0;
  for (double t = 0.0; t <= 2.0; t += 1e-5) {
    lowest = std::min(lowest, e.Evaluate(t).displacement_m);
    highest = std::max(highest, e.Evaluate(t).displacement_m);
  }
  EXPECT_NEAR(lowest, -20.0 * 0.01 * (4.0 / (2.0 * kPi) + 1.0 / (kPi * kPi)), 1e-9);
  EXPECT_NEAR(highest, 0.0, 1e-15);
  EXPECT_NEAR(e.peak_displacement_m(), lowest, 1e-9);
  ExpectConsistent(e, TimesIn(0.5, 1.4, 400));

  HalfSineShockParams bump = p;
  bump.peak_acceleration_m_per_s2 = 0.0;
  bump.peak_displacement_m = 0.03;
  const HalfSineShockExcitation b(bump);
  double top = 0.0;
  for (double t = 0.0; t <= 2.0; t += 1e-5) top = std::max(top, b.Evaluate(t).displacement_m);
  EXPECT_NEAR(top, 0.03, 1e-9);
  EXPECT_LT(b.peak_acceleration_m_per_s2(), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Replay

TEST(Replay, DisplacementAndAccelerationRoundTrip) {
  // x = 0.01 sin²(πt/T) sin(2π·1.7 t) on a slightly irregular clock, replayed as displacement.
  const double T = 10.0;
  std::vector<double> t;
  std::vector<double> x;
  std::vector<double> a;
  const double w = 2.0 * kPi * 1.7;
  const double q = kPi / T;
  for (int k = 0; k <= 2000; ++k) {
    const double tk = k * 0.005;
    t.push_back(tk);
    const double env = std::pow(std::sin(q * tk), 2);
    x.push_back(0.01 * env * std::sin(w * tk));
    const double env_d = q * std::sin(2 * q * tk);
    const double env_dd = 2 * q * q * std::cos(2 * q * tk);
    a.push_back(0.01 * (env_dd * std::sin(w * tk) + 2 * env_d * w * std::cos(w * tk) -
                        env * w * w * std::sin(w * tk)));
  }
  ReplayParams p;
  p.quantity = ReplayQuantity::kDisplacement;
  p.taper_s = 0.0;
  const ReplayExcitation disp(t, x, p);
  EXPECT_NEAR(disp.sample_period_s(), 0.005, 1e-15);
  for (std::size_t k = 0; k < t.size(); k += 37) {
    EXPECT_NEAR(disp.Evaluate(t[k]).displacement_m, x[k], 1e-12);
    EXPECT_NEAR(disp.Evaluate(t[k]).acceleration_m_per_s2, a[k], 2e-3 * 0.01 * w * w);
  }
  ExpectConsistent(disp, TimesBetweenNodes(0.005, T, 300));

  // Replayed as acceleration with a sensor offset: the displacement comes back up to the small
  // least-squares cubic that drift removal takes out (exact comparison: tests/python).
  std::vector<double> a_offset(a);
  for (double& v : a_offset) v += 0.2;
  p.quantity = ReplayQuantity::kAcceleration;
  const ReplayExcitation acc(t, a_offset, p);
  for (std::size_t k = 0; k < t.size(); k += 37) {
    EXPECT_NEAR(acc.Evaluate(t[k]).displacement_m, x[k], 1e-3 * 0.01);
  }
}

TEST(Replay, ResamplesAndReadsCsv) {
  const std::string path = ::testing::TempDir() + "activeseat_replay_test.csv";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "# recorded platform\n\"time_s\", accel_z, other\n");
    for (int k = 0; k <= 1000; ++k) {
      std::fprintf(f, "%.6f, %.9f, 0\n", 0.01 * k, std::sin(2.0 * kPi * 1.0 * 0.01 * k));
    }
    std::fclose(f);
  }
  ReplayParams p;
  p.sample_rate_hz = 50.0;
  p.taper_s = 1.0;
  const ReplayExcitation e = ReplayExcitation::FromCsv(path, "time_s", "accel_z", p);
  EXPECT_NEAR(e.sample_period_s(), 0.02, 1e-15);
  EXPECT_EQ(e.size(), 501u);
  EXPECT_NEAR(e.duration_s(), 10.0, 1e-12);
  // Away from the tapers, ẍ is the recorded sine (which has zero mean and trend over 10 periods).
  for (double t : {2.0, 4.51, 7.77}) {
    EXPECT_NEAR(e.Evaluate(t).acceleration_m_per_s2, std::sin(2.0 * kPi * t), 2e-3);
  }
  ExpectConsistent(e, TimesBetweenNodes(0.02, 10.0, 300));
  ExpectConfigError([&] { ReplayExcitation::FromCsv(path, "time_s", "accel_x", p); },
                    "value_column");
  ExpectConfigError([&] { ReplayExcitation::FromCsv(path, "t", "accel_z", p); }, "time_column");
  try {
    ReplayExcitation::FromCsv(path + ".missing", "t", "a", p);
    ADD_FAILURE() << "read a missing file";
  } catch (const IoError& e) {
    EXPECT_EQ(e.field(), "path");
    EXPECT_EQ(e.path(), path + ".missing");
    EXPECT_EQ(e.error_number(), ENOENT);
  }
  std::remove(path.c_str());
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(ExcitationConfig, RejectsBadInputNamingTheField) {
  ExpectConfigError([] { SineExcitation({-1.0, 1.0, 0.0, 10.0, 0.0, 0.0}); }, "frequency_hz");
  ExpectConfigError(
      [] {
        SineExcitation({1.0, 1.0, 0.01, 10.0, 0.0, 0.0});
      },
      "acceleration_amplitude_m_per_s2");
  ExpectConfigError(
      [] {
        SineExcitation({1.0, 0.0, 0.0, 10.0, 0.0, 0.0});
      },
      "acceleration_amplitude_m_per_s2");
  ExpectConfigError([] { SineExcitation({1.0, 1.0, 0.0, 10.0, 6.0, 5.0}); }, "fade_out_s");
  ExpectConfigError(
      [] {
        LogSweepParams p;
        p.end_frequency_hz = p.start_frequency_hz;
        LogSweepExcitation e(p);
      },
      "end_frequency_hz");
  ExpectConfigError(
      [] {
        SteppedSineParams p;
        p.frequencies_hz = {};
        SteppedSineExcitation e(p);
      },
      "frequencies_hz");
  ExpectConfigError(
      [] {
        SteppedSineParams p;
        p.frequencies_hz = {1.0, -2.0};
        SteppedSineExcitation e(p);
      },
      "frequencies_hz[1]");
  ExpectConfigError(
      [] {
        SteppedSineParams p;
        p.fade_periods = p.settle_periods + 1;
        SteppedSineExcitation e(p);
      },
      "fade_periods");
  ExpectConfigError(
      [] {
        BandLimitedRandomParams p;
        p.high_frequency_hz = 150.0;  // above fs/2 = 100 Hz
        BandLimitedRandomExcitation e(p);
      },
      "high_frequency_hz");
  ExpectConfigError(
      [] {
        BandLimitedRandomParams p;
        p.duration_s = std::nan("");
        BandLimitedRandomExcitation e(p);
      },
      "duration_s");
  ExpectConfigError(
      [] {
        Iso7096Params p;
        p.em_class = static_cast<Iso7096Class>(12);
        Iso7096Excitation e(p);
      },
      "em_class");
  ExpectConfigError(
      [] {
        Iso7096Params p;
        p.sample_rate_hz = 50.0;
        Iso7096Excitation e(p);
      },
      "sample_rate_hz");
  ExpectConfigError(
      [] {
        Iso7096Params p;
        p.taper_s = 40.0;
        Iso7096Excitation e(p);
      },
      "taper_s");
  ExpectConfigError(
      [] {
        Iso8608RoadParams p;
        p.speed_m_per_s = 0.0;
        Iso8608RoadExcitation e(p);
      },
      "speed_m_per_s");
  ExpectConfigError(
      [] {
        Iso8608RoadParams p;
        p.max_frequency_hz = 500.0;
        Iso8608RoadExcitation e(p);
      },
      "max_frequency_hz");
  ExpectConfigError([] { HalfSineShockExcitation e(HalfSineShockParams{}); },
                    "peak_acceleration_m_per_s2");
  ExpectConfigError(
      [] {
        HalfSineShockParams p;
        p.peak_acceleration_m_per_s2 = 10.0;
        p.duration_s = 1.0;  // the pulses end at 0.5 + 9·0.1 = 1.4 s
        HalfSineShockExcitation e(p);
      },
      "duration_s");
  ExpectConfigError([] { SampledExcitation({1.0}, 0.01); }, "acceleration_m_per_s2");
  ExpectConfigError(
      [] {
        SampledExcitation({1.0, std::nan(""), 2.0}, 0.01);
      },
      "acceleration_m_per_s2");
  ExpectConfigError([] { SampledExcitation({1.0, 2.0}, 0.0); }, "sample_period_s");

  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4};
  const std::vector<double> v = {0.0, 1.0, 0.0, -1.0, 0.0};
  const ReplayParams p;
  ExpectConfigError([&] { ReplayExcitation(t, {0.0, 1.0, 0.0}, p); }, "values");
  ExpectConfigError([&] { ReplayExcitation({0.0, 0.1, 0.2}, {0.0, 1.0, 0.0}, p); }, "time_s");
  ExpectConfigError([&] { ReplayExcitation({0.0, 0.1, 0.3, 0.2, 0.4}, v, p); }, "time_s[3]");
  ExpectConfigError([&] { ReplayExcitation({0.0, 0.1, 0.1, 0.2, 0.4}, v, p); }, "time_s[2]");
  ExpectConfigError([&] { ReplayExcitation(t, {0.0, 1.0, std::nan(""), -1.0, 0.0}, p); }, "values");
  ExpectConfigError(
      [&] {
        ReplayParams q;
        q.lowpass_hz = 6.0;  // fs = 10 Hz
        ReplayExcitation(t, v, q);
      },
      "lowpass_hz");
}

TEST(ExcitationConfig, MessagesGiveTheValue) {
  try {
    SineExcitation({-3.5, 1.0, 0.0, 10.0, 0.0, 0.0});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("-3.5"), std::string::npos) << e.what();
  }
}

// Shared, immutable: one object evaluated from several call sites gives identical results.
TEST(Excitation, SharedPointerUse) {
  SineParams p;
  p.acceleration_amplitude_m_per_s2 = 1.0;
  const std::shared_ptr<const Excitation> e = std::make_shared<SineExcitation>(p);
  const std::shared_ptr<const Excitation> copy = e;
  EXPECT_EQ(e->Evaluate(0.3).displacement_m, copy->Evaluate(0.3).displacement_m);
  EXPECT_TRUE(e->dwells().empty());
  EXPECT_NE(e->name().find("sine 2 Hz"), std::string::npos) << e->name();
}

}  // namespace
}  // namespace activeseat
