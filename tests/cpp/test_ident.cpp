// Identification tests (cpp/ident) following the Ceres NIST rule: a fit counts only if every
// parameter matches its true value (noise-free data: relative error <= 1e-4, i.e. 4 significant
// digits; noisy data: within 3 standard errors), from a near and a far start (the far start is
// the first of a 10-start multi-start, see FarOptions; the noisy plant fit's far start is the
// documented default parameter set with a single start). The data are made
// here by independent references: closed-form motions with the hysteresis state integrated by a
// fine RK4 along the analytic rate, and the 1-DOF plant integrated with 20 times smaller steps
// on the analytic platform acceleration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "ident/component_fit.hpp"
#include "ident/fit_to_params.hpp"
#include "ident/plant_fit.hpp"
#include "ident/smoothed_derivative.hpp"
#include "plant/scissor.hpp"

namespace activeseat {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// ---- reference data ---------------------------------------------------------------------------

struct TrueComponent {
  double f_c = 35.0, v_eps = 0.004, c_h = 380.0, alpha = 4500.0, beta = 180.0, gamma = -60.0;
};

// x(t) = 8 mm sin(2π·1 t) + 3 mm sin(2π·3.7 t + 0.4), or a ramp (monotone motion).
struct Motion {
  bool ramp = false;
  double scale = 1.0;
  double f1 = 1.0, f2 = 3.7;
  double x(double t) const {
    if (ramp) return 0.01 * t + 0.01 * t * t;
    return scale * (0.008 * std::sin(kTwoPi * f1 * t) + 0.003 * std::sin(kTwoPi * f2 * t + 0.4));
  }
  double v(double t) const {
    if (ramp) return 0.01 + 0.02 * t;
    return scale * (0.008 * kTwoPi * f1 * std::cos(kTwoPi * f1 * t) +
                    0.003 * kTwoPi * f2 * std::cos(kTwoPi * f2 * t + 0.4));
  }
};

double BwRate(double v, double z, double beta, double gamma) {
  return v - beta * std::abs(v) * z - gamma * v * std::abs(z);
}

ComponentRecord MakeComponent(const TrueComponent& p, const Motion& m, double rate_hz,
                              double duration_s, double noise_N = 0.0, unsigned seed = 1) {
  ComponentRecord r;
  r.name = "reference";
  const int n = static_cast<int>(duration_s * rate_hz) + 1;
  const double ts = 1.0 / rate_hz;
  const int sub = 50;
  const double h = ts / sub;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  double z = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = k * ts;
    const double v = m.v(t);
    r.time_s.push_back(t);
    r.deformation_m.push_back(m.x(t));
    r.deformation_rate_m_per_s.push_back(v);
    r.force_N.push_back(p.f_c * std::tanh(v / p.v_eps) + p.c_h * v + p.alpha * z +
                        noise_N * noise(rng));
    for (int s = 0; s < sub; ++s) {  // fine RK4 on the analytic rate
      const double t0 = t + s * h;
      const double k1 = BwRate(m.v(t0), z, p.beta, p.gamma);
      const double k2 = BwRate(m.v(t0 + h / 2), z + h / 2 * k1, p.beta, p.gamma);
      const double k3 = BwRate(m.v(t0 + h / 2), z + h / 2 * k2, p.beta, p.gamma);
      const double k4 = BwRate(m.v(t0 + h), z + h * k3, p.beta, p.gamma);
      z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  return r;
}

std::vector<double> TrueValues(const TrueComponent& p) {
  return {p.f_c, p.v_eps, p.c_h, p.alpha, 1.0, p.beta, p.gamma, 1.0, 0.0, 0.0};
}

ComponentFitConfig StartAt(const std::vector<double>& start) {
  ComponentFitConfig c;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (!c.parameters[i].fixed) c.parameters[i].value = start[i];
  return c;
}

std::vector<double> Near(const std::vector<double>& truth) {
  std::vector<double> s = truth;
  for (std::size_t i = 0; i < s.size(); ++i) s[i] *= (i % 2 ? 0.9 : 1.1);
  return s;
}

// The far start is the first of FitOptions::num_starts = 10 (the others drawn from the
// documented start ranges with the default seed): from a far start a single Levenberg–Marquardt
// run may end in a local minimum of these non-convex problems, and the multi-start is the
// method's answer to that.
FitOptions FarOptions() {
  FitOptions o;
  o.num_starts = 10;
  o.screening_iterations = 10;
  return o;
}

// Far: three times or a third of the truth; the γ start has the wrong sign.
std::vector<double> FarComponent() {
  return {100.0, 0.012, 1200.0, 1500.0, 1.0, 500.0, 150.0, 1.0, 0.0, 0.0};
}

std::string Describe(const FitResult& r) {
  std::string s = std::string(FitStatusName(r.status)) + ": " + r.message + "\n";
  for (std::size_t i = 0; i < r.names.size(); ++i)
    s += "  " + r.names[i] + " = " + std::to_string(r.values[i]) + " ± " +
         std::to_string(r.std_errors[i]) + "\n";
  return s + "  cost " + std::to_string(r.cost) + ", best start " + std::to_string(r.best_start);
}

void ExpectSignificantDigits(const FitResult& r, const std::vector<double>& truth, double rel) {
  ASSERT_EQ(r.status, FitStatus::kConverged) << Describe(r);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (r.fixed[i]) continue;
    EXPECT_LE(std::abs(r.values[i] - truth[i]), rel * std::abs(truth[i]))
        << r.names[i] << " = " << r.values[i] << ", true " << truth[i];
  }
}

void ExpectWithinStdErrors(const FitResult& r, const std::vector<double>& truth, double k) {
  ASSERT_EQ(r.status, FitStatus::kConverged) << Describe(r);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (r.fixed[i]) continue;
    ASSERT_TRUE(std::isfinite(r.std_errors[i]) && r.std_errors[i] > 0.0) << r.names[i];
    EXPECT_LE(std::abs(r.values[i] - truth[i]), k * r.std_errors[i])
        << r.names[i] << " = " << r.values[i] << " ± " << r.std_errors[i] << ", true " << truth[i];
  }
}

