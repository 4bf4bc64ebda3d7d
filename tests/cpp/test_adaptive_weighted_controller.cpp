// AdaptiveWeightedController and BandLimitedDifferentiator against analytic references: the exact
// step and ramp responses of the continuous first-order filters (9), the closed form of ρ(x)
// (math.md §2.3), the steady-state sine response of the Tustin differentiator, and the limits,
// enable ramp and fault handling stated in the header. No expected number comes from the code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "allocation_counter.hpp"
#include "common/config_error.hpp"
#include "controller_files/controller_file.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "runtime/rate_filter.hpp"
#include "synthesis/design_spec.hpp"

namespace activeseat {
namespace {

using test_support::AllocationCounter;

constexpr double kTs = 0.002;

SensorSignals Sensors(double t, double x, double a_driver = 0.0, double a_seat = 0.0,
                      double x_b = 0.0) {
  SensorSignals s;
  s.time_s = t;
  s.sample_time_s = kTs;
  s.platform_displacement_m = x_b;
  s.seat_displacement_m = x_b + x;
  s.driver_acceleration_m_per_s2 = a_driver;
  s.seat_acceleration_m_per_s2 = a_seat;
  return s;
}

// A config whose command is a chosen state: u = K·[x, ẋ, x3, x4] with a wide u_max.
AdaptiveWeightedConfig Probe(std::array<double, 4> K) {
  AdaptiveWeightedConfig c;
  c.K = K;
  c.u_max_V = 1e9;
  return c;
}

TEST(AdaptiveWeighted, StepDoesNotAllocate) {
  AdaptiveWeightedConfig ca;
  ca.K = {52.07, -23.94, -0.8065, 0.0047};
  ca.slew_rate_V_per_s = 2000.0;
  AdaptiveWeightedConfig cb = ca;
  cb.filter_variant = FilterVariant::kB;
  cb.rho_form = RhoForm::kRational;
  cb.adaptive_rho = false;
  cb.start_enabled = false;
  AdaptiveWeightedController a(ca), b(cb);
  double sum = 0.0;
  AllocationCounter counter;
  for (int k = 0; k < 20000; ++k) {
    SensorSignals s = Sensors(k * kTs, 0.03 * std::sin(0.01 * k), std::cos(0.02 * k),
                              std::sin(0.03 * k), 0.01 * std::sin(0.005 * k));
    if (k % 997 == 0) s.driver_acceleration_m_per_s2 = NAN;  // fault path too
    if (k == 5000) b.SetEnabled(true);
    if (k == 15000) a.SetEnabled(false);
    sum += a.Step(s).command_V + b.Step(s).command_V;
    sum += a.signals().x3_m_per_s2 + b.signals().rho;
  }
  a.Reset();
  b.Reset();
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// ---- Filter discretisation ---------------------------------------------------------------------

TEST(AdaptiveWeighted, X3StepResponseIsExactForEveryRho) {
  // ẋ3 = −k2ρω_c x3 + k1ρω_c a with a = A·1(t > 0): x3(t) = (k1/k2)·A·(1 − e^{−k2ρω_c t}).
  // The ZOH discretisation is exact at the samples; ρ·ω_c·T from 0.02 to 12 (Euler: unstable > 2).
  for (double rho : {0.1, 0.37, 1.0}) {
    for (double wc : {2.0 * M_PI * 8.0, 2.0 * M_PI * 1000.0}) {
      AdaptiveWeightedConfig c = Probe({0, 0, 1, 0});
      c.k1 = 2.5;
      c.k2 = 0.7;
      c.omega_c_rad_per_s = wc;
      c.adaptive_rho = false;
      c.fixed_rho = rho;
      AdaptiveWeightedController ctrl(c);
      const double A = 1.7;
      ctrl.Step(Sensors(0.0, 0.0, 0.0));  // primes at rest
      for (int k = 1; k <= 2000; ++k) {
        const double t = k * kTs;
        const double u = ctrl.Step(Sensors(t, 0.0, A)).command_V;
        const double ref = (2.5 / 0.7) * A * (1.0 - std::exp(-0.7 * rho * wc * t));
        ASSERT_NEAR(u, ref, 1e-13 * (2.5 / 0.7) * A * k) << "rho " << rho << " k " << k;
        ASSERT_EQ(u, ctrl.signals().x3_m_per_s2);
      }
    }
  }
}

TEST(AdaptiveWeighted, X3StepResponseVariantBScalesTheInput) {
  // Variant B: ẋ3 = −k2ω_c x3 + k1ω_c·ρ·a: pole fixed, input ρ·a.
  AdaptiveWeightedConfig c = Probe({0, 0, 1, 0});
  c.filter_variant = FilterVariant::kB;
  c.k1 = 1.3;
  c.k2 = 2.0;
  c.adaptive_rho = false;
  c.fixed_rho = 0.25;
  AdaptiveWeightedController ctrl(c);
  const double wc = c.omega_c_rad_per_s, A = -0.9;
  ctrl.Step(Sensors(0.0, 0.0, 0.0));
  for (int k = 1; k <= 500; ++k) {
    const double t = k * kTs;
    const double ref = (1.3 / 2.0) * 0.25 * A * (1.0 - std::exp(-2.0 * wc * t));
    ASSERT_NEAR(ctrl.Step(Sensors(t, 0.0, A)).command_V, ref, 1e-14 * k);
  }
}

TEST(AdaptiveWeighted, AdaptiveRhoSetsThePoleFromTheDeformation) {
  // A deformation step X and an acceleration step A at t = 0+: ρ = ρ(X) from then on, so
  // x3(t) = (k1/k2)·A·(1 − e^{−k2 ρ(X) ω_c t}) and x4(t) = (k3/k4)·X·(1 − e^{−k4 ω_c t}).
  AdaptiveWeightedConfig c = Probe({0, 0, 0, 0});
  c.k3 = 4.0;
  c.k4 = 0.5;
  AdaptiveWeightedController ctrl(c);
  const double X = 0.013, A = 2.0, wc = c.omega_c_rad_per_s;
  const double rho = 0.10 + 0.90 * std::exp(-(X / 0.02) * (X / 0.02));  // closed form, §2.3
  ctrl.Step(Sensors(0.0, 0.0, 0.0));
  for (int k = 1; k <= 400; ++k) {
    const double t = k * kTs;
    ctrl.Step(Sensors(t, X, A));
    const AdaptiveWeightedSignals& s = ctrl.signals();
    ASSERT_NEAR(s.rho, rho, 1e-15);
    ASSERT_NEAR(s.x3_m_per_s2, A * (1.0 - std::exp(-rho * wc * t)), 1e-14 * k);
    ASSERT_NEAR(s.x4_m, 8.0 * X * (1.0 - std::exp(-0.5 * wc * t)), 1e-15 * k);
  }
}

TEST(AdaptiveWeighted, RampResponseIsTheExactResponseToTheHeldInput) {
  // Input a_k = r·t_k, held over (t_{k−1}, t_k] (newest-sample hold). Solving
  // ẏ = p(c·a − y) interval by interval and summing the geometric series gives, with q = e^{−pT},
  //   y_k = c·r·(t_k − T·q/(1 − q)·(1 − q^k)).
  // Against the continuous ramp response y(t) = c·r·(t − (1 − e^{−pt})/p) it leads by
  // 1/p − T/(e^{pT} − 1) = T/2 − pT²/12 + O(p³T⁴) in steady state: the documented T/2 lead.
  const double r = 3.0;
  for (double rho : {0.1, 1.0}) {
    AdaptiveWeightedConfig c = Probe({0, 0, 1, 0});
    c.adaptive_rho = false;
    c.fixed_rho = rho;
    c.k1 = 1.5;
    AdaptiveWeightedController ctrl(c);
    const double p = rho * c.omega_c_rad_per_s, q = std::exp(-p * kTs), cg = 1.5;
    for (int k = 0; k <= 3000; ++k) {
      const double t = k * kTs;
      const double y = ctrl.Step(Sensors(t, 0.0, r * t)).command_V;
      const double ref = cg * r * (t - kTs * q / (1.0 - q) * (1.0 - std::pow(q, k)));
      ASSERT_NEAR(y, ref, 1e-12 * cg * r * (1.0 + t)) << "k " << k;
    }
    const double t = 3000 * kTs;  // steady state: transient e^{−pt} < 1e-10
    const double y_c = cg * r * (t - (1.0 - std::exp(-p * t)) / p);
    const double lead = (ctrl.signals().x3_m_per_s2 - y_c) / (cg * r);
    EXPECT_NEAR(lead, kTs / 2.0, p * kTs * kTs / 12.0 * 1.01 + 1e-12) << "rho " << rho;
  }
}

// ---- ρ(x)
// ----------------------------------------------------------------------------------------

TEST(AdaptiveWeighted, RhoMatchesTheClosedForms) {
  for (RhoForm form : {RhoForm::kGaussian, RhoForm::kRational}) {
    AdaptiveWeightedConfig c = Probe({0, 0, 0, 0});
    c.rho_form = form;
    c.a_rho = 0.15;
    c.b_rho_m = 0.025;
    AdaptiveWeightedController ctrl(c);
    for (double x_nominal : {0.0, 0.001, -0.01, 0.025, -0.025, 0.04, 0.2}) {
      const SensorSignals s = Sensors(0.0, x_nominal, 0.0, 0.0, 0.3);
      const double x = s.seat_displacement_m - s.platform_displacement_m;  // x = x_s − x_b
      const double z = x / 0.025;
      const double ref = form == RhoForm::kGaussian
                             ? 0.15 + 0.85 * std::exp(-z * z)
                             : (0.025 * 0.025 + 0.15 * x * x) / (0.025 * 0.025 + x * x);
      const ControlOutput out = ctrl.Step(s);
      EXPECT_NEAR(out.rho, ref, 1e-15) << "x " << x;
      EXPECT_EQ(out.rho, ctrl.signals().rho);
      EXPECT_GE(out.rho, 0.15);  // > a_ρ in exact arithmetic; = in double at x = 0.2
      EXPECT_LE(out.rho, 1.0);
    }
  }
  // At x = b_ρ: Gaussian a + (1 − a)/e, rational (1 + a)/2.
  AdaptiveWeightedConfig c = Probe({0, 0, 0, 0});
  AdaptiveWeightedController g(c);
  EXPECT_NEAR(g.Step(Sensors(0.0, 0.02)).rho, 0.1 + 0.9 / M_E, 1e-15);
  c.rho_form = RhoForm::kRational;
  AdaptiveWeightedController rat(c);
  EXPECT_NEAR(rat.Step(Sensors(0.0, 0.02)).rho, 0.55, 1e-15);
  // The fixed-weight baseline reports its constant.
  c.adaptive_rho = false;
  AdaptiveWeightedController fixed(c);
  EXPECT_EQ(fixed.Step(Sensors(0.0, 0.03)).rho, 1.0);
  EXPECT_EQ(fixed.name(), "fixed_weight");
  EXPECT_EQ(g.name(), "adaptive_weighted");
}

// ---- Limits
// ----------------------------------------------------------------------------------------

TEST(AdaptiveWeighted, SaturationClipsAndFlags) {
  AdaptiveWeightedConfig c;
  c.K = {100.0, 0.0, 0.0, 0.0};
  c.u_max_V = 9.0;
  AdaptiveWeightedController ctrl(c);
  ControlOutput out = ctrl.Step(Sensors(0.0, 0.05));  // K·x = 5 V
  EXPECT_DOUBLE_EQ(out.command_V, 5.0);
  EXPECT_EQ(out.status, ControlStatus::kOk);
  out = ctrl.Step(Sensors(kTs, 0.2));  // 20 V
  EXPECT_EQ(out.command_V, 9.0);
  EXPECT_EQ(out.status, ControlStatus::kSaturated);
  EXPECT_TRUE(ctrl.signals().saturated);
  EXPECT_DOUBLE_EQ(ctrl.signals().command_unsaturated_V, 20.0);
  out = ctrl.Step(Sensors(2 * kTs, -0.3));  // −30 V
  EXPECT_EQ(out.command_V, -9.0);
  EXPECT_EQ(out.status, ControlStatus::kSaturated);
}

TEST(AdaptiveWeighted, SlewLimitBoundsTheCommandRate) {
  AdaptiveWeightedConfig c;
  c.K = {100.0, 0.0, 0.0, 0.0};
  c.u_max_V = 9.0;
  c.slew_rate_V_per_s = 100.0;  // 0.2 V per sample
  AdaptiveWeightedController ctrl(c);
  ctrl.Step(Sensors(0.0, 0.0));
  // A 4.9 V step of the law: 0.2 V per sample for 24 samples, then on target.
  for (int k = 1; k <= 30; ++k) {
    const ControlOutput out = ctrl.Step(Sensors(k * kTs, 0.049));
    const double expected = std::min(4.9, 0.2 * k);
    ASSERT_NEAR(out.command_V, expected, 1e-12) << k;
    const bool limited = k < 25;
    ASSERT_EQ(ctrl.signals().slew_limited, limited) << k;
    ASSERT_EQ(out.status, limited ? ControlStatus::kSaturated : ControlStatus::kOk) << k;
  }
  // Down to the saturated −9 V: 70 samples of −0.2 V.
  double prev = 4.9;
  for (int k = 31; k <= 120; ++k) {
    const double u = ctrl.Step(Sensors(k * kTs, -0.5)).command_V;
    ASSERT_LE(std::abs(u - prev), 0.2 + 1e-12);
    ASSERT_GE(u, -9.0);
    prev = u;
  }
  EXPECT_NEAR(prev, -9.0, 1e-12);
}

// ---- Faults, Reset, enable
// -------------------------------------------------------------------------

TEST(AdaptiveWeighted, NonFiniteInputGivesSafeCommandAndRecovers) {
  AdaptiveWeightedConfig c;
  c.K = {100.0, 0.0, 0.5, 0.0};
  c.enable_ramp_s = 0.01;  // 5 samples
  AdaptiveWeightedController ctrl(c);
  for (int k = 0; k < 50; ++k) ctrl.Step(Sensors(k * kTs, 0.02, 1.0));
  const double x3_before = ctrl.signals().x3_m_per_s2;
  ASSERT_GT(std::abs(ctrl.Step(Sensors(50 * kTs, 0.02, 1.0)).command_V), 1.0);

  std::vector<SensorSignals> bad(5, Sensors(0.1, 0.02, 1.0));
  bad[0].seat_displacement_m = NAN;
  bad[1].platform_displacement_m = INFINITY;
  bad[2].driver_acceleration_m_per_s2 = NAN;
  bad[3].sample_time_s = 0.001;        // not the controller's T_s
  bad[4].seat_displacement_m = 1e307;  // finite, but K·x overflows
  bad[4].platform_displacement_m = 0.0;
  for (const SensorSignals& s : bad) {
    const ControlOutput out = ctrl.Step(s);
    EXPECT_EQ(out.command_V, 0.0);
    EXPECT_EQ(out.status, ControlStatus::kInvalidInput);
    EXPECT_EQ(ctrl.signals().status, ControlStatus::kInvalidInput);
    EXPECT_EQ(ctrl.signals().x3_m_per_s2, x3_before);  // state held, not poisoned
  }
  // The unused accelerometer may be anything.
  SensorSignals seat_nan = Sensors(0.2, 0.02, 1.0, NAN);
  // Recovery: re-initialised at the equilibrium of the measurements (x3 = a, ẋ̂ = 0) and ramped
  // in from 0 over 5 samples: α = 0.2, 0.4, ...
  const double law = 100.0 * 0.02 + 0.5 * 1.0;
  for (int k = 1; k <= 7; ++k) {
    const ControlOutput out = ctrl.Step(seat_nan);
    EXPECT_EQ(out.status, ControlStatus::kOk);
    EXPECT_NEAR(out.command_V, std::min(1.0, 0.2 * k) * law, 1e-12) << k;
  }
}

TEST(AdaptiveWeighted, ResetReturnsToRest) {
  AdaptiveWeightedConfig c;
  c.K = {52.07, -23.94, -0.8065, 0.0047};
  c.slew_rate_V_per_s = 500.0;
  AdaptiveWeightedController ctrl(c);
  auto run = [&ctrl] {
    std::vector<double> u;
    for (int k = 0; k < 800; ++k)
      u.push_back(ctrl.Step(Sensors(k * kTs, 0.02 * std::sin(0.03 * k), 3.0 * std::cos(0.05 * k)))
                      .command_V);
    return u;
  };
  const std::vector<double> first = run();
  ctrl.SetEnabled(false);
  ctrl.Reset();
  EXPECT_TRUE(ctrl.enabled());  // start_enabled
  EXPECT_EQ(ctrl.signals().x3_m_per_s2, 0.0);
  EXPECT_EQ(ctrl.signals().x4_m, 0.0);
  EXPECT_EQ(ctrl.signals().command_V, 0.0);
  EXPECT_EQ(run(), first);  // bit-identical: nothing survives Reset
  EXPECT_NE(first[400], 0.0);
}

TEST(AdaptiveWeighted, BumplessEnableRampsFromZero) {
  // A disabled controller keeps its filters running: its signals equal those of an enabled
  // twin. After SetEnabled(true) its command is α_k·u_ref with α ramping 0 → 1 in T_ramp, so
  // no step exceeds u_max·T/T_ramp + |Δu_ref|.
  AdaptiveWeightedConfig c;
  c.K = {52.07, -23.94, -0.8065, 0.0047};
  c.u_max_V = 9.0;
  c.enable_ramp_s = 0.2;  // 100 samples
  AdaptiveWeightedConfig c_off = c;
  c_off.start_enabled = false;
  AdaptiveWeightedController ref(c), ctrl(c_off);
  const int k_on = 600, n_ramp = 100;
  double prev = 0.0, prev_ref = 0.0, worst_excess = -1.0;
  for (int k = 0; k < 1400; ++k) {
    const SensorSignals s = Sensors(k * kTs, 0.03 * std::sin(2 * M_PI * 1.5 * k * kTs) + 0.01,
                                    4.0 * std::sin(0.02 * k));
    if (k == k_on) ctrl.SetEnabled(true);
    if (k == 1200) ctrl.SetEnabled(false);
    const double u_ref = ref.Step(s).command_V;
    const double u = ctrl.Step(s).command_V;
    EXPECT_EQ(ctrl.signals().x3_m_per_s2, ref.signals().x3_m_per_s2);
    EXPECT_EQ(ctrl.signals().deformation_rate_m_per_s, ref.signals().deformation_rate_m_per_s);
    double alpha;
    if (k < k_on)
      alpha = 0.0;
    else if (k < 1200)
      alpha = std::min(1.0, (k - k_on + 1) / double(n_ramp));
    else
      alpha = std::max(0.0, 1.0 - (k - 1200 + 1) / double(n_ramp));
    ASSERT_NEAR(u, alpha * u_ref, 1e-12 * (1.0 + std::abs(u_ref))) << k;
    const double bound = 9.0 * kTs / c.enable_ramp_s + std::abs(u_ref - prev_ref);
    worst_excess = std::max(worst_excess, std::abs(u - prev) - bound);
    prev = u;
    prev_ref = u_ref;
  }
  EXPECT_LE(worst_excess, 1e-12);
  EXPECT_EQ(prev, 0.0);  // ramped out
}

// ---- Rate filter
// -----------------------------------------------------------------------------------

TEST(AdaptiveWeighted, RateFilterMatchesTheSineDerivativeWithinItsDocumentedError) {
  // x = X sin(ωt) = Im{X e^{jωt}}: in steady state ẋ̂ = Im{G·jωX e^{jωt}}, G = (ω_a/ω)/(1 +
  // jω_a/ω_f) with the Tustin warping ω_a = (2/T) tan(ωT/2). The header documents gain −0.5 %,
  // lag 5.7° at 5 Hz and −1.8 %, lag 11.3° at 10 Hz for f_f = 50 Hz.
  const double X = 0.01, wf = 2 * M_PI * 50.0;
  for (double f : {1.0, 5.0, 10.0}) {
    const double w = 2 * M_PI * f, wa = 2.0 / kTs * std::tan(w * kTs / 2.0);
    const std::complex<double> G = (wa / w) / std::complex<double>(1.0, wa / wf);
    AdaptiveWeightedController ctrl(Probe({0, 1, 0, 0}));
    BandLimitedDifferentiator helper(50.0);
    double worst = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * kTs;
      const double u = ctrl.Step(Sensors(t, X * std::sin(w * t))).command_V;
      EXPECT_EQ(u, helper.Step(X * std::sin(w * t), kTs));  // the shared helper
      if (t < 0.5) continue;                                // transient e^{−ω_f t} < 1e-60
      const double ref = std::imag(G * std::complex<double>(0.0, w * X) *
                                   std::exp(std::complex<double>(0.0, w * t)));
      worst = std::max(worst, std::abs(u - ref));
    }
    EXPECT_LT(worst, 1e-9 * w * X) << f << " Hz";
    const double gain = std::abs(G), lag_deg = -std::arg(G) * 180.0 / M_PI;
    if (f == 5.0) {
      EXPECT_NEAR(gain, 0.995, 0.0006);
      EXPECT_NEAR(lag_deg, 5.7, 0.05);
    }
    if (f == 10.0) {
      EXPECT_NEAR(gain, 0.982, 0.0006);
      EXPECT_NEAR(lag_deg, 11.3, 0.05);
    }
  }
}

TEST(AdaptiveWeighted, DeformationFeedbackUsesTheSameRateFilter) {
  DeformationFeedbackParams p;
  p.k_xdot_V_s_per_m = 1.0;
  p.u_max_V = 1e9;
  p.rate_filter_hz = 35.0;
  DeformationFeedbackController dfc(p);
  BandLimitedDifferentiator helper(35.0);
  for (int k = 0; k < 500; ++k) {
    const double x = 0.02 * std::sin(0.07 * k) + 0.001 * k * kTs;
    SensorSignals s = Sensors(k * kTs, x);
    ASSERT_EQ(dfc.Step(s).command_V, helper.Step(x, kTs));
    ASSERT_EQ(dfc.rate_estimate(), helper.rate());
  }
}

// ---- Configuration
// --------------------------------------------------------------------------------

TEST(AdaptiveWeighted, InvalidConfigNamesTheField) {
  struct Case {
    const char* field;
    void (*mutate)(AdaptiveWeightedConfig&);
  };
  const Case cases[] = {
      {"K[2]", [](AdaptiveWeightedConfig& c) { c.K[2] = NAN; }},
      {"sample_time_s", [](AdaptiveWeightedConfig& c) { c.sample_time_s = 0.0; }},
      {"omega_c_rad_per_s", [](AdaptiveWeightedConfig& c) { c.omega_c_rad_per_s = -1.0; }},
      {"k3", [](AdaptiveWeightedConfig& c) { c.k3 = 0.0; }},
      {"a_rho", [](AdaptiveWeightedConfig& c) { c.a_rho = 0.0; }},
      {"a_rho", [](AdaptiveWeightedConfig& c) { c.a_rho = 1.5; }},
      {"b_rho_m", [](AdaptiveWeightedConfig& c) { c.b_rho_m = 0.0; }},
      {"fixed_rho", [](AdaptiveWeightedConfig& c) { c.fixed_rho = 0.0; }},
      {"rate_filter_hz", [](AdaptiveWeightedConfig& c) { c.rate_filter_hz = 0.0; }},
      {"rate_filter_hz", [](AdaptiveWeightedConfig& c) { c.rate_filter_hz = 250.0; }},
      {"u_max_V", [](AdaptiveWeightedConfig& c) { c.u_max_V = INFINITY; }},
      {"slew_rate_V_per_s", [](AdaptiveWeightedConfig& c) { c.slew_rate_V_per_s = NAN; }},
      {"slew_rate_V_per_s", [](AdaptiveWeightedConfig& c) { c.slew_rate_V_per_s = 0.0; }},
      {"enable_ramp_s", [](AdaptiveWeightedConfig& c) { c.enable_ramp_s = -0.1; }},
      {"filter_variant",
       [](AdaptiveWeightedConfig& c) { c.filter_variant = static_cast<FilterVariant>(7); }},
  };
  for (const Case& cs : cases) {
    AdaptiveWeightedConfig c;
    cs.mutate(c);
    try {
      AdaptiveWeightedController ctrl(c);
      ADD_FAILURE() << "no error for " << cs.field;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), cs.field) << e.what();
    }
  }
  EXPECT_NO_THROW(AdaptiveWeightedController(AdaptiveWeightedConfig{}));
}

