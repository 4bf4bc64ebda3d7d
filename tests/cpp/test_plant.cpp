// Plant model tests against independent references: math.md §4–5 verified values, closed forms,
// finite differences, and the Bouc–Wen boundedness theorem.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "plant/bouc_wen.hpp"
#include "plant/linear_design_model.hpp"
#include "plant/plant_params.hpp"
#include "plant/scissor.hpp"
#include "plant/seat_plant.hpp"

namespace activeseat {
namespace {

TEST(Scissor, ForceGainMatchesMathMdTable) {
  // math.md §5 [V]: k_u(h0) = 40.99, k_u(h0 − x_max) = 39.52, k_u(h0 + x_max) = 43.18 N/V.
  Scissor sc(ScissorParams{});
  EXPECT_NEAR(sc.ForceGain(0.15), 40.99, 0.005);
  EXPECT_NEAR(sc.ForceGain(0.11), 39.52, 0.005);
  EXPECT_NEAR(sc.ForceGain(0.19), 43.18, 0.005);
  // Base-hinge motor: factor 1 instead of 2 (eq. 36).
  ScissorParams hinge;
  hinge.motor_at_centre_pivot = false;
  EXPECT_NEAR(Scissor(hinge).ForceGain(0.15), 40.99 / 2.0, 0.003);
}

TEST(Scissor, EquivalentStiffnessClosedFormsAndFiniteDifference) {
  ScissorParams p;
  Scissor sc(p);
  const double tan0 = p.h0_m / std::sqrt(p.arm_length_m * p.arm_length_m - p.h0_m * p.h0_m);
  // Eq. (41), no preload: k_eq(h0) = k_h·tan²θ0 (≈ 4500 N/m for the §5 geometry, tanθ0 = 0.4045).
  EXPECT_NEAR(tan0, 0.4045, 5e-5);
  EXPECT_NEAR(sc.EquivalentStiffness(p.h0_m), p.k_h_N_per_m * tan0 * tan0, 1e-9);
  EXPECT_NEAR(sc.EquivalentStiffness(p.h0_m), 4500.0, 5.0);
  // With the preload that carries m·g: k_eq = k_h tan²θ0 − m g L²/(h0 (L² − h0²)); the preload
  // term is 6.1 kN/m for m = 80 kg (math.md §4).
  ScissorParams pre = p;
  const double mg = 80.0 * 9.81;
  pre.preload_N = mg / tan0;
  Scissor sp(pre);
  const double L2 = p.arm_length_m * p.arm_length_m;
  const double neg = mg * L2 / (p.h0_m * (L2 - p.h0_m * p.h0_m));
  EXPECT_NEAR(neg, 6100.0, 60.0);
  EXPECT_NEAR(sp.EquivalentStiffness(p.h0_m), p.k_h_N_per_m * tan0 * tan0 - neg, 1e-6);
  EXPECT_NEAR(sp.UpwardForce(p.h0_m), mg, 1e-9);
  // dF_k/dh by central differences at several heights.
  for (double h : {0.11, 0.13, 0.15, 0.17, 0.19}) {
    const double dh = 1e-6;
    const double fd = (sp.RestoringForce(h + dh) - sp.RestoringForce(h - dh)) / (2 * dh);
    EXPECT_NEAR(sp.EquivalentStiffness(h), fd, 1e-4 * std::abs(fd) + 1e-3) << "h = " << h;
  }
}

TEST(Scissor, ForceFromTorqueIsVirtualWork) {
  // F·dh = i·T·dφ with φ = 2θ and h = L sin θ: check by finite differences of φ(h).
  ScissorParams p;
  Scissor sc(p);
  const double h = 0.16, dh = 1e-7, T = 1.7;
  auto phi = [&](double hh) { return 2.0 * std::asin(hh / p.arm_length_m); };
  const double dphi_dh = (phi(h + dh) - phi(h - dh)) / (2 * dh);
  EXPECT_NEAR(sc.ForceFromTorque(h, T), p.gear_ratio * T * dphi_dh, 1e-6);
}

TEST(BoucWen, StateStaysWithinTheoreticalBoundUnderRandomVelocity) {
  // Eq. (45): with A > 0, β + γ > 0, β >= γ, |z(t)| <= z̄ = (A/(β+γ))^(1/n) from z(0) = 0.
  for (double n : {1.0, 1.5, 2.0}) {
    BoucWenParams p;
    p.n = n;
    const double zbar = BoucWenBound(p);
    std::mt19937_64 rng(42);
    std::normal_distribution<double> nd(0.0, 0.3);
    double z = 0.0, zmax = 0.0;
    const double h = 1e-4;
    double v = 0.0;
    for (int k = 0; k < 400000; ++k) {
      if (k % 200 == 0) v = nd(rng);  // random velocity held for 20 ms [m/s]
      // RK4 on ż for one step with v held.
      auto f = [&](double zz) { return BoucWenRate(v, zz, p.A, p.beta_per_m, p.gamma_per_m, n); };
      const double k1 = f(z), k2 = f(z + 0.5 * h * k1), k3 = f(z + 0.5 * h * k2),
                   k4 = f(z + h * k3);
      z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      zmax = std::max(zmax, std::abs(z));
    }
    EXPECT_LE(zmax, zbar * (1.0 + 1e-9)) << "n = " << n;
    EXPECT_GT(zmax, 0.8 * zbar) << "the random input should drive z close to its bound";
  }
  // math.md §5: z̄ = 5 mm for the default parameters.
  EXPECT_NEAR(BoucWenBound(BoucWenParams{}), 0.005, 1e-15);
}

TEST(LinearDesignModel, MatchesMathMdTestVector) {
  // math.md §2.6 test vector rows 1–2 (m = 80, k_s = 4500, c_s = 426, k_u(h0) = 40.99).
  const LinearDesignModel d = MakeLinearDesignModel(PlantParams{});
  EXPECT_NEAR(d.A(1, 0), -56.25, 1e-9);
  EXPECT_NEAR(d.A(1, 1), -5.325, 1e-9);
  EXPECT_NEAR(d.B(1), 0.5124, 1e-4);
  EXPECT_NEAR(d.E(1, 0), -1.0, 0.0);
  EXPECT_NEAR(d.E(1, 1), 0.0125, 1e-12);
}

TEST(PlantParams, ParsesTablesWithSourceTagsAndRejectsUnknownKeys) {
  const PlantParams p = ParsePlantParams(R"(
name = "t"
[driver_seat]
m_d_kg = { value = 52.0, unit = "kg", source = "T" }
[friction]
model = "stick_slip"
)");
  EXPECT_EQ(p.driver_seat.m_d_kg, 52.0);
  EXPECT_EQ(p.friction.model, FrictionModel::kStickSlip);
  EXPECT_EQ(p.suspension.k_s_N_per_m, 4500.0);  // default kept
  EXPECT_THROW(ParsePlantParams("[driver_seat]\nmass = 3.0\n"), ConfigError);
  EXPECT_THROW(ParsePlantParams("[friction]\nmodel = \"sticky\"\n"), ConfigError);
  EXPECT_THROW(ParsePlantParams("[driver_seat]\nm_d_kg = \"heavy\"\n"), ConfigError);
  EXPECT_THROW(ParsePlantParams("[driver_seat\n"), ConfigError);
}

TEST(PlantParams, TomlRoundTrip) {
  PlantParams p;
  p.driver_seat.m_d_kg = 52.123456789012345;
  p.friction.model = FrictionModel::kOff;
  p.actuator.lowpass_hz = INFINITY;
  const PlantParams q = ParsePlantParams(PlantParamsToToml(p));
  EXPECT_EQ(q.driver_seat.m_d_kg, p.driver_seat.m_d_kg);
  EXPECT_EQ(q.friction.model, FrictionModel::kOff);
  EXPECT_TRUE(std::isinf(q.actuator.lowpass_hz));
}

// Written floats are the shortest text that reads back as the same double: 9.81, not
// 9.8100000000000005, and every awkward value (a third, the smallest subnormal, 1e22, whole
// numbers) survives the trip exactly.
TEST(PlantParams, TomlFloatsAreShortestRoundTrip) {
  PlantParams p;
  p.driver_seat.m_d_kg = 9.81;
  p.suspension.k_s_N_per_m = 4500.0;
  p.friction.f_c_N = 1.0 / 3.0;
  p.bouc_wen.beta_per_m = 5e-324;
  p.bouc_wen.gamma_per_m = 1e22;
  const std::string text = PlantParamsToToml(p);
  EXPECT_NE(text.find("m_d_kg = 9.81\n"), std::string::npos) << text;
  EXPECT_NE(text.find("k_s_N_per_m = 4500.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("k_stop_N_per_m = 200000.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("gamma_per_m = 1e+22\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("00000000"), std::string::npos) << text;
  const PlantParams q = ParsePlantParams(text);
  EXPECT_EQ(q.driver_seat.m_d_kg, 9.81);
  EXPECT_EQ(q.suspension.k_s_N_per_m, 4500.0);
  EXPECT_EQ(q.friction.f_c_N, 1.0 / 3.0);
  EXPECT_EQ(q.bouc_wen.beta_per_m, 5e-324);
  EXPECT_EQ(q.bouc_wen.gamma_per_m, 1e22);
}

TEST(PlantParams, BadInputNamesTheField) {
  auto expect_field = [](PlantParams p, const std::string& field) {
    try {
      Validate(p);
      ADD_FAILURE() << "expected ConfigError for " << field;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  PlantParams p;
  p.driver_seat.m_d_kg = -1.0;
  expect_field(p, "driver_seat.m_d_kg");
  p = {};
  p.driver_seat.m_s_kg = NAN;
  expect_field(p, "driver_seat.m_s_kg");
  p = {};
  p.end_stop.x_max_m = 0.0;
  expect_field(p, "end_stop.x_max_m");
  p = {};
  p.scissor.arm_length_m = 0.19;  // <= h0 + x_max + clearance = 0.195
  expect_field(p, "scissor.arm_length_m");
  p = {};
  p.bouc_wen.beta_per_m = -60.0;  // β + γ < 0
  expect_field(p, "bouc_wen.gamma_per_m");
  p = {};
  p.bouc_wen.n = 0.5;
  expect_field(p, "bouc_wen.n");
  p = {};
  p.actuator.F_max_N = 0.0;
  expect_field(p, "actuator.F_max_N");
  p = {};
  p.friction.static_ratio = 0.9;
  expect_field(p, "friction.static_ratio");
}

TEST(PlantParams, ShippedFilesLoad) {
  const std::string dir = ACTIVESEAT_DATA_DIR "/params/";
  const PlantParams nom = LoadPlantParams(dir + "paper_nominal.toml");
  EXPECT_EQ(nom.driver_seat.m_d_kg, 65.0);
  const PlantParams per = LoadPlantParams(dir + "paper_perturbed.toml");
  EXPECT_EQ(per.driver_seat.m_d_kg, 52.0);  // [T]
  EXPECT_EQ(per.suspension.k_s_N_per_m, 5400.0);
  EXPECT_EQ(per.suspension.c_s_N_s_per_m, 554.0);
  const PlantParams pas = LoadPlantParams(dir + "passive_seat.toml");
  EXPECT_FALSE(pas.actuator.enabled);
  EXPECT_THROW(LoadPlantParams(dir + "does_not_exist.toml"), IoError);
}

TEST(SeatPlant, StaticEquilibriumAtRest) {
  // At rest with no input, every force and acceleration vanishes (the state is relative to the
  // static equilibrium at h0).
  SeatPlant plant(PlantParams{});
  PlantState s{}, ds;
  PlantOutputs out;
  plant.Derivative(s, FrictionMode::kSlipPositive, 0.0, PlatformMotion{}, &ds, &out);
  for (double v : ds) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(out.elastic_force_N, 0.0);
}

}  // namespace
}  // namespace activeseat
