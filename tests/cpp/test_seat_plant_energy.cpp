// Energy checks of the plant as the library integrates it. A conservative configuration (no
// damping, no friction, no actuator) keeps its mechanical energy, written out by hand from the
// potentials of the spring (k_s·x²/2, or the closed-form integral of eq. 40), of the end-stop
// spring (k_stop·δ²/2) and of the cushion; with one damping element on, the energy lost equals
// ∫F·v of that element, integrated from the recorded signals. The force law of every element is
// checked term by term in test_seat_plant_forces.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "plant/seat_plant.hpp"
#include "sim/plant_integrator.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

class Rest final : public Excitation {
 public:
  explicit Rest(double t) : t_(t) {}
  PlatformMotion Evaluate(double) const noexcept override { return {}; }
  double duration_s() const noexcept override { return t_; }
  std::string name() const override { return "rest"; }

 private:
  double t_;
};

PlantParams Conservative(bool rigid, ElasticModel elastic) {
  PlantParams p;
  p.driver_seat.rigid_driver = rigid;
  p.suspension.elastic_model = elastic;
  p.suspension.c_viscous_N_s_per_m = 0.0;
  p.bouc_wen.enabled = false;
  p.friction.model = FrictionModel::kOff;
  p.actuator.enabled = false;
  p.end_stop.c_stop_N_s_per_m = 0.0;  // the end stop is then a pure (one-sided) spring
  return p;
}

// Potential of the suspension spring, U(x) = ∫_0^x F_k dx', by hand. For the scissor (eq. 40),
// with s(h) = √(L² − h²) and ds/dh = −h/s: ∫F_up dh = −F_sp0·s + k_h·(h²/2 + s0·s), so
// U = F_up(h0)·x − [−F_sp0·s + k_h·(h²/2 + s0·s)] from h0 to h0 + x.
double SpringPotential(const PlantParams& p, double x) {
  if (p.suspension.elastic_model == ElasticModel::kLinear)
    return 0.5 * p.suspension.k_s_N_per_m * x * x;
  const double L = p.scissor.arm_length_m, h0 = p.scissor.h0_m, kh = p.scissor.k_h_N_per_m;
  const double F0 = p.scissor.preload_N;
  auto s = [&](double h) { return std::sqrt(L * L - h * h); };
  const double s0 = s(h0);
  const double up0 = F0 * h0 / s0;
  auto G = [&](double h) { return -F0 * s(h) + kh * (0.5 * h * h + s0 * s(h)); };
  return up0 * x - (G(h0 + x) - G(h0));
}

double StopPotential(const PlantParams& p, double x) {
  const double d = std::abs(x) - (p.end_stop.x_max_m + p.end_stop.clearance_m);
  return d > 0.0 ? 0.5 * p.end_stop.k_stop_N_per_m * d * d : 0.0;
}

// Mechanical energy of a rigid-driver plant with the floor at rest (x_s = x): kinetic energy of
// m_s + m_d plus the spring potential; the end-stop potential only when `with_stop`.
double RigidEnergy(const PlantParams& p, double x, double v, bool with_stop) {
  const double m = p.driver_seat.m_s_kg + p.driver_seat.m_d_kg;
  return 0.5 * m * v * v + SpringPotential(p, x) + (with_stop ? StopPotential(p, x) : 0.0);
}

SimulationResult Free(const PlantParams& p, double x0, double t_end, IntegratorKind kind) {
  const SeatPlant plant(p);
  Rest floor(t_end);
  PassiveController passive;
  SimulationOptions o;
  o.sample_time_s = 0.0005;
  o.integrator = kind;
  o.rtol = 1e-11;
  o.atol = 1e-12;
  o.initial_state[kDeformation] = x0;
  SimulationResult r = Simulate(plant, floor, passive, o);
  EXPECT_EQ(r.status, SimulationStatus::kOk) << r.message;
  return r;
}