// ---- smoothing differentiator -------------------------------------------------------------------

TEST(SmoothedDerivative, ExactForQuadraticsAndMatchesSineBias) {
  std::vector<double> t, q, s;
  const double ts = 1e-3, w = kTwoPi * 5.0;
  for (int k = 0; k < 400; ++k) {
    t.push_back(k * ts);
    q.push_back(1.0 + 2.0 * t.back() - 3.0 * t.back() * t.back());
    s.push_back(std::sin(w * t.back()));
  }
  const auto dq = SmoothedDerivative(t, q, 7);
  for (int k = 1; k < 399; ++k) EXPECT_NEAR(dq[k], 2.0 - 6.0 * t[k], 1e-9) << k;
  // Interior bias on a sine: the window-averaged line slope is ω cos(ωt)·B with
  // B = Σ j sin(jωT)/(ωT Σ j²) (exact for the symmetric window), independent of this code.
  const int m = 10;
  double num = 0.0, den = 0.0;
  for (int j = 1; j <= m; ++j) {
    num += j * std::sin(j * w * ts);
    den += j * j;
  }
  const double gain = num / (w * ts * den);
  const auto ds = SmoothedDerivative(t, s, m);
  for (int k = m; k < 400 - m; ++k) EXPECT_NEAR(ds[k], w * std::cos(w * t[k]) * gain, 1e-9);
}

// ---- component fit
// --------------------------------------------------------------------------------

TEST(ComponentFit, NoiseFreeFourDigitsFromNearAndFarStarts) {
  const TrueComponent truth;
  const auto rec = MakeComponent(truth, Motion{}, 1000.0, 4.0);
  const auto tv = TrueValues(truth);
  for (bool far : {false, true}) {
    const FitResult r = FitComponent({rec}, {}, StartAt(far ? FarComponent() : Near(tv)),
                                     far ? FarOptions() : FitOptions{});
    ExpectSignificantDigits(r, tv, 1e-4);
    EXPECT_LT(r.fit_nrmse, 1e-5);
  }
}

TEST(ComponentFit, HardeningLoopWithNegativeGammaLargerThanBeta) {
  TrueComponent truth;
  truth.beta = 100.0;
  truth.gamma = -250.0;  // β + γ < 0: no saturation, hardening loops
  const auto rec = MakeComponent(truth, Motion{}, 1000.0, 4.0);
  const auto tv = TrueValues(truth);
  const FitResult r = FitComponent({rec}, {}, StartAt(Near(tv)), FitOptions{});
  ExpectSignificantDigits(r, tv, 1e-4);
}

TEST(ComponentFit, NoisyWithinThreeStandardErrorsFromNearAndFarStarts) {
  const TrueComponent truth;
  const auto tv = TrueValues(truth);
  const auto rec = MakeComponent(truth, Motion{}, 1000.0, 4.0, 2.0, 7);
  for (bool far : {false, true}) {
    const FitResult r = FitComponent({rec}, {}, StartAt(far ? FarComponent() : Near(tv)),
                                     far ? FarOptions() : FitOptions{});
    ExpectWithinStdErrors(r, tv, 3.0);
    // σ̂ estimates the injected noise (2 N) and the correlation matrix is a correlation matrix.
    EXPECT_NEAR(r.residual_std, 2.0, 0.1);
    const int nf = static_cast<int>(r.free_names.size());
    ASSERT_EQ(r.correlation.rows(), nf);
    for (int a = 0; a < nf; ++a) {
      EXPECT_NEAR(r.correlation(a, a), 1.0, 1e-12);
      for (int b = 0; b < nf; ++b) EXPECT_LE(std::abs(r.correlation(a, b)), 1.0 + 1e-12);
    }
  }
}

TEST(ComponentFit, RobustLossesStillRecoverTheTruthFromNoiseFreeData) {
  const TrueComponent truth;
  const auto tv = TrueValues(truth);
  const auto rec = MakeComponent(truth, Motion{}, 1000.0, 3.0);
  for (LossKind loss : {LossKind::kHuber, LossKind::kCauchy}) {
    FitOptions opt;
    opt.loss = loss;
    opt.loss_scale = 1.0;
    ExpectSignificantDigits(FitComponent({rec}, {}, StartAt(Near(tv)), opt), tv, 1e-4);
  }
}

