// The deformation-scheduled law of issue 13: the runtime's K(σ), its validation, the version-2
// controller file with the certificate digest, and Theorem 1 with gain vertices.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "allocation_counter.hpp"
#include "common/config_error.hpp"
#include "controller_files/controller_file.hpp"
#include "plant/plant_params.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "runtime/deformation_weight.hpp"
#include "synthesis/augmented_system.hpp"
#include "synthesis/controller_design.hpp"
#include "synthesis/design_spec.hpp"
#include "synthesis/scheduled_posterior.hpp"
#include "synthesis/theorem1.hpp"
#include "synthesis/theorem2.hpp"

namespace activeseat {
namespace {

using test_support::AllocationCounter;

constexpr double kTs = 0.002;

SensorSignals At(double t, double x, double a = 0.0) {
  SensorSignals s;
  s.time_s = t;
  s.sample_time_s = kTs;
  s.seat_displacement_m = x;
  s.driver_acceleration_m_per_s2 = a;
  return s;
}

AdaptiveWeightedConfig Scheduled(GainSchedule kind) {
  AdaptiveWeightedConfig c;
  c.K = {0.6, 5.3, -35.0, -0.001};
  c.K_stroke = {-99.4, -34.7, -35.0, -0.001};
  c.gain_schedule = kind;
  c.schedule_width_m = 0.028;
  c.schedule_exponent = 4.0;
  c.stopping_deceleration_m_per_s2 = 3.0;
  c.u_max_V = 1e9;
  return c;
}

TEST(StrokeSchedule, HandValues) {
  // σ = exp(−(|s|/b)^p): 1 at 0, e⁻¹ at |s| = b, even.
  EXPECT_EQ(StrokeSchedule(0.0, 0.028, 4.0), 1.0);
  EXPECT_NEAR(StrokeSchedule(0.028, 0.028, 4.0), std::exp(-1.0), 1e-15);
  EXPECT_NEAR(StrokeSchedule(-0.014, 0.028, 4.0), std::exp(-1.0 / 16.0), 1e-15);
  EXPECT_NEAR(StrokeSchedule(0.056, 0.028, 2.0), std::exp(-4.0), 1e-15);
  // x_p = x + ẋ|ẋ|/(2a): 10 mm moving out at 0.3 m/s under 3 m/s² stops at 25 mm; moving back
  // in, at −5 mm.
  EXPECT_NEAR(StoppingPoint(0.010, 0.3, 3.0), 0.025, 1e-15);
  EXPECT_NEAR(StoppingPoint(0.010, -0.3, 3.0), -0.005, 1e-15);
}

TEST(ScheduledGain, ConstantScheduleIgnoresKStroke) {
  // gain_schedule = constant is the version-1 law: K_stroke and the schedule do nothing.
  AdaptiveWeightedConfig a = Scheduled(GainSchedule::kConstant), b = a;
  b.K_stroke = {1e3, -1e3, 7.0, 9.0};
  b.schedule_width_m = 0.001;
  AdaptiveWeightedController ca(a), cb(b);
  for (int k = 0; k < 3000; ++k) {
    const SensorSignals s = At(k * kTs, 0.045 * std::sin(0.01 * k), 3.0 * std::sin(0.07 * k));
    ASSERT_EQ(ca.Step(s).command_V, cb.Step(s).command_V) << k;
    ASSERT_EQ(cb.signals().sigma, 1.0);
  }
}

TEST(ScheduledGain, InterpolatesBetweenTheVertexGains) {
  // A constant deformation x after priming: ẋ̂ = 0, x3 = (k1/k2)·ρ·a (variant B, a = 0 → 0),
  // x4 = (k3/k4)·x, so u = K(σ)·[x, 0, 0, x] with σ = σ(x) (kDeformation) — by hand.
  for (double x : {0.0, 0.01, 0.028, 0.04, -0.035}) {
    AdaptiveWeightedConfig c = Scheduled(GainSchedule::kDeformation);
    c.filter_variant = FilterVariant::kB;
    AdaptiveWeightedController ctrl(c);
    double u = 0.0;
    for (int k = 0; k < 10; ++k) u = ctrl.Step(At(k * kTs, x)).command_V;
    const double sigma = std::exp(-std::pow(std::abs(x) / 0.028, 4.0));
    double expect = 0.0;
    for (int i : {0, 3}) expect += (sigma * c.K[i] + (1.0 - sigma) * c.K_stroke[i]) * x;
    EXPECT_NEAR(u, expect, 1e-12 * (1.0 + std::abs(expect))) << x;
    EXPECT_NEAR(ctrl.signals().sigma, sigma, 1e-15);
    EXPECT_EQ(ctrl.signals().schedule_signal_m, x);
  }
}

TEST(ScheduledGain, StoppingPointReactsToTheVelocity) {
  // Same deformation (12 mm), moving out fast vs at rest: the stopping-point schedule gives a
  // smaller σ (more stroke keeping) when the seat is moving toward the stop.
  AdaptiveWeightedConfig c = Scheduled(GainSchedule::kStoppingPoint);
  AdaptiveWeightedController rest(c), moving(c);
  for (int k = 0; k < 200; ++k) rest.Step(At(k * kTs, 0.012));
  for (int k = 0; k < 200; ++k) moving.Step(At(k * kTs, 0.012 - 0.4 * (199 - k) * kTs));
  const double v = moving.signals().deformation_rate_m_per_s;
  EXPECT_GT(v, 0.3);
  EXPECT_NEAR(moving.signals().schedule_signal_m, 0.012 + v * v / 6.0, 1e-12);
  EXPECT_LT(moving.signals().sigma, 0.5 * rest.signals().sigma);
  EXPECT_GT(rest.signals().sigma, 0.9);
}

TEST(ScheduledGain, StepDoesNotAllocate) {
  AdaptiveWeightedController a(Scheduled(GainSchedule::kStoppingPoint)),
      b(Scheduled(GainSchedule::kDeformation));
  double sum = 0.0;
  AllocationCounter counter;
  for (int k = 0; k < 20000; ++k) {
    SensorSignals s = At(k * kTs, 0.04 * std::sin(0.01 * k), std::cos(0.02 * k));
    if (k % 997 == 0) s.seat_displacement_m = NAN;
    sum += a.Step(s).command_V + b.Step(s).command_V + a.signals().sigma;
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(ScheduledGain, InvalidScheduleNamesTheField) {
  auto refused = [](AdaptiveWeightedConfig c, const std::string& field) {
    try {
      Validate(c);
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted, expected an error naming " << field;
  };
  AdaptiveWeightedConfig c = Scheduled(GainSchedule::kStoppingPoint);
  auto bad = c;
  bad.K_stroke[1] = NAN;
  refused(bad, "K_stroke[1]");
  bad = c;
  bad.schedule_width_m = 0.0;
  refused(bad, "schedule_width_m");
  bad = c;
  bad.schedule_exponent = 0.5;
  refused(bad, "schedule_exponent");
  bad = c;
  bad.schedule_exponent = NAN;
  refused(bad, "schedule_exponent");
  bad = c;
  bad.stopping_deceleration_m_per_s2 = -1.0;
  refused(bad, "stopping_deceleration_m_per_s2");
  bad = c;
  bad.gain_schedule = static_cast<GainSchedule>(7);
  refused(bad, "gain_schedule");
}

// ---- Theorem 1 with gain vertices
// ----------------------------------------------------------------

DesignSpec SmallSpec() {
  // The level-1 box of the shipped isolation spec on the nominal plant (4 plant vertices).
  const PlantParams plant;  // the defaults are paper_nominal (math.md §5)
  return RhoRobustBox(IsolationDesignSpec(plant), plant);
}

const Eigen::RowVector4d kIso(0.6349083611483342, 5.262975913748655, -35.45304609507295,
                              -0.0008537329483644385);

TEST(ScheduledTheorem1, EqualVertexGainsGiveTheConstantGainCertificate) {
  const DesignSpec spec = SmallSpec();
  const CertificationResult one = CheckTheorem1(spec, kIso, 2.0);
  const CertificationResult two = CheckTheorem1(spec, GainVertices{kIso, kIso}, 2.0);
  ASSERT_TRUE(one.certified()) << one.message;
  EXPECT_TRUE(two.certified()) << two.message;
  EXPECT_EQ(two.vertex_count, 2 * one.vertex_count);
  ASSERT_EQ(two.K_vertices.size(), 2u);
}

TEST(ScheduledTheorem1, TheScheduledSecondPassIsCertifiedAndAnUnstableVertexIsNot) {
  const PlantParams plant;
  const DesignSpec spec = IsolationDesignSpec(plant);
  // The scheduled design: the second pass toward the isolation gain (σ = 1) and the isolation
  // gain plus stroke keeping, 4100 N/m and 1640 N·s/m (σ = 0), one Ỹ_j per vertex, a common X.
  DesignOptions options;
  options.mode = DesignMode::kScheduled;
  options.certify_full_box = false;
  const ControllerDesign d = DesignController(plant, spec, options);
  ASSERT_TRUE(d.ok()) << d.message;
  ASSERT_EQ(d.second_pass.K_vertices.size(), 2u);
  // Theorem 1 (the analysis, another LMI: P, Z, N1, N2 for the given gains) certifies the pair.
  const CertificationResult ok = CertifyGain(SmallSpec(), d.gain_vertices());
  EXPECT_TRUE(ok.certified()) << ok.message;
  // The stroke vertex moved toward its target: it adds relative stiffness (> 400 N/m) and
  // damping.
  EXPECT_LT(d.K_stroke(0), d.K(0) - 10.0);
  EXPECT_LT(d.K_stroke(1), d.K(1));
  // A vertex with negative relative damping (+60 V·s/m on ẋ, about −2.5 kN·s/m): the frozen loop
  // at σ = 0 is unstable, so no common certificate exists and the message says which vertex.
  Eigen::RowVector4d bad(0.0, 60.0, 0.0, 0.0);
  const CertificationResult no = CertifyGain(SmallSpec(), GainVertices{kIso, bad});
  EXPECT_FALSE(no.certified());
  EXPECT_NE(no.message.find("gain vertex 1"), std::string::npos) << no.message;
  // Independently of the LMI: the delay-free loop A + B·bad is unstable at a plant vertex.
  double worst = -INFINITY;
  for (const Vertex& v : EnumerateVertices(SmallSpec())) {
    const Eigen::Matrix4d Acl = v.system.A + v.system.B * bad;
    worst = std::max(worst, Acl.eigenvalues().real().maxCoeff());
  }
  EXPECT_GT(worst, 0.0);
}

TEST(ScheduledPosterior, FrozenGainIsTheConvexCombination) {
  const Eigen::RowVector4d a(1.0, 2.0, 3.0, 4.0), b(-3.0, 0.0, 1.0, 8.0);
  EXPECT_TRUE(FrozenGain({a, b}, 1.0).isApprox(a));
  EXPECT_TRUE(FrozenGain({a, b}, 0.0).isApprox(b));
  EXPECT_TRUE(FrozenGain({a, b}, 0.25).isApprox(Eigen::RowVector4d(-2.0, 0.5, 1.5, 7.0)));
  EXPECT_THROW(FrozenGain({a, b}, 1.5), ConfigError);
  EXPECT_THROW(FrozenGain({}, 0.5), ConfigError);
}

// ---- Controller file version 2 and the certificate digest
// ----------------------------------------

std::string ShippedV1() {
  std::ifstream in(std::string(ACTIVESEAT_DATA_DIR) + "/../tests/data/controller_v1.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ControllerFileV2, Version1StillLoadsAsAConstantLawWithoutABoundCertificate) {
  const std::string text = ShippedV1();
  ASSERT_FALSE(text.empty());
  const ControllerFile f = ParseControllerFile(text, "v1.toml");
  EXPECT_EQ(f.format_version, 1);
  EXPECT_EQ(f.controller.gain_schedule, GainSchedule::kConstant);
  EXPECT_EQ(f.certificate.highest_level, 1);
  // Not bound to its gain: a version-1 file carries no digest, so it counts as uncertified.
  EXPECT_NE(CertificateMismatch(f).find("version 1"), std::string::npos);
  EXPECT_EQ(CertifiedLevel(f), 0);
  // A version-2 key in a version-1 file is refused with the key named.
  const std::string with_v2 =
      text + "\n# appended\n";  // a key inside [controller] needs the table: insert it there
  std::string edited = text;
  const auto pos = edited.find("[controller]\n");
  ASSERT_NE(pos, std::string::npos);
  edited.insert(pos + 13, "gain_schedule = 'stopping_point'\n");
  try {
    ParseControllerFile(edited, "v1.toml");
    ADD_FAILURE() << "a version-2 key was accepted in a version-1 file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.gain_schedule"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(ParseControllerFile(with_v2, "v1.toml"));
}

TEST(ControllerFileV2, DigestBindsTheCertificateToTheLaw) {
  ControllerFile f = ParseControllerFile(ShippedV1(), "v1.toml");
  f.format_version = kControllerFileFormatVersion;
  f.certificate.digest = CertificateDigest(f);
  const std::string text = ControllerFileToToml(f);
  const ControllerFile back = ParseControllerFile(text, "v2.toml");
  EXPECT_EQ(back.format_version, 2);
  EXPECT_EQ(CertificateMismatch(back), "");
  EXPECT_EQ(CertifiedLevel(back), 1);
  // Edits that change the law or the spec unbind it; the friction feed-forward (outside the
  // certificate) and the provenance do not.
  auto edited = [&](auto change) {
    ControllerFile g = back;
    change(g);
    return ParseControllerFile(ControllerFileToToml(g), "edited.toml");
  };
  EXPECT_EQ(CertifiedLevel(edited([](ControllerFile& g) { g.controller.K[1] = 60.0; })), 0);
  EXPECT_EQ(CertifiedLevel(edited([](ControllerFile& g) {
              g.controller.gain_schedule = GainSchedule::kDeformation;
            })),
            0);
  EXPECT_EQ(CertifiedLevel(edited([](ControllerFile& g) { g.design_spec.tau_bar_s = 0.02; })), 0);
  EXPECT_EQ(CertifiedLevel(edited([](ControllerFile& g) {
              g.controller.friction_compensation_V = 0.5;
              g.provenance.note = "edited note";
            })),
            1);
  const std::string why =
      CertificateMismatch(edited([](ControllerFile& g) { g.controller.K[1] = 60.0; }));
  EXPECT_NE(why.find("does not match"), std::string::npos) << why;
}

TEST(ControllerFileV2, ScheduledFieldsRoundTrip) {
  ControllerFile f = ParseControllerFile(ShippedV1(), "v1.toml");
  f.controller.gain_schedule = GainSchedule::kStoppingPoint;
  f.controller.K_stroke = {-99.36, -34.73, -35.45, -0.00085};
  f.controller.schedule_width_m = 0.031;
  f.controller.schedule_exponent = 3.5;
  f.controller.stopping_deceleration_m_per_s2 = 2.5;
  const ControllerFile back = ParseControllerFile(ControllerFileToToml(f), "v2.toml");
  EXPECT_EQ(back.controller.gain_schedule, GainSchedule::kStoppingPoint);
  EXPECT_EQ(back.controller.K_stroke, f.controller.K_stroke);
  EXPECT_EQ(back.controller.schedule_width_m, 0.031);
  EXPECT_EQ(back.controller.schedule_exponent, 3.5);
  EXPECT_EQ(back.controller.stopping_deceleration_m_per_s2, 2.5);
  // An invalid schedule in the file is refused with the dotted key.
  std::string text = ControllerFileToToml(f);
  const auto pos = text.find("schedule_width_m = 0.031");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 24, "schedule_width_m = nan");
  try {
    ParseControllerFile(text, "bad.toml");
    ADD_FAILURE() << "accepted a NaN schedule width";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.schedule_width_m"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace activeseat
