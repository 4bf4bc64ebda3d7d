// Input interpolation of the identification models (cpp/ident/input_interpolation.hpp): each
// model against the closed-form signals it must reproduce exactly, and the plant's autodiff
// Jacobian with interpolated inputs, a periodic pre-pass and a skipped window against central
// differences. The frequency responses (gain and delay) are checked in
// tests/python/test_identify_inputs.py.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/config_error.hpp"
#include "ident/input_interpolation.hpp"
#include "ident/plant_fit.hpp"

namespace activeseat {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

std::vector<double> Sampled(int n, double (*f)(double)) {
  std::vector<double> u(n);
  for (int k = 0; k < n; ++k) u[k] = f(k);
  return u;
}

const InputInterpolation kAll[] = {InputInterpolation::kZoh, InputInterpolation::kLinear,
                                   InputInterpolation::kCubic, InputInterpolation::kBandlimited,
                                   InputInterpolation::kBandlimitedPeriodic};

TEST(IdentInputInterpolation, EveryModelIsExactAtTheSamples) {
  const auto u = Sampled(37, [](double k) { return std::sin(0.3 * k) + 0.01 * k * k; });
  const int p = 6;
  for (InputInterpolation kind : kAll) {
    const auto g = InterpolateInput(u, kind, p, false);
    const bool periodic = kind == InputInterpolation::kBandlimitedPeriodic;
    const int intervals = periodic ? 37 : 36;
    ASSERT_EQ(g.size(), static_cast<std::size_t>(intervals * (p + 1)))
        << InputInterpolationName(kind);
    for (int k = 0; k < intervals; ++k) {
      EXPECT_NEAR(g[k * (p + 1)], u[k], 1e-12) << InputInterpolationName(kind) << " k " << k;
      const double end = kind == InputInterpolation::kZoh ? u[k] : u[(k + 1) % 37];
      EXPECT_NEAR(g[k * (p + 1) + p], end, 1e-12) << InputInterpolationName(kind) << " k " << k;
    }
  }
}

TEST(IdentInputInterpolation, ZohHoldsLinearAndCubicReproduceTheirPolynomials) {
  const int p = 8;
  const auto line = Sampled(20, [](double k) { return 0.5 - 0.25 * k; });
  const auto quad = Sampled(20, [](double k) { return 1.0 + 0.3 * k - 0.05 * k * k; });
  const auto zoh = InterpolateInput(line, InputInterpolation::kZoh, p, false);
  const auto lin = InterpolateInput(line, InputInterpolation::kLinear, p, false);
  const auto cub = InterpolateInput(quad, InputInterpolation::kCubic, p, false);
  for (int k = 0; k < 19; ++k)
    for (int j = 0; j <= p; ++j) {
      const double t = k + static_cast<double>(j) / p;
      EXPECT_DOUBLE_EQ(zoh[k * (p + 1) + j], line[k]);
      EXPECT_NEAR(lin[k * (p + 1) + j], 0.5 - 0.25 * t, 1e-13);
      if (k >= 1 && k + 2 < 20)  // Catmull–Rom reproduces quadratics (ends are linear)
        EXPECT_NEAR(cub[k * (p + 1) + j], 1.0 + 0.3 * t - 0.05 * t * t, 1e-12) << k << " " << j;
    }
}

TEST(IdentInputInterpolation, BandlimitedIsExactForTrigonometricPolynomials) {
  // Periodic: a sum of harmonics of the record length below Nyquist is reproduced to round-off,
  // for even and odd lengths.
  for (int n : {64, 75}) {
    auto f = [n](double t) {
      return 1.0 + std::sin(kTwoPi * 3 * t / n) + 0.4 * std::cos(kTwoPi * 11 * t / n + 0.7);
    };
    std::vector<double> u(n);
    for (int k = 0; k < n; ++k) u[k] = f(k);
    const int p = 5;
    const auto g = InterpolateInput(u, InputInterpolation::kBandlimitedPeriodic, p, false);
    double err = 0.0;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j <= p; ++j)
        err = std::max(err, std::abs(g[k * (p + 1) + j] - f(k + static_cast<double>(j) / p)));
    EXPECT_LT(err, 1e-12) << n;
  }
  // Zero-padded: a slow sinusoid (not periodic in the record) plus a ramp is reproduced away
  // from the ends.
  const int n = 400, p = 4;
  auto f = [](double t) { return 0.002 * t + std::sin(kTwoPi * 0.037 * t + 0.3); };
  std::vector<double> u(n);
  for (int k = 0; k < n; ++k) u[k] = f(k);
  const auto g = InterpolateInput(u, InputInterpolation::kBandlimited, p, false);
  double err = 0.0;
  for (int k = 40; k < n - 40; ++k)
    for (int j = 0; j <= p; ++j)
      err = std::max(err, std::abs(g[k * (p + 1) + j] - f(k + static_cast<double>(j) / p)));
  EXPECT_LT(err, 2e-3);
}