TEST(AdaptiveWeighted, ConfigFromSpecTakesTheDesignFields) {
  DesignSpec spec;
  spec.omega_c_rad_per_s = 40.0;
  spec.k1 = 2.0;
  spec.k4 = 3.0;
  spec.filter_variant = FilterVariant::kB;
  spec.rho_form = RhoForm::kRational;
  spec.a_rho = 0.2;
  spec.b_rho_m = 0.03;
  spec.F_max_N = 300.0;
  const AdaptiveWeightedConfig c = AdaptiveWeightedConfigFromSpec(spec, {1, 2, 3, 4}, 0.001);
  EXPECT_EQ(c.K[3], 4.0);
  EXPECT_EQ(c.sample_time_s, 0.001);
  EXPECT_EQ(c.omega_c_rad_per_s, 40.0);
  EXPECT_EQ(c.k1, 2.0);
  EXPECT_EQ(c.k4, 3.0);
  EXPECT_EQ(c.filter_variant, FilterVariant::kB);
  EXPECT_EQ(c.rho_form, RhoForm::kRational);
  EXPECT_EQ(c.a_rho, 0.2);
  EXPECT_EQ(c.b_rho_m, 0.03);
  EXPECT_DOUBLE_EQ(c.u_max_V, 300.0 / spec.k_u_envelope_N_per_V);
  spec.a_rho = 0.0;
  EXPECT_THROW(AdaptiveWeightedConfigFromSpec(spec, {0, 0, 0, 0}), ConfigError);
  // The default u_max is that of the default design: F_max/k̄_u = 9.26 V (math.md §5).
  EXPECT_NEAR(AdaptiveWeightedConfig{}.u_max_V, 9.26, 0.005);
}

