// Every force term of SeatPlant::Derivative against a hand computation from the equations
// (math.md §1.1 eq. 1, §4 eqs. 36–46, and the doc comments of cpp/plant/plant_params.hpp:
// EndStopParams, ActuatorParams, FrictionParams). The expected values are written out here from
// the formulas, with the arithmetic in the comments; nothing is taken from the code under test.
// The energy checks of the same plant are in test_seat_plant_energy.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "plant/seat_plant.hpp"

namespace activeseat {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// A bare plant: rigid driver, linear spring, no damping, no friction, no actuator. Each test
// switches on the element it checks, so every other term is known to be zero.
PlantParams Bare() {
  PlantParams p;
  p.driver_seat.rigid_driver = true;
  p.suspension.elastic_model = ElasticModel::kLinear;
  p.suspension.c_viscous_N_s_per_m = 0.0;
  p.bouc_wen.enabled = false;
  p.friction.model = FrictionModel::kOff;
  p.actuator.enabled = false;
  return p;
}

PlantState State(double x, double xdot, double y = 0.0, double ydot = 0.0, double z = 0.0,
                 double uf = 0.0) {
  return PlantState{x, xdot, y, ydot, z, uf};
}

PlatformMotion Floor(double acc) {
  PlatformMotion m;
  m.acceleration_m_per_s2 = acc;
  return m;
}

struct Eval {
  PlantState ds{};
  PlantOutputs out;
};

Eval Rhs(const SeatPlant& plant, const PlantState& s, double u = 0.0, double floor_acc = 0.0,
         FrictionMode mode = FrictionMode::kSlipPositive) {
  Eval e;
  plant.Derivative(s, mode, u, Floor(floor_acc), &e.ds, &e.out);
  return e;
}

// Scissor statics written out from math.md §4 (eqs. 39, 40), independent of cpp/plant/scissor.hpp.
struct HandScissor {
  double L = 0.40, h0 = 0.15, i = 20.0, kT = 0.38, kh = 27500.0, F0 = 0.0, factor = 2.0;
  double span(double h) const { return std::sqrt(L * L - h * h); }
  double up(double h) const { return (F0 + kh * (span(h) - span(h0))) * h / span(h); }
  double restoring(double x) const { return up(h0) - up(h0 + x); }        // F_k(h0 + x)
  double gain(double x) const { return factor * i * kT / span(h0 + x); }  // k_u(h0 + x)
};

// ---------------------------------------------------------------------------------------------
// Elastic force: linear k_s·x (eq. 1) and the scissor law (eq. 40).

TEST(PlantForces, LinearElasticForceIsKsTimesX) {
  const SeatPlant plant(Bare());
  const double m = 80.0;  // rigid driver: m_s + m_d = 15 + 65
  for (double x : {-0.04, -0.012, 0.0, 0.003, 0.02}) {
    const Eval e = Rhs(plant, State(x, 0.0));
    const double fk = 4500.0 * x;
    EXPECT_NEAR(e.out.elastic_force_N, fk, 1e-12) << "x = " << x;
    EXPECT_NEAR(e.ds[kDeformationRate], -fk / m, 1e-12) << "x = " << x;
    EXPECT_NEAR(e.out.seat_acceleration_m_per_s2, -fk / m, 1e-12);
    EXPECT_NEAR(e.out.driver_acceleration_m_per_s2, -fk / m, 1e-12);
  }
  // x = 0.02: F_k = 90 N, ẍ = −90/80 = −1.125 m/s² (written out once as a number).
  EXPECT_NEAR(Rhs(plant, State(0.02, 0.0)).ds[kDeformationRate], -1.125, 1e-12);
}

TEST(PlantForces, ScissorElasticForceFollowsEquation40) {
  PlantParams p = Bare();
  p.suspension.elastic_model = ElasticModel::kScissor;
  const SeatPlant plant(p);
  const HandScissor hs;
  // At h0 the restoring force is 0 by definition, and near h0 its slope is k_eq = k_h·tan²θ0.
  EXPECT_NEAR(Rhs(plant, State(0.0, 0.0)).out.elastic_force_N, 0.0, 1e-12);
  for (double x : {-0.04, -0.02, -0.005, 0.005, 0.02, 0.04}) {
    const Eval e = Rhs(plant, State(x, 0.0));
    EXPECT_NEAR(e.out.elastic_force_N, hs.restoring(x), 1e-9) << "x = " << x;
    EXPECT_NEAR(e.ds[kDeformationRate], -hs.restoring(x) / 80.0, 1e-10) << "x = " << x;
    EXPECT_NEAR(plant.ElasticForce(x), hs.restoring(x), 1e-9) << "x = " << x;
  }
  // A number worked out by hand, x = +0.02 m (h = 0.17): s(h) = √(0.16 − 0.0289) = 0.362077,
  // s(h0) = √(0.16 − 0.0225) = 0.370810, F_sp = 27500·(0.362077 − 0.370810) = −240.15 N,
  // F_up = −240.15·0.17/0.362077 = −112.76 N, F_k = 0 − (−112.76) = +112.76 N: the spring
  // pushes the raised seat back down, about 12 % stiffer than k_s·x = 90 N at this stroke.
  EXPECT_NEAR(Rhs(plant, State(0.02, 0.0)).out.elastic_force_N, 112.76, 0.01);

  // With a preload F_sp0 the supporting force is F_sp·tanθ with F_sp = F_sp0 + k_h·Δs.
  PlantParams pre = p;
  pre.scissor.preload_N = 500.0;
  const SeatPlant plant_pre(pre);
  HandScissor hp;
  hp.F0 = 500.0;
  for (double x : {-0.03, 0.01, 0.035}) {
    EXPECT_NEAR(Rhs(plant_pre, State(x, 0.0)).out.elastic_force_N, hp.restoring(x), 1e-9)
        << "x = " << x;
  }
}

// ---------------------------------------------------------------------------------------------
// End stops (EndStopParams): δ = |x| − (x_max + clearance), F = sgn(x)·max(0, k·δ + c·min(1,
// δ/δ_r)·sgn(x)·ẋ) for δ > 0, else 0. Defaults: x_max = 40 mm, clearance = 5 mm (contact at
// 45 mm), k_stop = 2e5 N/m, c_stop = 2000 N·s/m, δ_r = 2 mm.

TEST(PlantForces, EndStopContactIsAtXmaxPlusClearance) {
  const SeatPlant plant(Bare());
  EXPECT_DOUBLE_EQ(plant.contact_deformation_m(), 0.045);
  // Beyond x_max but inside the clearance, and exactly at contact: no bump force, at any speed.
  for (double x : {0.0401, 0.042, 0.0449, 0.045}) {
    for (double v : {-0.5, 0.0, 0.5}) {
      for (double sx : {1.0, -1.0}) {
        const Eval e = Rhs(plant, State(sx * x, sx * v));
        EXPECT_EQ(e.out.end_stop_force_N, 0.0) << "x = " << sx * x << ", ẋ = " << sx * v;
        EXPECT_EQ(plant.EndStopForce(sx * x, sx * v), 0.0);
        // The acceleration is the spring alone: −4500·x/80.
        EXPECT_NEAR(e.ds[kDeformationRate], -4500.0 * sx * x / 80.0, 1e-12);
      }
    }
  }
}

TEST(PlantForces, EndStopPushesBackOnEachSide) {
  const SeatPlant plant(Bare());
  struct Case {
    double x, v, force;
  };
  // Hand values (F positive pushes the seat down):
  //   x = 47 mm, ẋ = 0:      δ = 2 mm, F = 2e5·0.002 = 400 N
  //   x = 47 mm, ẋ = +0.1:   + 2000·1·0.1 = 200 → 600 N
  //   x = 50 mm, ẋ = +0.3:   δ = 5 mm, 1000 + 600 = 1600 N
  //   x = −47 mm, ẋ = −0.1:  mirror: −600 N (pushes the seat up)
  //   x = −50 mm, ẋ = 0:     −1000 N
  //   x = −46 mm, ẋ = −0.2:  δ = 1 mm, engage 0.5: −(200 + 2000·0.5·0.2) = −400 N
  const Case cases[] = {{0.047, 0.0, 400.0},    {0.047, 0.1, 600.0},    {0.050, 0.3, 1600.0},
                        {-0.047, -0.1, -600.0}, {-0.050, 0.0, -1000.0}, {-0.046, -0.2, -400.0}};
  for (const Case& c : cases) {
    const Eval e = Rhs(plant, State(c.x, c.v));
    EXPECT_NEAR(e.out.end_stop_force_N, c.force, 1e-9) << "x = " << c.x << ", ẋ = " << c.v;
    EXPECT_NEAR(plant.EndStopForce(c.x, c.v), c.force, 1e-9);
    // m ẍ = −k_s x − F_stop.
    EXPECT_NEAR(e.ds[kDeformationRate], (-4500.0 * c.x - c.force) / 80.0, 1e-9);
  }
}

TEST(PlantForces, EndStopNeverPulls) {
  const SeatPlant plant(Bare());
  // Rebounding fast out of the bump: x = 46 mm (δ = 1 mm, engage 0.5), ẋ = −1 m/s:
  // k·δ + c·0.5·ẋ = 200 − 1000 = −800 N < 0, so the bump force is max(0, ·) = 0, not a pull.
  EXPECT_EQ(plant.EndStopForce(0.046, -1.0), 0.0);
  EXPECT_EQ(plant.EndStopForce(-0.046, 1.0), 0.0);
  const Eval up = Rhs(plant, State(0.046, -1.0));
  EXPECT_EQ(up.out.end_stop_force_N, 0.0);
  EXPECT_NEAR(up.ds[kDeformationRate], -4500.0 * 0.046 / 80.0, 1e-12);
  const Eval down = Rhs(plant, State(-0.046, 1.0));
  EXPECT_EQ(down.out.end_stop_force_N, 0.0);
  EXPECT_NEAR(down.ds[kDeformationRate], 4500.0 * 0.046 / 80.0, 1e-12);
  // Just at the break-even speed the force is zero, just below it positive: ẋ = −0.4 m/s gives
  // 200 − 2000·0.5·0.4 = −200 → 0; ẋ = −0.1 gives 200 − 100 = 100 N.
  EXPECT_EQ(plant.EndStopForce(0.046, -0.4), 0.0);
  EXPECT_NEAR(plant.EndStopForce(0.046, -0.1), 100.0, 1e-9);
  // Over a sweep of rebound speeds the sign never reverses on either side.
  for (double v = -3.0; v <= 3.0; v += 0.05) {
    EXPECT_GE(plant.EndStopForce(0.0465, v), 0.0) << "ẋ = " << v;
    EXPECT_LE(plant.EndStopForce(-0.0465, v), 0.0) << "ẋ = " << v;
  }
}

TEST(PlantForces, EndStopDampingFadesInOverTheRamp) {
  const SeatPlant plant(Bare());
  const double v = 0.2;
  // F(δ) − k·δ = c·min(1, δ/δ_r)·ẋ: 2000·0.2 = 400 N at full engagement.
  struct Case {
    double delta, damping;
  };
  const Case cases[] = {{0.0005, 100.0},  // engage 0.25
                        {0.001, 200.0},   // 0.5
                        {0.0015, 300.0},  // 0.75
                        {0.002, 400.0},   // 1 (end of ramp)
                        {0.004, 400.0},   // beyond the ramp: capped at 1
                        {0.010, 400.0}};
  for (const Case& c : cases) {
    const double x = 0.045 + c.delta;
    EXPECT_NEAR(plant.EndStopForce(x, v) - 2e5 * c.delta, c.damping, 1e-9) << "δ = " << c.delta;
    EXPECT_NEAR(-plant.EndStopForce(-x, -v) - 2e5 * c.delta, c.damping, 1e-9) << "δ = " << c.delta;
  }
  // Continuous at contact even at a high impact speed: 1 µm past contact at 2 m/s,
  // 2e5·1e-6 + 2000·(1e-6/0.002)·2 = 0.2 + 2 = 2.2 N (a plain Kelvin–Voigt law would give 4000 N).
  EXPECT_NEAR(plant.EndStopForce(0.045 + 1e-6, 2.0), 2.2, 1e-9);
  // A custom ramp and clearance: δ_r = 4 mm, clearance 0 (contact at x_max = 40 mm).
  PlantParams p = Bare();
  p.end_stop.damping_ramp_m = 0.004;
  p.end_stop.clearance_m = 0.0;
  const SeatPlant custom(p);
  // x = 41 mm: δ = 1 mm, engage 0.25: 200 + 2000·0.25·0.2 = 300 N.
  EXPECT_NEAR(custom.EndStopForce(0.041, 0.2), 300.0, 1e-9);
  EXPECT_EQ(custom.EndStopForce(0.040, 0.2), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Bouc–Wen gear damping (eq. 43): F_h = c_h·ẋ + α·z, ż = A·ẋ − β·|ẋ|·|z|^(n−1)·z − γ·ẋ·|z|^n.
// Defaults c_h = 426, α = 4000, A = 1, β = 150, γ = 50, n = 1.

TEST(PlantForces, BoucWenLoadingAndUnloadingByHand) {
  PlantParams p = Bare();
  p.bouc_wen.enabled = true;
  const SeatPlant plant(p);
  struct Case {
    double v, z, zdot, force;
  };
  // n = 1:
  //   loading   ẋ = +0.1, z = +2 mm: ż = 0.1 − 150·0.1·0.002 − 50·0.1·0.002 = 0.1 − 0.03 − 0.01
  //             = 0.06;  F_h = 42.6 + 8 = 50.6 N
  //   unloading ẋ = −0.1, z = +2 mm: ż = −0.1 − 0.03 + 0.01 = −0.12; F_h = −42.6 + 8 = −34.6 N
  //   loading   ẋ = −0.1, z = −2 mm: ż = −0.1 + 0.03 + 0.01 = −0.06; F_h = −50.6 N
  //   unloading ẋ = +0.1, z = −2 mm: ż = 0.1 + 0.03 − 0.01 = 0.12;  F_h = 34.6 N
  //   at the bound z̄ = A/(β+γ) = 5 mm while loading: ż = 0.1 − 0.075 − 0.025 = 0
  const Case cases[] = {{0.1, 0.002, 0.06, 50.6},
                        {-0.1, 0.002, -0.12, -34.6},
                        {-0.1, -0.002, -0.06, -50.6},
                        {0.1, -0.002, 0.12, 34.6},
                        {0.1, 0.005, 0.0, 62.6}};
  for (const Case& c : cases) {
    const Eval e = Rhs(plant, State(0.0, c.v, 0.0, 0.0, c.z));
    EXPECT_NEAR(e.ds[kHysteresis], c.zdot, 1e-12) << "ẋ = " << c.v << ", z = " << c.z;
    EXPECT_NEAR(e.out.damping_force_N, c.force, 1e-10) << "ẋ = " << c.v << ", z = " << c.z;
    EXPECT_NEAR(e.ds[kDeformationRate], -c.force / 80.0, 1e-11);
  }
  // n = 2, β = 4e4, γ = 1e4 (z̄ = √(1/5e4) = 4.47 mm): ẋ = 0.1, z = 3 mm:
  // ż = 0.1 − 4e4·0.1·0.003·0.003 − 1e4·0.1·9e-6 = 0.1 − 0.036 − 0.009 = 0.055;
  // ẋ = −0.1: ż = −0.1 − 0.036 + 0.009 = −0.127.
  p.bouc_wen.n = 2.0;
  p.bouc_wen.beta_per_m = 4e4;
  p.bouc_wen.gamma_per_m = 1e4;
  const SeatPlant plant2(p);
  EXPECT_NEAR(Rhs(plant2, State(0.0, 0.1, 0.0, 0.0, 0.003)).ds[kHysteresis], 0.055, 1e-12);
  EXPECT_NEAR(Rhs(plant2, State(0.0, -0.1, 0.0, 0.0, 0.003)).ds[kHysteresis], -0.127, 1e-12);
  // Disabled: no force and no evolution of z, whatever z holds.
  const SeatPlant off(Bare());
  const Eval e = Rhs(off, State(0.0, 0.1, 0.0, 0.0, 0.004));
  EXPECT_EQ(e.ds[kHysteresis], 0.0);
  EXPECT_EQ(e.out.damping_force_N, 0.0);
}

TEST(PlantForces, ViscousDamperAddsToTheGearDamping) {
  PlantParams p = Bare();
  p.suspension.c_viscous_N_s_per_m = 600.0;
  const SeatPlant viscous(p);
  // 600·0.25 = 150 N opposing extension.
  const Eval e = Rhs(viscous, State(0.01, 0.25));
  EXPECT_NEAR(e.out.damping_force_N, 150.0, 1e-12);
  EXPECT_NEAR(e.ds[kDeformationRate], (-45.0 - 150.0) / 80.0, 1e-12);
  // Both on: 600·0.25 + 426·0.25 + 4000·0.001 = 150 + 106.5 + 4 = 260.5 N.
  p.bouc_wen.enabled = true;
  EXPECT_NEAR(Rhs(SeatPlant(p), State(0.01, 0.25, 0.0, 0.0, 0.001)).out.damping_force_N, 260.5,
              1e-10);
}

// ---------------------------------------------------------------------------------------------
// Actuator (ActuatorParams, eqs. 3, 38–39): F_a = sat_{F_max}(k_u(h)·u_eff), u_eff the low-passed
// command (state u_f) or the delayed command when the low-pass is off; u̇_f = ω_lp·(u − u_f).

TEST(PlantForces, ActuatorForceGainLowPassAndSaturation) {
  PlantParams p = Bare();
  p.actuator.enabled = true;  // scissor gain, 30 Hz low-pass, F_max = 400 N
  const SeatPlant plant(p);
  const HandScissor hs;
  // k_u(h0) = 2·20·0.38/0.370810 = 40.991 N/V (math.md §5: 40.99).
  EXPECT_NEAR(hs.gain(0.0), 40.99, 0.005);
  struct Case {
    double x, uf;
  };
  for (const Case& c : {Case{0.0, 2.0}, Case{0.03, -3.0}, Case{-0.035, 5.5}, Case{0.01, 9.0}}) {
    // The low-pass is on: the force follows u_f, not the delayed command (here 7 V).
    const Eval e = Rhs(plant, State(c.x, 0.0, 0.0, 0.0, 0.0, c.uf), 7.0);
    const double fa = hs.gain(c.x) * c.uf;
    ASSERT_LT(std::abs(fa), 400.0);
    EXPECT_NEAR(e.out.actuator_force_N, fa, 1e-9) << "x = " << c.x;
    EXPECT_NEAR(e.out.force_gain_N_per_V, hs.gain(c.x), 1e-9);
    EXPECT_NEAR(e.ds[kDeformationRate], (-4500.0 * c.x + fa) / 80.0, 1e-10);
    EXPECT_NEAR(e.ds[kFilteredCommand], kTwoPi * 30.0 * (7.0 - c.uf), 1e-9);
  }
  // Saturation at ±F_max: 12 V·41 N/V = 492 N → 400 N; −20 V → −400 N.
  EXPECT_EQ(Rhs(plant, State(0.0, 0.0, 0.0, 0.0, 0.0, 12.0)).out.actuator_force_N, 400.0);
  EXPECT_EQ(Rhs(plant, State(0.0, 0.0, 0.0, 0.0, 0.0, -20.0)).out.actuator_force_N, -400.0);
  EXPECT_NEAR(Rhs(plant, State(0.0, 0.0, 0.0, 0.0, 0.0, 12.0)).ds[kDeformationRate], 5.0, 1e-12);
  // Just below the limit it is not clipped: 9.7 V·40.991 = 397.6 N.
  EXPECT_NEAR(Rhs(plant, State(0.0, 0.0, 0.0, 0.0, 0.0, 9.7)).out.actuator_force_N,
              9.7 * hs.gain(0.0), 1e-9);

  // Low-pass off (0 Hz): the delayed command drives the force directly, u_f does not move.
  PlantParams direct = p;
  direct.actuator.lowpass_hz = 0.0;
  const SeatPlant plant_direct(direct);
  const Eval d = Rhs(plant_direct, State(0.02, 0.0, 0.0, 0.0, 0.0, 3.0), -4.0);
  EXPECT_NEAR(d.out.actuator_force_N, -4.0 * hs.gain(0.02), 1e-9);
  EXPECT_EQ(d.ds[kFilteredCommand], 0.0);

  // Constant gain model: k_u(h0) at any stroke.
  PlantParams constant = p;
  constant.actuator.gain_model = ActuatorGainModel::kConstant;
  const Eval c = Rhs(SeatPlant(constant), State(0.035, 0.0, 0.0, 0.0, 0.0, 2.0));
  EXPECT_NEAR(c.out.actuator_force_N, 2.0 * hs.gain(0.0), 1e-9);
  // Base-hinge motor: factor 1 in eq. (36).
  PlantParams hinge = p;
  hinge.scissor.motor_at_centre_pivot = false;
  EXPECT_NEAR(Rhs(SeatPlant(hinge), State(0.0, 0.0, 0.0, 0.0, 0.0, 2.0)).out.actuator_force_N,
              hs.gain(0.0), 1e-9);
  // Disabled actuator: no force whatever the command and filter state.
  const Eval none = Rhs(SeatPlant(Bare()), State(0.0, 0.0, 0.0, 0.0, 0.0, 5.0), 5.0);
  EXPECT_EQ(none.out.actuator_force_N, 0.0);
  EXPECT_EQ(none.ds[kDeformationRate], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Friction (eq. 42): smooth f_c·tanh(ẋ/v_ε), or the Karnopp stick/slip machine.

TEST(PlantForces, SmoothCoulombFrictionByHand) {
  PlantParams p = Bare();
  p.friction.model = FrictionModel::kSmooth;  // f_c = 40 N, v_ε = 5 mm/s
  const SeatPlant plant(p);
  // ẋ = v_ε: 40·tanh(1) = 40·0.761594 = 30.4638 N; ẋ = −2 v_ε: −40·0.964028 = −38.5611 N.
  EXPECT_NEAR(Rhs(plant, State(0.0, 0.005)).out.friction_force_N, 30.4638, 1e-4);
  EXPECT_NEAR(Rhs(plant, State(0.0, -0.010)).out.friction_force_N, -38.5611, 1e-4);
  for (double v : {-0.3, -0.004, 0.0, 0.001, 0.02}) {
    const Eval e = Rhs(plant, State(0.005, v));
    const double ff = 40.0 * std::tanh(v / 0.005);
    EXPECT_NEAR(e.out.friction_force_N, ff, 1e-12) << "ẋ = " << v;
    EXPECT_NEAR(e.ds[kDeformationRate], (-22.5 - ff) / 80.0, 1e-12) << "ẋ = " << v;
  }
}

TEST(PlantForces, StickSlipHoldsUpToStaticFrictionAndSlipsAgainstMotion) {
  PlantParams p = Bare();
  p.friction.model = FrictionModel::kStickSlip;
  p.friction.static_ratio = 1.5;  // f_s = 60 N, f_c = 40 N
  const SeatPlant plant(p);
  ASSERT_TRUE(plant.uses_friction_modes());
  EXPECT_DOUBLE_EQ(plant.static_friction_N(), 60.0);
  const PlantState s = State(0.002, 0.0);  // spring 9 N down
  // Stuck with the floor at 0.5 m/s²: the friction carries all other forces, −9 − 80·0.5 =
  // −49 N; the seat moves with the floor (ẍ = 0, ẍ_s = 0.5), ẋ stays 0.
  Eval e = Rhs(plant, s, 0.0, 0.5, FrictionMode::kStick);
  EXPECT_NEAR(e.out.friction_force_N, -49.0, 1e-12);
  EXPECT_EQ(e.ds[kDeformation], 0.0);
  EXPECT_EQ(e.ds[kDeformationRate], 0.0);
  EXPECT_NEAR(e.out.seat_acceleration_m_per_s2, 0.5, 1e-15);
  EXPECT_NEAR(plant.StickingFrictionDemand(s, 0.0, Floor(0.5)), -49.0, 1e-12);
  EXPECT_EQ(plant.ModeAtRest(s, 0.0, Floor(0.5)), FrictionMode::kStick);  // 49 <= 60
  // Floor at 0.7 m/s²: −9 − 56 = −65 N exceeds f_s: slips downward (ẋ < 0).
  EXPECT_NEAR(plant.StickingFrictionDemand(s, 0.0, Floor(0.7)), -65.0, 1e-12);
  EXPECT_EQ(plant.ModeAtRest(s, 0.0, Floor(0.7)), FrictionMode::kSlipNegative);
  // Floor at −0.6: −9 + 48 = 39 N, held; at −0.9: −9 + 72 = 63 N, slips upward.
  EXPECT_EQ(plant.ModeAtRest(s, 0.0, Floor(-0.6)), FrictionMode::kStick);
  EXPECT_EQ(plant.ModeAtRest(s, 0.0, Floor(-0.9)), FrictionMode::kSlipPositive);
  // Stuck mode ignores a nonzero ẋ in the state (it is held at 0).
  e = Rhs(plant, State(0.002, 0.3), 0.0, 0.5, FrictionMode::kStick);
  EXPECT_EQ(e.ds[kDeformation], 0.0);
  EXPECT_NEAR(e.out.friction_force_N, -49.0, 1e-12);
  // Slipping: kinetic friction f_c opposes the mode's direction. Slip negative at ẋ = −0.1,
  // floor 0.7: m ẍ = −9 − (−40) − 80·0.7 → ẍ = (31 − 56)/80 = −0.3125.
  e = Rhs(plant, State(0.002, -0.1), 0.0, 0.7, FrictionMode::kSlipNegative);
  EXPECT_EQ(e.out.friction_force_N, -40.0);
  EXPECT_NEAR(e.ds[kDeformationRate], -0.3125, 1e-12);
  EXPECT_NEAR(e.ds[kDeformation], -0.1, 0.0);
  // Slip positive at ẋ = +0.1, floor −0.9: (−9 − 40 + 72)/80 = 0.2875.
  e = Rhs(plant, State(0.002, 0.1), 0.0, -0.9, FrictionMode::kSlipPositive);
  EXPECT_EQ(e.out.friction_force_N, 40.0);
  EXPECT_NEAR(e.ds[kDeformationRate], 0.2875, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Cushion (eq. 1): m_d ẍ_d = −k_d·y − c_d·ẏ, m_s ẍ_s = k_d·y + c_d·ẏ − F_k − ..., y = x_d − x_s.

TEST(PlantForces, TwoDofCushionAccelerationsByHand) {
  PlantParams p = Bare();
  p.driver_seat.rigid_driver = false;  // m_s = 15, m_d = 65, k_d = 5e4, c_d = 800
  const SeatPlant plant(p);
  // x = 10 mm, ẋ = 0.2, y = −3 mm, ẏ = 0.05, floor 1.2 m/s²:
  //   F_cushion = 5e4·(−0.003) + 800·0.05 = −150 + 40 = −110 N (pulls the seat down)
  //   ẍ_s = (−110 − 45)/15 = −10.3333 m/s², ẍ = ẍ_s − ẍ_b = −11.5333
  //   ẍ_d = +110/65 = 1.692308 m/s², ÿ = ẍ_d − ẍ_s = 12.025641
  const Eval e = Rhs(plant, State(0.010, 0.2, -0.003, 0.05), 0.0, 1.2);
  EXPECT_NEAR(e.out.cushion_force_N, -110.0, 1e-10);
  EXPECT_NEAR(e.out.seat_acceleration_m_per_s2, -155.0 / 15.0, 1e-10);
  EXPECT_NEAR(e.ds[kDeformationRate], -155.0 / 15.0 - 1.2, 1e-10);
  EXPECT_NEAR(e.out.driver_acceleration_m_per_s2, 110.0 / 65.0, 1e-10);
  EXPECT_NEAR(e.ds[kCushion], 0.05, 0.0);
  EXPECT_NEAR(e.ds[kCushionRate], 110.0 / 65.0 + 155.0 / 15.0, 1e-10);
  EXPECT_NEAR(e.ds[kDeformation], 0.2, 0.0);

  // Rigid driver: one mass m_s + m_d = 80 kg; the cushion state is ignored and frozen.
  const SeatPlant rigid(Bare());
  const Eval r = Rhs(rigid, State(0.010, 0.2, -0.003, 0.05), 0.0, 1.2);
  EXPECT_EQ(r.out.cushion_force_N, 0.0);
  EXPECT_NEAR(r.out.seat_acceleration_m_per_s2, -45.0 / 80.0, 1e-12);
  EXPECT_NEAR(r.out.driver_acceleration_m_per_s2, -45.0 / 80.0, 1e-12);
  EXPECT_NEAR(r.ds[kDeformationRate], -45.0 / 80.0 - 1.2, 1e-12);
  EXPECT_EQ(r.ds[kCushion], 0.0);
  EXPECT_EQ(r.ds[kCushionRate], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Everything on at once (the nominal plant): the sum of the hand-computed terms, with their signs.

TEST(PlantForces, NominalPlantSumsEveryTermWithItsSign) {
  PlantParams p;  // paper_nominal: 2-DOF, scissor, smooth friction, Bouc–Wen, 30 Hz low-pass
  p.suspension.c_viscous_N_s_per_m = 100.0;
  const SeatPlant plant(p);
  const HandScissor hs;
  // A state in contact with the upper stop, loading the gear and sliding up, actuator pushing.
  const double x = 0.0465, v = 0.12, y = 0.002, yd = -0.03, z = 0.003, uf = 4.0, ab = -2.0;
  const Eval e = Rhs(plant, State(x, v, y, yd, z, uf), 6.0, ab);
  const double f_el = hs.restoring(x);
  const double f_damp = 100.0 * v + 426.0 * v + 4000.0 * z;
  const double delta = x - 0.045;
  const double f_stop = 2e5 * delta + 2000.0 * std::min(1.0, delta / 0.002) * v;
  const double f_fric = 40.0 * std::tanh(v / 0.005);
  const double f_act = hs.gain(x) * uf;
  const double f_cush = 5e4 * y + 800.0 * yd;
  const double seat_acc = (f_cush - f_el - f_damp - f_stop - f_fric + f_act) / 15.0;
  const double driver_acc = -f_cush / 65.0;
  EXPECT_NEAR(e.out.elastic_force_N, f_el, 1e-9);
  EXPECT_NEAR(e.out.damping_force_N, f_damp, 1e-9);
  EXPECT_NEAR(e.out.end_stop_force_N, f_stop, 1e-9);
  EXPECT_NEAR(e.out.friction_force_N, f_fric, 1e-9);
  EXPECT_NEAR(e.out.actuator_force_N, f_act, 1e-9);
  EXPECT_NEAR(e.out.cushion_force_N, f_cush, 1e-9);
  EXPECT_NEAR(e.out.seat_acceleration_m_per_s2, seat_acc, 1e-9);
  EXPECT_NEAR(e.out.driver_acceleration_m_per_s2, driver_acc, 1e-9);
  EXPECT_NEAR(e.ds[kDeformation], v, 0.0);
  EXPECT_NEAR(e.ds[kDeformationRate], seat_acc - ab, 1e-9);
  EXPECT_NEAR(e.ds[kCushion], yd, 0.0);
  EXPECT_NEAR(e.ds[kCushionRate], driver_acc - seat_acc, 1e-9);
  EXPECT_NEAR(e.ds[kHysteresis], v - 150.0 * v * z - 50.0 * v * z, 1e-12);
  EXPECT_NEAR(e.ds[kFilteredCommand], kTwoPi * 30.0 * (6.0 - uf), 1e-9);
}

}  // namespace
}  // namespace activeseat