TEST(PlantEnergy, RigidScissorWithEndStopSpringConservesEnergy) {
  // Released from 50 mm (5 mm into the upper bump): it bounces between both stops forever.
  const PlantParams p = Conservative(true, ElasticModel::kScissor);
  for (IntegratorKind kind : {IntegratorKind::kFixedStepRk4, IntegratorKind::kCvode}) {
    const SimulationResult r = Free(p, 0.05, 3.0, kind);
    const double e0 = RigidEnergy(p, 0.05, 0.0, true);
    // About 0.5·2e5·0.005² = 2.5 J in the bump plus ≈ 6 J in the scissor spring.
    ASSERT_GT(e0, 7.0);
    double worst = 0.0, x_min = 0.0, stop_min = 0.0;
    for (int i = 0; i < r.signals.rows(); ++i) {
      const double x = r.signals(i, kSigDeformation), v = r.signals(i, kSigDeformationRate);
      worst = std::max(worst, std::abs(RigidEnergy(p, x, v, true) - e0));
      x_min = std::min(x_min, x);
      stop_min = std::min(stop_min, r.signals(i, kSigEndStopForce));
    }
    EXPECT_LT(worst, 1e-6 * e0) << r.integrator << ": energy drift " << worst << " J";
    // It really reaches the lower bump (a one-sided spring stores energy on both sides).
    EXPECT_LT(x_min, -0.045) << r.integrator;
    EXPECT_LT(stop_min, -100.0) << r.integrator;
  }
}

TEST(PlantEnergy, LinearSpringWithoutContactConservesEnergy) {
  const PlantParams p = Conservative(true, ElasticModel::kLinear);
  const SimulationResult r = Free(p, 0.03, 4.0, IntegratorKind::kFixedStepRk4);
  const double e0 = RigidEnergy(p, 0.03, 0.0, false);  // 0.5·4500·0.03² = 2.025 J
  EXPECT_NEAR(e0, 2.025, 1e-12);
  double worst = 0.0;
  for (int i = 0; i < r.signals.rows(); ++i)
    worst = std::max(worst, std::abs(RigidEnergy(p, r.signals(i, kSigDeformation),
                                                 r.signals(i, kSigDeformationRate), true) -
                                     e0));
  EXPECT_LT(worst, 1e-9 * e0);
}

// Integrates a 2-DOF plant with the library's integrator (the simulator does not record ẏ) and
// returns the state every `dt`.
std::vector<PlantState> Trajectory(const PlantParams& p, const PlantState& s0, double t_end,
                                   double dt) {
  const SeatPlant plant(p);
  Rest floor(t_end);
  SimulationOptions o;
  o.sample_time_s = dt;
  std::unique_ptr<PlantIntegrator> integ = MakeIntegrator(plant, floor, o);
  integ->Reset(0.0, s0, FrictionMode::kSlipPositive);
  std::vector<PlantState> out{s0};
  const long n = std::lround(t_end / dt);
  for (long k = 1; k <= n; ++k) {
    EXPECT_TRUE(integ->Advance(k * dt, 0.0)) << integ->message();
    out.push_back(integ->state());
  }
  return out;
}

// ½ m_s ẋ_s² + ½ m_d ẋ_d² + U(x) + ½ k_d y² (+ stop), floor at rest: ẋ_s = ẋ, ẋ_d = ẋ + ẏ.
double TwoDofEnergy(const PlantParams& p, const PlantState& s) {
  const auto& d = p.driver_seat;
  const double vs = s[kDeformationRate], vd = s[kDeformationRate] + s[kCushionRate];
  return 0.5 * d.m_s_kg * vs * vs + 0.5 * d.m_d_kg * vd * vd + SpringPotential(p, s[kDeformation]) +
         0.5 * d.k_d_N_per_m * s[kCushion] * s[kCushion] + StopPotential(p, s[kDeformation]);
}

TEST(PlantEnergy, TwoDofDriverConservesEnergyAndCushionDamperDissipatesItsPower) {
  PlantParams p = Conservative(false, ElasticModel::kScissor);
  p.driver_seat.c_d_N_s_per_m = 0.0;
  const PlantState s0{0.02, 0.0, -0.004, 0.0, 0.0, 0.0};
  const double dt = 0.0005;
  std::vector<PlantState> traj = Trajectory(p, s0, 3.0, dt);
  const double e0 = TwoDofEnergy(p, s0);
  double worst = 0.0, y_peak = 0.0;
  for (const PlantState& s : traj) {
    worst = std::max(worst, std::abs(TwoDofEnergy(p, s) - e0));
    y_peak = std::max(y_peak, std::abs(s[kCushion]));
  }
  EXPECT_LT(worst, 1e-6 * e0) << "drift " << worst << " J of " << e0;
  EXPECT_GT(y_peak, 0.003);  // the cushion mode is excited, not only the suspension

  // Cushion damper on: lost energy = ∫ c_d·ẏ² dt (its force times its velocity).
  p.driver_seat.c_d_N_s_per_m = 800.0;
  traj = Trajectory(p, s0, 3.0, dt);
  double work = 0.0;
  for (size_t i = 1; i < traj.size(); ++i) {
    const double a = 800.0 * traj[i - 1][kCushionRate] * traj[i - 1][kCushionRate];
    const double b = 800.0 * traj[i][kCushionRate] * traj[i][kCushionRate];
    work += 0.5 * (a + b) * dt;
  }
  const double lost = e0 - TwoDofEnergy(p, traj.back());
  EXPECT_GT(lost, 0.1 * e0);
  EXPECT_NEAR(lost, work, 2e-4 * e0) << "lost " << lost << " J, ∫F·v " << work << " J";
}