TEST(ComponentFit, HuberResistsOutliersBetterThanLeastSquares) {
  // One-sided +300 N spikes on 2 % of the samples: least squares is pulled off the truth, the
  // Huber fit much less. Distances in units of the least-squares standard errors.
  const TrueComponent truth;
  const auto tv = TrueValues(truth);
  auto rec = MakeComponent(truth, Motion{}, 1000.0, 3.0, 1.0, 3);
  for (std::size_t k = 100; k < rec.force_N.size(); k += 53) rec.force_N[k] += 300.0;
  FitOptions hub;
  hub.loss = LossKind::kHuber;
  hub.loss_scale = 3.0;
  const FitResult a = FitComponent({rec}, {}, StartAt(Near(tv)), FitOptions{});
  const FitResult b = FitComponent({rec}, {}, StartAt(Near(tv)), hub);
  ASSERT_EQ(a.status, FitStatus::kConverged) << Describe(a);
  ASSERT_EQ(b.status, FitStatus::kConverged) << Describe(b);
  double d_ls = 0.0, d_hub = 0.0;
  for (std::size_t i = 0; i < tv.size(); ++i) {
    if (a.fixed[i]) continue;
    d_ls += std::pow((a.values[i] - tv[i]) / a.std_errors[i], 2);
    d_hub += std::pow((b.values[i] - tv[i]) / a.std_errors[i], 2);
  }
  EXPECT_LT(d_hub, 0.1 * d_ls) << Describe(a) << "\n" << Describe(b);
}

TEST(ComponentFit, FreeExponentAndStiffnessOffsetTerms) {
  // Data with n = 1 and an elastic term k0·x + f0: freeing n, k0 and f0 recovers them.
  const TrueComponent truth;
  auto rec = MakeComponent(truth, Motion{}, 1000.0, 4.0);
  for (std::size_t k = 0; k < rec.force_N.size(); ++k)
    rec.force_N[k] += 2000.0 * rec.deformation_m[k] + 5.0;
  auto tv = TrueValues(truth);
  tv[8] = 2000.0;
  tv[9] = 5.0;
  ComponentFitConfig c = StartAt(Near(tv));
  c.parameters[7].fixed = false;  // n
  c.parameters[7].value = 1.2;
  c.parameters[8].fixed = false;  // k0
  c.parameters[9].fixed = false;  // f0
  ExpectSignificantDigits(FitComponent({rec}, {}, c, FitOptions{}), tv, 1e-4);
}

TEST(ComponentFit, JacobianMatchesCentralDifferences) {
  const TrueComponent truth;
  const auto rec = MakeComponent(truth, Motion{}, 500.0, 2.0);
  ComponentFitConfig c = StartAt(Near(TrueValues(truth)));
  c.parameters[7].fixed = false;  // n free: the pow(|z|, n) path
  c.parameters[7].value = 1.3;
  c.parameters[8].fixed = false;
  c.parameters[9].fixed = false;
  std::vector<double> r0;
  Eigen::MatrixXd jac;
  ComponentResiduals({rec}, c, &r0, &jac);
  int col = 0;
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    if (c.parameters[i].fixed) continue;
    const double h = 1e-6 * c.parameters[i].scale;
    ComponentFitConfig cp = c, cm = c;
    cp.parameters[i].value += h;
    cm.parameters[i].value -= h;
    std::vector<double> rp, rm;
    ComponentResiduals({rec}, cp, &rp, nullptr);
    ComponentResiduals({rec}, cm, &rm, nullptr);
    double scale = 0.0, err = 0.0;
    for (std::size_t k = 0; k < r0.size(); ++k) {
      const double fd = (rp[k] - rm[k]) / (2 * h);
      scale = std::max(scale, std::abs(jac(k, col)));
      err = std::max(err, std::abs(fd - jac(k, col)));
    }
    EXPECT_LE(err, 1e-6 * scale) << c.parameters[i].name;
    ++col;
  }
  EXPECT_EQ(col, jac.cols());
}

TEST(ComponentFit, MonotoneMotionIsNotIdentifiable) {
  // Along a ramp (ẋ > 0, z > 0) only β + γ enters ż: β and γ cannot be separated.
  const TrueComponent truth;
  Motion ramp;
  ramp.ramp = true;
  const auto rec = MakeComponent(truth, ramp, 500.0, 1.0);
  const FitResult r = FitComponent({rec}, {}, StartAt(Near(TrueValues(truth))), FitOptions{});
  EXPECT_EQ(r.status, FitStatus::kNotIdentifiable) << r.message;
  const auto& u = r.unidentifiable;
  EXPECT_NE(std::find(u.begin(), u.end(), "beta_per_m"), u.end()) << r.message;
  EXPECT_NE(std::find(u.begin(), u.end(), "gamma_per_m"), u.end()) << r.message;
  EXPECT_TRUE(std::isnan(r.Value("beta_per_m")));
  EXPECT_TRUE(std::isnan(r.StdError("gamma_per_m")));
}