TEST(AdaptiveWeighted, FrictionCompensationIsTanhOfTheEstimatedRate) {
  // A deformation ramp x = v·t: the band-limited derivative settles to v exactly (a ramp's
  // Tustin derivative is exact after the transient), so u = f/k_u·tanh(v/v_f) with K = 0.
  AdaptiveWeightedConfig c = Probe({0.0, 0.0, 0.0, 0.0});
  c.friction_compensation_V = 0.9;
  c.friction_compensation_velocity_m_per_s = 0.01;
  c.enable_ramp_s = 0.0;
  for (double v : {-0.02, 0.004, 0.05}) {
    AdaptiveWeightedController ctrl(c);
    double u = 0.0;
    for (int k = 0; k < 500; ++k) u = ctrl.Step(Sensors(k * kTs, v * k * kTs)).command_V;
    EXPECT_NEAR(u, 0.9 * std::tanh(v / 0.01), 1e-9) << "v = " << v;
  }
  c.friction_compensation_V = -1.0;
  EXPECT_THROW(Validate(c), ConfigError);
  c.friction_compensation_V = 1.0;
  c.friction_compensation_velocity_m_per_s = 0.0;
  EXPECT_THROW(Validate(c), ConfigError);
}

}  // namespace
}  // namespace activeseat