// One damping element on; E(0) − E(T) (spring and kinetic energy, by hand) against the trapezoid
// ∫F·v dt of the element's recorded force and the recorded deformation rate.
struct Element {
  std::string name;
  std::function<void(PlantParams*)> enable;
  int force_signal;
  bool dissipative;  // Bouc–Wen stores energy in z too, so only the balance is asserted
};

TEST(PlantEnergy, EnergyLostEqualsWorkOfTheOneDampingElement) {
  const Element elements[] = {
      {"viscous damper", [](PlantParams* p) { p->suspension.c_viscous_N_s_per_m = 300.0; },
       kSigDampingForce, true},
      {"Bouc–Wen gear", [](PlantParams* p) { p->bouc_wen.enabled = true; }, kSigDampingForce,
       false},
      {"smooth friction", [](PlantParams* p) { p->friction.model = FrictionModel::kSmooth; },
       kSigFrictionForce, true},
      {"end-stop damper", [](PlantParams* p) { p->end_stop.c_stop_N_s_per_m = 2000.0; },
       kSigEndStopForce, true},
  };
  for (const Element& el : elements) {
    PlantParams p = Conservative(true, ElasticModel::kScissor);
    el.enable(&p);
    // From 52 mm: 7 mm into the upper bump, so the end stop takes part in every run.
    const SimulationResult r = Free(p, 0.052, 2.0, IntegratorKind::kFixedStepRk4);
    const double dt = r.time[1] - r.time[0];
    double work = 0.0;
    // The end-stop spring is part of the end-stop element; for the others it is conservative
    // and goes into the energy.
    const bool stop_is_element = el.force_signal == kSigEndStopForce;
    for (int i = 1; i < r.signals.rows(); ++i) {
      auto power = [&](int row) {
        return r.signals(row, el.force_signal) * r.signals(row, kSigDeformationRate);
      };
      work += 0.5 * (power(i - 1) + power(i)) * dt;
    }
    const int last = r.signals.rows() - 1;
    const double e0 = RigidEnergy(p, 0.052, 0.0, !stop_is_element);
    const double e1 = RigidEnergy(p, r.signals(last, kSigDeformation),
                                  r.signals(last, kSigDeformationRate), !stop_is_element);
    const double lost = e0 - e1;
    EXPECT_NEAR(lost, work, 2e-3 * std::abs(lost) + 1e-6)
        << el.name << ": lost " << lost << " J, ∫F·v " << work << " J";
    EXPECT_GT(std::abs(lost), 0.05 * e0) << el.name << " should take out real energy";
    if (el.dissipative) EXPECT_GT(lost, 0.0) << el.name;
  }
}

TEST(PlantEnergy, ViscousDissipationIsTheIntegralOfCTimesVelocitySquared) {
  // The same balance with the element force written by hand: ∫ c·ẋ² dt.
  PlantParams p = Conservative(true, ElasticModel::kLinear);
  p.suspension.c_viscous_N_s_per_m = 300.0;
  const SimulationResult r = Free(p, 0.03, 3.0, IntegratorKind::kFixedStepRk4);
  const double dt = r.time[1] - r.time[0];
  double work = 0.0;
  for (int i = 1; i < r.signals.rows(); ++i) {
    const double a = r.signals(i - 1, kSigDeformationRate), b = r.signals(i, kSigDeformationRate);
    work += 0.5 * 300.0 * (a * a + b * b) * dt;
  }
  const int last = r.signals.rows() - 1;
  const double lost = 2.025 - RigidEnergy(p, r.signals(last, kSigDeformation),
                                          r.signals(last, kSigDeformationRate), false);
  EXPECT_NEAR(lost, work, 1e-4 * lost);
  // ζ = 300/(2√(4500·80)) = 0.25: after 3 s (≈ 3.6 periods) nearly all of 2.025 J is gone.
  EXPECT_GT(lost, 0.99 * 2.025);
}

}  // namespace
}  // namespace activeseat