TEST(IdentInputInterpolation, BadArgumentsRaiseConfigError) {
  const std::vector<double> u = {0.0, 1.0, 2.0};
  EXPECT_THROW(InterpolateInput({1.0}, InputInterpolation::kLinear, 4, false), ConfigError);
  EXPECT_THROW(InterpolateInput(u, InputInterpolation::kLinear, 0, false), ConfigError);
  EXPECT_THROW(InterpolateInput(u, static_cast<InputInterpolation>(9), 4, false), ConfigError);
  // A periodic FFT of a length with a large prime factor is refused rather than slow.
  std::vector<double> prime(1009, 0.0);
  prime[3] = 1.0;
  try {
    InterpolateInput(prime, InputInterpolation::kBandlimitedPeriodic, 2, false, "rec.command");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rec.command"), std::string::npos) << e.what();
  }
}

// A 1-DOF record driven by a measured-force multisine (k_u = 1 N/V), periodic over 1 s.
PlantRecord ForceRecord(int n, InputInterpolation kind) {
  PlantRecord r;
  r.name = "force";
  const double ts = 1.0 / n;
  for (int k = 0; k < n; ++k) {
    const double t = k * ts;
    r.time_s.push_back(t);
    r.command_V.push_back(30.0 * std::sin(kTwoPi * 7 * t) + 20.0 * std::sin(kTwoPi * 23 * t + 1.0));
    r.deformation_m.push_back(1e-4 * std::sin(kTwoPi * 7 * t));  // any varying data
  }
  r.command_interpolation = kind;
  return r;
}

TEST(IdentInputInterpolation, PlantJacobianMatchesCentralDifferencesForEveryModel) {
  for (InputInterpolation kind : kAll) {
    const PlantRecord rec = ForceRecord(300, kind);
    Plant1DofConfig c;
    c.terms.friction = false;
    c.periodic = kind == InputInterpolation::kBandlimitedPeriodic;
    c.skip_s = 0.05;
    c.substeps = 3;
    const std::vector<double> values = {3.0, 4e4,   15.0,   0.0, 0.005, 6e4,
                                        1.0, 600.0, -900.0, 1.0, 1.0};
    for (std::size_t i = 0; i < values.size(); ++i) c.parameters[i].value = values[i];
    c.parameters[0].fixed = false;  // m free, k_u fixed (a measured force)
    c.parameters[10].fixed = true;
    std::vector<double> r0;
    Eigen::MatrixXd jac;
    Plant1DofResiduals({rec}, c, &r0, &jac);
    ASSERT_EQ(r0.size(), 300u - 15u) << "skip_s = 0.05 s drops 15 samples";
    int col = 0;
    for (std::size_t i = 0; i < c.parameters.size(); ++i) {
      if (c.parameters[i].fixed || i == 3 || i == 4) continue;  // f_c, v_ε: friction off
      const double h = 1e-6 * std::max(1.0, std::abs(values[i]));
      Plant1DofConfig cp = c, cm = c;
      cp.parameters[i].value += h;
      cm.parameters[i].value -= h;
      std::vector<double> rp, rm;
      Plant1DofResiduals({rec}, cp, &rp, nullptr);
      Plant1DofResiduals({rec}, cm, &rm, nullptr);
      double scale = 0.0, err = 0.0;
      for (std::size_t k = 0; k < r0.size(); ++k) {
        const double fd = (rp[k] - rm[k]) / (2 * h);
        scale = std::max(scale, std::abs(jac(k, col)));
        err = std::max(err, std::abs(fd - jac(k, col)));
      }
      EXPECT_LE(err, 1e-5 * scale) << InputInterpolationName(kind) << " " << c.parameters[i].name;
      ++col;
    }
    EXPECT_EQ(col, jac.cols());
  }
}

TEST(IdentInputInterpolation, SimulationNeedsNoOutputAndTakesAZeroInput) {
  // The free response of the linear 1-DOF model (friction and Bouc–Wen off) from x0, ẋ0:
  // x(t) = e^(−ζωt)·(x0·cos ω_d t + (ẋ0 + ζω x0)/ω_d·sin ω_d t).
  PlantRecord r;
  const int n = 2001;
  for (int k = 0; k < n; ++k) r.time_s.push_back(k * 1e-3);
  r.command_V.assign(n, 0.0);
  r.command_interpolation = InputInterpolation::kBandlimited;
  Plant1DofConfig c;
  c.terms.friction = false;
  c.terms.bouc_wen = false;
  c.substeps = 4;
  std::vector<double> v;
  for (const auto& p : c.parameters) v.push_back(p.value);
  const double m = 3.0, k = 4e4, d = 15.0;
  v[0] = m, v[1] = k, v[2] = d;
  PlantInitialState init;
  init.x0_m = 1e-3;
  init.v0_m_per_s = 0.05;
  const auto pred = SimulatePlant1Dof(r, c, v, init);
  const double w = std::sqrt(k / m), z = d / (2 * std::sqrt(k * m)), wd = w * std::sqrt(1 - z * z);
  double err = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = r.time_s[i];
    const double x = std::exp(-z * w * t) *
                     (1e-3 * std::cos(wd * t) + (0.05 + z * w * 1e-3) / wd * std::sin(wd * t));
    err = std::max(err, std::abs(pred.deformation_m[i] - x));
  }
  EXPECT_LT(err, 1e-9);
}

}  // namespace
}  // namespace activeseat
