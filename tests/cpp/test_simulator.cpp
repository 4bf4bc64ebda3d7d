// Simulator tests against independent references: analytic frequency responses of the linear
// 1-DOF and 2-DOF plants, the analytic delayed step response, the CVODE reference integrator
// (a second method) and RK4's theoretical order.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <vector>

#include "common/config_error.hpp"
#include "plant/seat_plant.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "runtime/deformation_feedback_controller.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

using cd = std::complex<double>;

// x_b = Σ X_i sin(ω_i t): exact kinematics for the test (independent of the excitation module).
class SinesExcitation final : public Excitation {
 public:
  SinesExcitation(std::vector<double> f_hz, std::vector<double> amp_m, double duration)
      : f_(std::move(f_hz)), a_(std::move(amp_m)), T_(duration) {}
  PlatformMotion Evaluate(double t) const noexcept override {
    PlatformMotion m;
    for (size_t i = 0; i < f_.size(); ++i) {
      const double w = 2 * M_PI * f_[i];
      m.displacement_m += a_[i] * std::sin(w * t);
      m.velocity_m_per_s += a_[i] * w * std::cos(w * t);
      m.acceleration_m_per_s2 -= a_[i] * w * w * std::sin(w * t);
    }
    return m;
  }
  double duration_s() const noexcept override { return T_; }
  std::string name() const override { return "test sines"; }

 private:
  std::vector<double> f_, a_;
  double T_;
};

// Platform at rest.
class RestExcitation final : public Excitation {
 public:
  explicit RestExcitation(double T) : T_(T) {}
  PlatformMotion Evaluate(double) const noexcept override { return {}; }
  double duration_s() const noexcept override { return T_; }
  std::string name() const override { return "rest"; }

 private:
  double T_;
};

// Commands u0 from t >= t0 (sample-based), 0 before.
class StepController final : public Controller {
 public:
  StepController(double t0, double u0) : t0_(t0), u0_(u0) {}
  void Reset() noexcept override {}
  ControlOutput Step(const SensorSignals& s) noexcept override {
    ControlOutput o;
    o.command_V = s.time_s >= t0_ - 1e-12 ? u0_ : 0.0;
    return o;
  }
  std::string name() const override { return "step"; }

 private:
  double t0_, u0_;
};

// Complex amplitude of column `col` at frequency f over rows with t in [t0, t1) (single-bin DFT).
cd LockIn(const SimulationResult& r, int col, double f, double t0, double t1) {
  cd acc = 0.0;
  int n = 0;
  for (size_t i = 0; i < r.time.size(); ++i) {
    if (r.time[i] < t0 - 1e-9 || r.time[i] >= t1 - 1e-9) continue;
    acc += r.signals(i, col) * std::exp(cd(0.0, -2 * M_PI * f * r.time[i]));
    ++n;
  }
  return 2.0 * acc / static_cast<double>(n);
}

PlantParams LinearPlant(bool rigid) {
  PlantParams p;
  p.driver_seat.rigid_driver = rigid;
  p.suspension.elastic_model = ElasticModel::kLinear;
  p.suspension.c_viscous_N_s_per_m = 600.0;
  p.bouc_wen.enabled = false;
  p.friction.model = FrictionModel::kOff;
  p.actuator.enabled = false;
  return p;
}

// Driver-to-platform acceleration ratio over frequency against the analytic response.
void CheckTransmissibility(const PlantParams& p, const std::function<cd(double)>& analytic) {
  SeatPlant plant(p);
  PassiveController passive;
  for (double f : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0}) {
    const double a_amp = 1.5;                            // m/s²
    const double X = a_amp / std::pow(2 * M_PI * f, 2);  // platform displacement amplitude
    SinesExcitation exc({f}, {X}, 10.0);
    SimulationResult r = Simulate(plant, exc, passive);
    ASSERT_EQ(r.status, SimulationStatus::kOk) << r.message;
    const cd in = LockIn(r, kSigPlatformAcceleration, f, 6.0, 10.0);
    const cd out = LockIn(r, kSigDriverAcceleration, f, 6.0, 10.0);
    const double T_sim = std::abs(out / in);
    const double T_ref = std::abs(analytic(f));
    EXPECT_NEAR(T_sim / T_ref, 1.0, 0.01) << "f = " << f << " Hz";
    // Phase as well (same lock-in): within 1 degree.
    EXPECT_NEAR(std::arg(out / in / analytic(f)), 0.0, M_PI / 180) << "f = " << f << " Hz";
  }
}