TEST(ComponentFit, ValidationOnADifferentExcitation) {
  const TrueComponent truth;
  const auto tv = TrueValues(truth);
  const auto fit = MakeComponent(truth, Motion{}, 1000.0, 3.0, 2.0, 11);
  Motion other;
  other.scale = 0.6;
  other.f1 = 0.7;
  other.f2 = 5.3;
  const auto val_clean = MakeComponent(truth, other, 1000.0, 3.0);
  auto val = MakeComponent(truth, other, 1000.0, 3.0, 2.0, 12);
  const FitResult r = FitComponent({fit}, {val}, StartAt(Near(tv)), FitOptions{});
  ASSERT_EQ(r.status, FitStatus::kConverged) << r.message;
  // The noise floor of the validation record (2 N over its force range) bounds its NRMSE.
  double lo = 1e300, hi = -1e300;
  for (double f : val.force_N) lo = std::min(lo, f), hi = std::max(hi, f);
  EXPECT_GT(r.validation_nrmse, 0.9 * 2.0 / (hi - lo));
  EXPECT_LT(r.validation_nrmse, 1.1 * 2.0 / (hi - lo));
  EXPECT_GT(r.validation_r2, 0.99);
  // Prediction against the noise-free reference of the validation motion.
  const auto pred = PredictComponent(val_clean, ComponentFitConfig{}, r.values);
  double err = 0.0;
  for (std::size_t k = 0; k < pred.force_N.size(); ++k)
    err = std::max(err, std::abs(pred.force_N[k] - val_clean.force_N[k]));
  EXPECT_LT(err, 1.5);
}

TEST(ComponentFit, MultiStartIsSeededAndReportsProgress) {
  const TrueComponent truth;
  const auto rec = MakeComponent(truth, Motion{}, 500.0, 2.0);
  FitOptions opt;
  opt.num_starts = 3;
  opt.seed = 42;
  std::vector<int> done;
  opt.progress = [&](int d, int total, double) {
    EXPECT_EQ(total, 3);
    done.push_back(d);
  };
  const FitResult a = FitComponent({rec}, {}, StartAt(FarComponent()), opt);
  EXPECT_EQ(done, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(a.num_starts, 3);
  opt.progress = nullptr;
  const FitResult b = FitComponent({rec}, {}, StartAt(FarComponent()), opt);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.best_start, b.best_start);
  ExpectSignificantDigits(a, TrueValues(truth), 1e-4);
}

// ---- bad input
// ---------------------------------------------------------------------------------------

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ComponentFit, BadInputRaisesConfigErrorNamingTheProblem) {
  const auto good = MakeComponent(TrueComponent{}, Motion{}, 500.0, 1.0);
  auto fit = [](const ComponentRecord& r) {
    return [r] { FitComponent({r}, {}, ComponentFitConfig{}, FitOptions{}); };
  };
  auto r = good;
  r.force_N[17] = NAN;
  EXPECT_NE(ErrorOf(fit(r)).find("fit[0].force_N[17]"), std::string::npos);
  r = good;
  r.deformation_m[3] = INFINITY;
  EXPECT_NE(ErrorOf(fit(r)).find("fit[0].deformation_m[3]"), std::string::npos);
  r = good;
  std::swap(r.time_s[5], r.time_s[6]);
  EXPECT_NE(ErrorOf(fit(r)).find("not sorted"), std::string::npos);
  r = good;
  r.time_s[6] = r.time_s[5];
  EXPECT_NE(ErrorOf(fit(r)).find("repeated time"), std::string::npos);
  r = good;
  r.time_s[6] += 0.3 * (r.time_s[7] - r.time_s[6]);
  EXPECT_NE(ErrorOf(fit(r)).find("uniform sampling"), std::string::npos);
  r = good;
  r.force_N.pop_back();
  EXPECT_NE(ErrorOf(fit(r)).find("lengths must match"), std::string::npos);
  r = good;
  r.deformation_rate_m_per_s.resize(10);
  EXPECT_NE(ErrorOf(fit(r)).find("deformation_rate_m_per_s"), std::string::npos);
  r = good;
  for (auto* v : {&r.time_s, &r.deformation_m, &r.deformation_rate_m_per_s, &r.force_N})
    v->resize(5);
  EXPECT_NE(ErrorOf(fit(r)).find("too short"), std::string::npos);
  r = good;
  for (auto* v : {&r.time_s, &r.deformation_m, &r.deformation_rate_m_per_s, &r.force_N})
    v->resize(12);
  EXPECT_NE(ErrorOf(fit(r)).find("too short"), std::string::npos);  // 12 <= 2·6 free
  r = good;
  r.deformation_m.assign(r.time_s.size(), 0.01);
  EXPECT_NE(ErrorOf(fit(r)).find("constant"), std::string::npos);
  r = good;
  r.force_N.assign(r.time_s.size(), 3.0);
  EXPECT_NE(ErrorOf(fit(r)).find("fit[0].force_N: constant input"), std::string::npos);
  // Invalid parameters and options.
  ComponentFitConfig c;
  c.parameters[2].value = -1.0;
  EXPECT_NE(ErrorOf([&] {
              FitComponent({good}, {}, c, FitOptions{});
            }).find("config.parameters.c_h_N_s_per_m.value"),
            std::string::npos);
  FitOptions o;
  o.num_starts = 0;
  EXPECT_NE(ErrorOf([&] {
              FitComponent({good}, {}, ComponentFitConfig{}, o);
            }).find("options.num_starts"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { FitComponent({}, {}, ComponentFitConfig{}, FitOptions{}); }).find("fit"),
            std::string::npos);
  r = good;
  r.time_s[2] = NAN;
  EXPECT_NE(ErrorOf([&] {
              FitComponent({good}, {r}, ComponentFitConfig{}, FitOptions{});
            }).find("validation[0].time_s[2]"),
            std::string::npos);
}