TEST(Simulator, Linear1DofMatchesAnalyticTransmissibility) {
  // Eq. (2) with u = 0: T(s) = (c s + k)/(m s² + c s + k), m = m_d + m_s.
  const PlantParams p = LinearPlant(true);
  const double m = p.driver_seat.m_d_kg + p.driver_seat.m_s_kg, k = p.suspension.k_s_N_per_m,
               c = p.suspension.c_viscous_N_s_per_m;
  CheckTransmissibility(p, [&](double f) {
    const cd s(0.0, 2 * M_PI * f);
    return (c * s + k) / (m * s * s + c * s + k);
  });
}

TEST(Simulator, Linear2DofMatchesAnalyticTransmissibility) {
  // Eq. (1) linear, harmonic balance in absolute coordinates:
  // [−ω²m_s + K1 + K2, −K2; −K2, −ω²m_d + K2]·[X_s; X_d] = [K1·X_b; 0], K1 = k + jωc, K2 = k_d +
  // jωc_d.
  const PlantParams p = LinearPlant(false);
  const auto& d = p.driver_seat;
  const double k = p.suspension.k_s_N_per_m, c = p.suspension.c_viscous_N_s_per_m;
  CheckTransmissibility(p, [&](double f) {
    const double w = 2 * M_PI * f;
    const cd K1(k, w * c), K2(d.k_d_N_per_m, w * d.c_d_N_s_per_m);
    const cd a11 = -w * w * d.m_s_kg + K1 + K2, a12 = -K2, a22 = -w * w * d.m_d_kg + K2;
    const cd det = a11 * a22 - a12 * a12;
    return -a12 * K1 / det;  // X_d/X_b by Cramer's rule
  });
}

TEST(Simulator, DelayedStepResponseIsExact) {
  // Platform at rest, command step u0 at t0 = 0.1 s, delay τ = 7.3 ms (not a multiple of T_s), no
  // low-pass: x(t) is the step response of m ẍ + c ẋ + k x = k_u u0 starting at t0 + τ.
  PlantParams p = LinearPlant(true);
  p.actuator.enabled = true;
  p.actuator.lowpass_hz = 0.0;
  p.actuator.gain_model = ActuatorGainModel::kConstant;
  SeatPlant plant(p);
  RestExcitation exc(1.0);
  StepController ctrl(0.1, 2.0);
  SimulationOptions opt;
  opt.delay.tau_s = 0.0073;
  SimulationResult r = Simulate(plant, exc, ctrl, opt);
  ASSERT_EQ(r.status, SimulationStatus::kOk);
  const double m = 80.0, k = p.suspension.k_s_N_per_m, c = p.suspension.c_viscous_N_s_per_m;
  const double F = plant.ForceGain(0.0) * 2.0;
  const double wn = std::sqrt(k / m), z = c / (2 * std::sqrt(k * m)),
               wd = wn * std::sqrt(1 - z * z);
  const double ts = 0.1 + 0.0073;
  double worst = 0.0;
  for (size_t i = 0; i < r.time.size(); ++i) {
    const double t = r.time[i] - ts;
    const double x_ref =
        t <= 0 ? 0.0
               : F / k *
                     (1 - std::exp(-z * wn * t) *
                              (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
    worst = std::max(worst, std::abs(r.signals(i, kSigDeformation) - x_ref));
  }
  EXPECT_LT(worst, 1e-9 * F / k * 1e3) << "max error " << worst;
}

PlantParams NonlinearPlant(FrictionModel fm) {
  PlantParams p;  // scissor elastic force, Bouc–Wen, 30 Hz low-pass, k_u(h)
  p.friction.model = fm;
  return p;
}

SimulationResult RunNonlinear(const PlantParams& p, IntegratorKind kind, int substeps, double rtol,
                              double amp_scale = 1.0) {
  SeatPlant plant(p);
  SinesExcitation exc({1.3, 2.9, 6.1}, {0.012 * amp_scale, 0.004 * amp_scale, 0.0008 * amp_scale},
                      6.0);
  DeformationFeedbackParams cp;
  cp.k_x_V_per_m = 20.0;
  cp.k_xdot_V_s_per_m = -8.0;
  cp.k_skyhook_V_s_per_m = -15.0;
  DeformationFeedbackController ctrl(cp);
  SimulationOptions opt;
  opt.integrator = kind;
  opt.substeps = substeps;
  opt.rtol = rtol;
  opt.atol = rtol;
  opt.delay.tau_s = 0.0073;
  SimulationResult r = Simulate(plant, exc, ctrl, opt);
  EXPECT_EQ(r.status, SimulationStatus::kOk) << r.message;
  return r;
}

double RelativeError(const SimulationResult& a, const SimulationResult& b, int col) {
  double num = 0.0, den = 0.0;
  for (int i = 0; i < a.signals.rows(); ++i) {
    num = std::max(num, std::abs(a.signals(i, col) - b.signals(i, col)));
    den = std::max(den, std::abs(b.signals(i, col)));
  }
  return num / den;
}

TEST(Simulator, FastRk4AgreesWithCvodeOnNonlinearPlant) {
  for (FrictionModel fm : {FrictionModel::kSmooth, FrictionModel::kStickSlip}) {
    const PlantParams p = NonlinearPlant(fm);
    const SimulationResult rk = RunNonlinear(p, IntegratorKind::kFixedStepRk4, 8, 1e-9);
    const SimulationResult cv = RunNonlinear(p, IntegratorKind::kCvode, 8, 1e-11);
    ASSERT_EQ(rk.signals.rows(), cv.signals.rows());
    for (int col : {kSigDeformation, kSigDriverAcceleration, kSigSeatAcceleration,
                    kSigActuatorForce, kSigHysteresisState}) {
      EXPECT_LT(RelativeError(rk, cv, col), 1e-4)
          << SimulationSignalNames()[col] << " friction " << static_cast<int>(fm);
    }
    if (fm == FrictionModel::kStickSlip) {
      EXPECT_GT(cv.num_mode_switches, 4);  // the run does exercise stick and slip
      EXPECT_NEAR(static_cast<double>(rk.num_mode_switches), cv.num_mode_switches,
                  0.1 * cv.num_mode_switches + 2);
    }
  }
}

TEST(Simulator, FastRk4AgreesWithCvodeWithEndStopContact) {
  // Large platform motion drives the suspension into its bumps.
  const PlantParams p = NonlinearPlant(FrictionModel::kSmooth);
  const SimulationResult rk = RunNonlinear(p, IntegratorKind::kFixedStepRk4, 8, 1e-9, 4.0);
  const SimulationResult cv = RunNonlinear(p, IntegratorKind::kCvode, 8, 1e-11, 4.0);
  double fmax = 0.0;
  for (int i = 0; i < cv.signals.rows(); ++i)
    fmax = std::max(fmax, std::abs(cv.signals(i, kSigEndStopForce)));
  EXPECT_GT(fmax, 10.0) << "the test must reach the end stops";
  EXPECT_LT(RelativeError(rk, cv, kSigDeformation), 1e-4);
  EXPECT_LT(RelativeError(rk, cv, kSigDriverAcceleration), 1e-3);
}

TEST(Simulator, Rk4ConvergesAtFourthOrder) {
  // Every non-smooth point is a located event, so RK4 keeps order 4. The tanh friction has a
  // velocity scale v_ε = 5 mm/s, so the asymptotic regime starts near the default 8 substeps
  // (coarser steps give observed orders of about 3).
  const PlantParams p = NonlinearPlant(FrictionModel::kSmooth);
  const SimulationResult ref = RunNonlinear(p, IntegratorKind::kCvode, 8, 1e-12);
  std::vector<double> err;
  for (int n : {8, 16, 32}) {
    const SimulationResult r = RunNonlinear(p, IntegratorKind::kFixedStepRk4, n, 1e-9);
    err.push_back(RelativeError(r, ref, kSigDeformation));
  }
  for (size_t i = 0; i + 1 < err.size(); ++i) {
    const double order = std::log2(err[i] / err[i + 1]);
    EXPECT_GT(order, 3.5) << "errors " << err[i] << " -> " << err[i + 1];
    EXPECT_LT(order, 4.7) << "errors " << err[i] << " -> " << err[i + 1];
  }
}

TEST(Simulator, StickSlipHoldsWhileInertiaIsBelowStaticFriction) {
  // Rigid driver, m = 80 kg, f_c = 40 N: a platform acceleration amplitude of 0.4 m/s² needs at
  // most 32 N to carry the seat along, so the suspension never slips (x ≡ 0). At 0.8 m/s² it must.
  PlantParams p = LinearPlant(true);
  p.friction.model = FrictionModel::kStickSlip;
  p.friction.f_c_N = 40.0;
  SeatPlant plant(p);
  PassiveController passive;
  for (IntegratorKind kind : {IntegratorKind::kFixedStepRk4, IntegratorKind::kCvode}) {
    const double f = 2.0, w = 2 * M_PI * f;
    SinesExcitation small({f}, {0.4 / (w * w)}, 3.0);
    SimulationOptions opt;
    opt.integrator = kind;
    SimulationResult r = Simulate(plant, small, passive, opt);
    ASSERT_EQ(r.status, SimulationStatus::kOk) << r.message;
    EXPECT_EQ(r.signals.col(kSigDeformation).cwiseAbs().maxCoeff(), 0.0);
    SinesExcitation big({f}, {0.8 / (w * w)}, 3.0);
    r = Simulate(plant, big, passive, opt);
    ASSERT_EQ(r.status, SimulationStatus::kOk) << r.message;
    EXPECT_GT(r.signals.col(kSigDeformation).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_GT(r.num_mode_switches, 4);
  }
}

TEST(Simulator, BadOptionsNameTheField) {
  SeatPlant plant(PlantParams{});
  RestExcitation exc(1.0);
  PassiveController c;
  auto expect_field = [&](SimulationOptions o, const std::string& field) {
    try {
      Simulate(plant, exc, c, o);
      ADD_FAILURE() << "expected ConfigError for " << field;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  SimulationOptions o;
  o.sample_time_s = 0.0;
  expect_field(o, "sample_time_s");
  o = {};
  o.substeps = 0;
  expect_field(o, "substeps");
  o = {};
  o.max_step_s = 0.004;  // larger than the 2 ms sample period
  expect_field(o, "max_step_s");
  o = {};
  o.delay.tau_s = -0.001;
  expect_field(o, "delay.tau_s");
  o = {};
  o.t_end_s = -1.0;
  expect_field(o, "t_end_s");
  o = {};
  o.initial_state[kDeformation] = NAN;
  expect_field(o, "initial_state[0]");
}

TEST(Simulator, ControllerSampleTimeMustMatchTheSimulation) {
  // Issue 4: a controller discretised for another period is a configuration error, not a run
  // whose commands are silently zeroed by the controller's per-sample rate check.
  SeatPlant plant(PlantParams{});
  SinesExcitation exc({2.0}, {0.01}, 0.5);
  AdaptiveWeightedConfig cfg;
  cfg.K = {52.07, -23.94, -0.8065, 0.0047};  // the nominal design of the reference study
  cfg.sample_time_s = 0.001;
  cfg.enable_ramp_s = 0.0;
  AdaptiveWeightedController ctrl(cfg);
  EXPECT_EQ(ctrl.sample_time_s(), 0.001);
  SimulationOptions o;
  o.sample_time_s = 0.002;
  try {
    Simulate(plant, exc, ctrl, o);
    ADD_FAILURE() << "expected ConfigError for controller.sample_time_s";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "controller.sample_time_s") << e.what();
    const std::string what = e.what();
    EXPECT_NE(what.find("0.001"), std::string::npos) << what;
    EXPECT_NE(what.find("0.002"), std::string::npos) << what;
  }

  // Matching rates (exactly, and within the 1e-9 relative tolerance): the controller acts on
  // every sample, so no command is the kInvalidInput value 0 once the deformation is non-zero.
  for (double ts : {0.001, 0.001 * (1.0 + 1e-12)}) {
    o.sample_time_s = ts;
    const SimulationResult r = Simulate(plant, exc, ctrl, o);
    ASSERT_EQ(r.status, SimulationStatus::kOk) << r.message;
    int zero_commands = 0;
    for (Eigen::Index i = 1; i + 1 < r.signals.rows(); ++i)
      zero_commands += r.signals(i, kSigCommand) == 0.0 && r.signals(i, kSigDeformation) != 0.0;
    EXPECT_EQ(zero_commands, 0) << "T_s = " << ts;
    EXPECT_GT(r.signals.col(kSigCommand).cwiseAbs().maxCoeff(), 0.0);
  }

  // A controller that works at any rate (NaN, the default) runs at any sample period.
  DeformationFeedbackController any_rate(DeformationFeedbackParams{});
  EXPECT_TRUE(std::isnan(any_rate.sample_time_s()));
  for (double ts : {0.001, 0.002, 0.005}) {
    o.sample_time_s = ts;
    EXPECT_EQ(Simulate(plant, exc, any_rate, o).status, SimulationStatus::kOk) << ts;
  }
}

TEST(Simulator, DivergenceIsAStatusNotACrash) {
  // No end stops and a huge platform motion: the suspension leaves the scissor geometry.
  PlantParams p;
  p.end_stop.k_stop_N_per_m = 0.0;
  p.end_stop.c_stop_N_s_per_m = 0.0;
  SeatPlant plant(p);
  SinesExcitation exc({1.0}, {0.6}, 5.0);
  PassiveController c;
  const SimulationResult r = Simulate(plant, exc, c);
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_NE(r.message.find("deformation"), std::string::npos);
  EXPECT_LT(r.simulated_time_s, 5.0);
  EXPECT_EQ(static_cast<size_t>(r.signals.rows()), r.time.size());
}

}  // namespace
}  // namespace activeseat