// ---- 1-DOF plant fit
// --------------------------------------------------------------------------------

struct TruePlant {
  double m = 72.0, k = 5200.0, c = 380.0, f_c = 30.0, v_eps = 0.005, alpha = 3000.0, beta = 180.0,
         gamma = -60.0, k_u = 41.0;
};

struct PlantInput {
  double scale = 1.0;
  bool command = true, platform = true;
  double a(double t) const {
    if (!platform) return 0.0;
    return scale * (1.0 * std::sin(kTwoPi * 1.3 * t) + 0.7 * std::sin(kTwoPi * 2.9 * t + 1.0) +
                    0.5 * std::sin(kTwoPi * 6.1 * t + 2.0));
  }
  double u(double t) const {
    if (!command) return 0.0;
    return scale * (2.0 * std::sin(kTwoPi * 1.9 * t + 0.3) + 1.5 * std::sin(kTwoPi * 4.3 * t));
  }
};

PlantRecord MakePlant(const TruePlant& p, const PlantInput& in, double rate_hz, double duration_s,
                      double noise_m = 0.0, unsigned seed = 1) {
  PlantRecord r;
  r.name = "reference";
  const int n = static_cast<int>(duration_s * rate_hz) + 1;
  const double ts = 1.0 / rate_hz;
  const int sub = 40;
  const double h = ts / sub;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  double s[3] = {0.0, 0.0, 0.0};  // x, v, z
  auto rhs = [&](const double* y, double u, double a, double* d) {
    d[0] = y[1];
    d[1] =
        (p.k_u * u - p.k * y[0] - p.c * y[1] - p.f_c * std::tanh(y[1] / p.v_eps) - p.alpha * y[2]) /
            p.m -
        a;
    d[2] = BwRate(y[1], y[2], p.beta, p.gamma);
  };
  for (int k = 0; k < n; ++k) {
    const double t = k * ts;
    r.time_s.push_back(t);
    if (in.platform) r.platform_acceleration_m_per_s2.push_back(in.a(t));
    const double u = in.u(t);
    if (in.command) r.command_V.push_back(u);
    r.deformation_m.push_back(s[0] + noise_m * noise(rng));
    for (int j = 0; j < sub; ++j) {
      const double t0 = t + j * h;
      double k1[3], k2[3], k3[3], k4[3], y[3];
      rhs(s, u, in.a(t0), k1);
      for (int i = 0; i < 3; ++i) y[i] = s[i] + h / 2 * k1[i];
      rhs(y, u, in.a(t0 + h / 2), k2);
      for (int i = 0; i < 3; ++i) y[i] = s[i] + h / 2 * k2[i];
      rhs(y, u, in.a(t0 + h / 2), k3);
      for (int i = 0; i < 3; ++i) y[i] = s[i] + h * k3[i];
      rhs(y, u, in.a(t0 + h), k4);
      for (int i = 0; i < 3; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }
  return r;
}

std::vector<double> TrueValues(const TruePlant& p) {
  return {p.m, p.k, p.c, p.f_c, p.v_eps, p.alpha, 1.0, p.beta, p.gamma, 1.0, p.k_u};
}

Plant1DofConfig PlantStartAt(const std::vector<double>& start) {
  // m (fixed by default: the weighed mass) and v_eps at their true values.
  Plant1DofConfig c;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (!c.parameters[i].fixed) c.parameters[i].value = start[i];
  c.parameters[0].value = TruePlant{}.m;
  c.parameters[4].value = TruePlant{}.v_eps;
  return c;
}

std::vector<double> FarPlant() {
  return {200.0, 15000.0, 1200.0, 90.0, 0.005, 1000.0, 1.0, 500.0, 150.0, 1.0, 120.0};
}

TEST(Plant1DofFit, NoiseFreeFourDigitsFromNearAndFarStartsOverTwoExperiments) {
  const TruePlant truth;
  PlantInput small, large;
  small.scale = 0.5;
  const std::vector<PlantRecord> recs = {MakePlant(truth, small, 500.0, 4.0),
                                         MakePlant(truth, large, 500.0, 4.0)};
  const auto tv = TrueValues(truth);
  for (bool far : {false, true}) {
    const FitResult r = FitPlant1Dof(recs, {}, PlantStartAt(far ? FarPlant() : Near(tv)),
                                     far ? FarOptions() : FitOptions{});
    ExpectSignificantDigits(r, tv, 1e-4);
  }
}

TEST(Plant1DofFit, NoisyWithinThreeStandardErrorsAndValidation) {
  const TruePlant truth;
  PlantInput small, other;
  small.scale = 0.6;
  const auto tv = TrueValues(truth);
  const std::vector<PlantRecord> recs = {MakePlant(truth, small, 500.0, 4.0, 20e-6, 3),
                                         MakePlant(truth, PlantInput{}, 500.0, 4.0, 20e-6, 4)};
  other.scale = 0.8;
  other.command = false;  // validation: platform motion only
  const auto val = MakePlant(truth, other, 500.0, 4.0, 20e-6, 5);
  // Near start, and the documented defaults as a moderately far start (f_c and α 33 % off,
  // γ of the wrong sign), one start each.
  Plant1DofConfig defaults;
  defaults.parameters[0].value = truth.m;
  for (const Plant1DofConfig& config : {PlantStartAt(Near(tv)), defaults}) {
    const FitResult r = FitPlant1Dof(recs, {val}, config, FitOptions{});
    ExpectWithinStdErrors(r, tv, 3.0);
    EXPECT_NEAR(r.residual_std, 20e-6, 2e-6);
    EXPECT_TRUE(std::isfinite(r.validation_nrmse));
    EXPECT_GT(r.validation_r2, 0.99);
  }
}

TEST(Plant1DofFit, TermsOffAndTheForceScaleAmbiguity) {
  // Linear plant data (no friction, no Bouc–Wen): the linear structure recovers k, c, k_u with
  // m fixed at the weighed mass.
  TruePlant lin;
  lin.f_c = 0.0;
  lin.alpha = 0.0;
  const auto rec = MakePlant(lin, PlantInput{}, 500.0, 5.0);
  Plant1DofConfig c;
  c.parameters[0].value = lin.m;
  c.terms.friction = false;
  c.terms.bouc_wen = false;
  c.estimate_initial_deformation = false;  // noise-free data start exactly at rest
  const FitResult r = FitPlant1Dof({rec}, {}, c, FitOptions{});
  ASSERT_EQ(r.status, FitStatus::kConverged) << r.message;
  EXPECT_NEAR(r.Value("k_N_per_m"), lin.k, 1e-4 * lin.k);
  EXPECT_NEAR(r.Value("c_N_s_per_m"), lin.c, 1e-4 * lin.c);
  EXPECT_NEAR(r.Value("k_u_N_per_V"), lin.k_u, 1e-4 * lin.k_u);
  EXPECT_EQ(r.free_names.size(), 3u);
  EXPECT_EQ(r.Value("f_c_N"), 0.0);
  EXPECT_EQ(r.Value("alpha_N_per_m"), 0.0);
  // m, k, c and k_u scale together: with m free too the fit is not identifiable…
  c.parameters[0].fixed = false;
  c.parameters[0].value = 60.0;
  const FitResult amb = FitPlant1Dof({rec}, {}, c, FitOptions{});
  EXPECT_EQ(amb.status, FitStatus::kNotIdentifiable) << amb.message;
  EXPECT_EQ(amb.unidentifiable.size(), 4u) << amb.message;
  // …and with k_u known instead, m is identified.
  c.parameters[10].value = lin.k_u;
  c.parameters[10].fixed = true;
  const FitResult fixed = FitPlant1Dof({rec}, {}, c, FitOptions{});
  ASSERT_EQ(fixed.status, FitStatus::kConverged) << fixed.message;
  EXPECT_NEAR(fixed.Value("m_kg"), lin.m, 1e-4 * lin.m);
}

TEST(Plant1DofFit, JacobianMatchesCentralDifferences) {
  const TruePlant truth;
  const auto rec = MakePlant(truth, PlantInput{}, 500.0, 2.0);
  Plant1DofConfig c = PlantStartAt(Near(TrueValues(truth)));
  c.parameters[4].fixed = false;  // v_eps free too
  std::vector<double> r0;
  Eigen::MatrixXd jac;
  Plant1DofResiduals({rec}, c, &r0, &jac);
  int col = 0;
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    if (c.parameters[i].fixed) continue;
    const double h = 1e-6 * c.parameters[i].scale;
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
    EXPECT_LE(err, 1e-6 * scale) << c.parameters[i].name;
    ++col;
  }
  EXPECT_EQ(col, jac.cols());
}

TEST(Plant1DofFit, BadInputRaisesConfigErrorNamingTheProblem) {
  const auto good = MakePlant(TruePlant{}, PlantInput{}, 500.0, 1.0);
  auto fit = [](const PlantRecord& r) {
    return [r] { FitPlant1Dof({r}, {}, Plant1DofConfig{}, FitOptions{}); };
  };
  auto r = good;
  r.command_V[4] = NAN;
  EXPECT_NE(ErrorOf(fit(r)).find("fit[0].command_V[4]"), std::string::npos);
  r = good;
  r.platform_acceleration_m_per_s2.pop_back();
  EXPECT_NE(ErrorOf(fit(r)).find("lengths must match"), std::string::npos);
  r = good;
  r.command_V.assign(r.time_s.size(), 1.0);
  EXPECT_NE(ErrorOf(fit(r)).find("fit[0].command_V: constant input"), std::string::npos);
  r = good;
  r.command_V.clear();
  r.platform_acceleration_m_per_s2.clear();
  EXPECT_NE(ErrorOf(fit(r)).find("no input"), std::string::npos);
  r = good;
  r.time_s[3] = r.time_s[2];
  EXPECT_NE(ErrorOf(fit(r)).find("repeated time"), std::string::npos);
  r = good;
  r.deformation_m.assign(r.time_s.size(), 0.0);
  EXPECT_NE(ErrorOf(fit(r)).find("fit[0].deformation_m: constant input"), std::string::npos);
}

// ---- 2-DOF plant fit
// ------------------------------------------------------------------------------

struct TruePlant2 {
  double m_s = 14.0, m_d = 66.0, k_d = 42000.0, c_d = 700.0, k = 5200.0, c = 380.0, f_c = 30.0,
         v_eps = 0.005, alpha = 3000.0, beta = 180.0, gamma = -60.0, k_u = 41.0;
};

std::vector<double> TrueValues(const TruePlant2& p) {
  return {p.m_s,   p.m_d,   p.k_d, p.c_d,  p.k,     p.c, p.f_c,
          p.v_eps, p.alpha, 1.0,   p.beta, p.gamma, 1.0, p.k_u};
}

PlantRecord MakePlant2(const TruePlant2& p, const PlantInput& in, double rate_hz, double duration_s,
                       double noise_m = 0.0, unsigned seed = 1) {
  PlantRecord r;
  const int n = static_cast<int>(duration_s * rate_hz) + 1;
  const double ts = 1.0 / rate_hz;
  const int sub = 40;
  const double h = ts / sub;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  double s[5] = {0.0, 0.0, 0.0, 0.0, 0.0};  // x, ẋ, y, ẏ, z
  auto rhs = [&](const double* y, double u, double a, double* d) {
    const double cushion = p.k_d * y[2] + p.c_d * y[3];
    const double f = cushion + p.k_u * u - p.k * y[0] - p.c * y[1] -
                     p.f_c * std::tanh(y[1] / p.v_eps) - p.alpha * y[4];
    const double seat_abs = f / p.m_s;  // ẍ_s
    d[0] = y[1];
    d[1] = seat_abs - a;
    d[2] = y[3];
    d[3] = -cushion / p.m_d - seat_abs;
    d[4] = BwRate(y[1], y[4], p.beta, p.gamma);
  };
  for (int k = 0; k < n; ++k) {
    const double t = k * ts;
    r.time_s.push_back(t);
    r.platform_acceleration_m_per_s2.push_back(in.a(t));
    const double u = in.u(t);
    r.command_V.push_back(u);
    r.deformation_m.push_back(s[0] + noise_m * noise(rng));
    for (int j = 0; j < sub; ++j) {
      const double t0 = t + j * h;
      double k1[5], k2[5], k3[5], k4[5], y[5];
      rhs(s, u, in.a(t0), k1);
      for (int i = 0; i < 5; ++i) y[i] = s[i] + h / 2 * k1[i];
      rhs(y, u, in.a(t0 + h / 2), k2);
      for (int i = 0; i < 5; ++i) y[i] = s[i] + h / 2 * k2[i];
      rhs(y, u, in.a(t0 + h / 2), k3);
      for (int i = 0; i < 5; ++i) y[i] = s[i] + h * k3[i];
      rhs(y, u, in.a(t0 + h), k4);
      for (int i = 0; i < 5; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }
  return r;
}

Plant2DofConfig Plant2StartAt(const std::vector<double>& start) {
  Plant2DofConfig c;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (!c.parameters[i].fixed) c.parameters[i].value = start[i];
  c.parameters[1].value = TruePlant2{}.m_d;  // the weighed driver mass
  return c;
}

TEST(Plant2DofFit, NoiseFreeFourDigitsAndNoisyWithinThreeStandardErrors) {
  const TruePlant2 truth;
  PlantInput small;
  small.scale = 0.5;
  const auto tv = TrueValues(truth);
  const std::vector<PlantRecord> clean = {MakePlant2(truth, small, 500.0, 4.0),
                                          MakePlant2(truth, PlantInput{}, 500.0, 4.0)};
  ExpectSignificantDigits(FitPlant2Dof(clean, {}, Plant2StartAt(Near(tv)), FitOptions{}), tv, 1e-4);
  const std::vector<PlantRecord> noisy = {MakePlant2(truth, small, 500.0, 4.0, 20e-6, 8),
                                          MakePlant2(truth, PlantInput{}, 500.0, 4.0, 20e-6, 9)};
  Plant2DofConfig defaults;
  defaults.parameters[1].value = truth.m_d;
  for (const Plant2DofConfig& config : {Plant2StartAt(Near(tv)), defaults}) {
    const FitResult r = FitPlant2Dof(noisy, {}, config, FitOptions{});
    ExpectWithinStdErrors(r, tv, 3.0);
    EXPECT_EQ(r.model, "plant_2dof");
  }
}

TEST(Plant2DofFit, JacobianMatchesCentralDifferences) {
  const TruePlant2 truth;
  const auto rec = MakePlant2(truth, PlantInput{}, 500.0, 2.0);
  Plant2DofConfig c = Plant2StartAt(Near(TrueValues(truth)));
  std::vector<double> r0;
  Eigen::MatrixXd jac;
  Plant2DofResiduals({rec}, c, &r0, &jac);
  int col = 0;
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    if (c.parameters[i].fixed) continue;
    const double h = 1e-6 * c.parameters[i].scale;
    Plant2DofConfig cp = c, cm = c;
    cp.parameters[i].value += h;
    cm.parameters[i].value -= h;
    std::vector<double> rp, rm;
    Plant2DofResiduals({rec}, cp, &rp, nullptr);
    Plant2DofResiduals({rec}, cm, &rm, nullptr);
    double scale = 0.0, err = 0.0;
    for (std::size_t k = 0; k < r0.size(); ++k) {
      const double fd = (rp[k] - rm[k]) / (2 * h);
      scale = std::max(scale, std::abs(jac(k, col)));
      err = std::max(err, std::abs(fd - jac(k, col)));
    }
    EXPECT_LE(err, 1e-6 * scale) << c.parameters[i].name;
    ++col;
  }
  EXPECT_EQ(col, jac.cols());
}

TEST(Plant2DofFit, StiffDriverApproachesTheOneDofModel) {
  // With a very stiff, damped cushion the 2-DOF response tends to the 1-DOF one with
  // m = m_s + m_d (an independent structural check of the second model).
  TruePlant2 p2;
  p2.k_d = 2e6;  // cushion mode ≈ 66 Hz, y ≈ m_d·ẍ/k_d ≈ 1 % of x
  p2.c_d = 8000.0;
  TruePlant p1;
  p1.m = p2.m_s + p2.m_d;
  const auto rec = MakePlant(p1, PlantInput{}, 500.0, 3.0);
  const auto pred2 = SimulatePlant2Dof(rec, Plant2DofConfig{}, TrueValues(p2));
  const auto pred1 = SimulatePlant1Dof(rec, Plant1DofConfig{}, TrueValues(p1));
  double err = 0.0, mag = 0.0;
  for (std::size_t k = 0; k < rec.time_s.size(); ++k) {
    err = std::max(err, std::abs(pred2.deformation_m[k] - pred1.deformation_m[k]));
    mag = std::max(mag, std::abs(pred1.deformation_m[k]));
  }
  EXPECT_LT(err, 0.02 * mag);
  EXPECT_GT(err, 1e-5 * mag);  // but not identical: the cushion still moves
  EXPECT_GT(mag, 1e-3);
}

// ---- write-back
// ----------------------------------------------------------------------------------

TEST(FitToParams, PlantFitLandsInTheParamsFieldsAndGainRoundTrips) {
  FitResult r;
  r.status = FitStatus::kConverged;
  r.model = "plant_1dof";
  const auto defaults = DefaultPlant1DofParameters();
  for (const auto& p : defaults) r.names.push_back(p.name);
  r.values = {90.0, 5200.0, 380.0, 30.0, 0.004, 3000.0, 1.0, 180.0, -60.0, 1.0, 45.0};
  const PlantParams base;
  const PlantParams p = ApplyFitToPlantParams(r, base, "identified");
  EXPECT_EQ(p.name, "identified");
  EXPECT_DOUBLE_EQ(p.driver_seat.m_d_kg + p.driver_seat.m_s_kg, 90.0);
  EXPECT_TRUE(p.driver_seat.rigid_driver);
  EXPECT_DOUBLE_EQ(p.suspension.k_s_N_per_m, 5200.0);
  EXPECT_DOUBLE_EQ(p.bouc_wen.c_h_N_s_per_m, 380.0);
  EXPECT_DOUBLE_EQ(p.bouc_wen.gamma_per_m, -60.0);
  EXPECT_DOUBLE_EQ(p.friction.v_eps_m_per_s, 0.004);
  // The scissor class (eq. 39) gives back the identified gain at h0.
  EXPECT_NEAR(Scissor(p.scissor).ForceGain(p.scissor.h0_m), 45.0, 1e-12);
  r.values[0] = 10.0;  // below m_s
  EXPECT_NE(ErrorOf([&] { ApplyFitToPlantParams(r, base); }).find("result.m_kg"),
            std::string::npos);
  r.status = FitStatus::kNotIdentifiable;
  EXPECT_NE(ErrorOf([&] { ApplyFitToPlantParams(r, base); }).find("result.status"),
            std::string::npos);
}

}  // namespace
}  // namespace activeseat
