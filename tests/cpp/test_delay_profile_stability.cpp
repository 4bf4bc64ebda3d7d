// Theorem 1 certifies the shipped gain (data/controllers/default.toml, level 1, τ̄ = 10 ms) for
// every delay τ(t) in [0, τ̄], not only for a constant one. A small search over admissible
// patterns (constant, square waves between 0 and τ̄ at several periods, the simulator's sine and
// uniform-random profiles) looks for the worst one; the closed loop must stay stable under all of
// them: after a resonant burst of floor motion it comes back to rest. A destabilising gain is
// run through the same check, so the check is known to fail when it should.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "controller_files/controller_file.hpp"
#include "plant/seat_plant.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kData = ACTIVESEAT_DATA_DIR;

// x_b = X·sin²(πt/T1)·sin(ωt) for t < T1, then rest: a windowed burst near the seat resonance,
// with exact derivatives (product rule).
class Burst final : public Excitation {
 public:
  Burst(double f_hz, double acc_amp, double T1, double T)
      : w_(2 * kPi * f_hz), X_(acc_amp / (w_ * w_)), a_(kPi / T1), T1_(T1), T_(T) {}
  PlatformMotion Evaluate(double t) const noexcept override {
    PlatformMotion m;
    if (t <= 0.0 || t >= T1_) return m;
    const double s = std::sin(a_ * t), win = s * s, dwin = a_ * std::sin(2 * a_ * t),
                 ddwin = 2 * a_ * a_ * std::cos(2 * a_ * t);
    const double sn = std::sin(w_ * t), cs = std::cos(w_ * t);
    m.displacement_m = X_ * win * sn;
    m.velocity_m_per_s = X_ * (dwin * sn + win * w_ * cs);
    m.acceleration_m_per_s2 = X_ * (ddwin * sn + 2 * dwin * w_ * cs - win * w_ * w_ * sn);
    return m;
  }
  double duration_s() const noexcept override { return T_; }
  std::string name() const override { return "burst"; }

 private:
  double w_, X_, a_, T1_, T_;
};

// Delays the inner controller's commands by m(k) whole samples, 0 <= m(k)·T_s <= τ̄, with the
// simulator's semantics: the held command is the newest one that has arrived.
class SampleDelayed final : public Controller {
 public:
  SampleDelayed(Controller* inner, std::function<int(long)> samples)
      : inner_(inner), samples_(std::move(samples)) {}
  void Reset() noexcept override {
    inner_->Reset();
    k_ = 0;
    held_ = {};
    for (auto& e : ring_) e = {-1, 0.0, -1};
  }
  ControlOutput Step(const SensorSignals& s) noexcept override {
    const ControlOutput out = inner_->Step(s);
    ring_[k_ % ring_.size()] = {k_ + samples_(k_), out.command_V, k_};
    long best = -1;
    for (const Entry& e : ring_)
      if (e.index >= 0 && e.arrival <= k_ && e.index > best) {
        best = e.index;
        held_.command_V = e.u;
      }
    held_.rho = out.rho;
    ++k_;
    return held_;
  }
  std::string name() const override { return "sample-delayed " + inner_->name(); }
  double sample_time_s() const noexcept override { return inner_->sample_time_s(); }

 private:
  struct Entry {
    long arrival;
    double u;
    long index;
  };
  Controller* inner_;
  std::function<int(long)> samples_;
  long k_ = 0;
  ControlOutput held_;
  std::array<Entry, 8> ring_{};
};

struct Pattern {
  std::string name;
  std::function<int(long)> samples;  // whole-sample delay (sim delay 0), or null
  DelayProfile profile;              // used when `samples` is null
};

std::vector<Pattern> Candidates(double tau_bar, double Ts) {
  const int m_max = static_cast<int>(std::lround(tau_bar / Ts));  // 5 samples = 10 ms
  std::vector<Pattern> c;
  DelayProfile none;
  none.tau_s = 0.0;
  c.push_back({"constant 0", [](long) { return 0; }, none});
  c.push_back({"constant tau_bar", [m_max](long) { return m_max; }, none});
  for (int half : {1, 2, 3, 5, 8, 13, 25, 50, 125}) {
    c.push_back({"square 0/tau_bar, half-period " + std::to_string(half) + " samples",
                 [half, m_max](long k) { return (k / half) % 2 == 0 ? m_max : 0; }, none});
  }
  for (double f : {0.5, 3.0, 12.0, 40.0}) {
    DelayProfile d;
    d.kind = DelayKind::kSine;
    d.tau_s = tau_bar;
    d.tau_min_s = 0.0;
    d.frequency_hz = f;
    c.push_back({"sine " + std::to_string(f) + " Hz", nullptr, d});
  }
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    DelayProfile d;
    d.kind = DelayKind::kUniformRandom;
    d.tau_s = tau_bar;
    d.tau_min_s = 0.0;
    d.seed = seed;
    c.push_back({"uniform random seed " + std::to_string(seed), nullptr, d});
  }
  return c;
}

// Residual ratio: the motion left in the last second (half the peak-to-peak of x; the floor has
// been at rest for 4 s) over the peak |x| during the burst. A stable loop comes to rest (with
// Coulomb friction it may stick at a small offset, which is rest, not motion); an unstable one
// keeps or grows its motion.
struct Outcome {
  double residual = INFINITY;
  double peak_x = 0.0;
  bool ok = false;
};

Outcome RunLoop(const PlantParams& p, const AdaptiveWeightedConfig& cfg, const Pattern& pat) {
  const SeatPlant plant(p);
  const double T1 = 3.0, T = 8.0;
  Burst floor(1.4, 1.5, T1, T);
  AdaptiveWeightedController ctrl(cfg);
  SampleDelayed delayed(&ctrl, pat.samples);
  SimulationOptions o;
  o.sample_time_s = cfg.sample_time_s;
  o.delay = pat.profile;
  Controller& used = pat.samples ? static_cast<Controller&>(delayed) : ctrl;
  const SimulationResult r = Simulate(plant, floor, used, o);
  Outcome out;
  out.ok = r.status == SimulationStatus::kOk;
  double late_lo = INFINITY, late_hi = -INFINITY;
  for (size_t i = 0; i < r.time.size(); ++i) {
    const double x = r.signals(i, kSigDeformation);
    if (r.time[i] <= T1) out.peak_x = std::max(out.peak_x, std::abs(x));
    if (r.time[i] >= T - 1.0) {
      late_lo = std::min(late_lo, x);
      late_hi = std::max(late_hi, x);
    }
  }
  out.residual = out.ok && out.peak_x > 0.0 ? 0.5 * (late_hi - late_lo) / out.peak_x : INFINITY;
  return out;
}

// The plant of Theorem 1's hypotheses: the 1-DOF design model (eq. 2) with m = 80 kg, k_s, c_s
// as the spec's vertices, the scissor gain k_u(h) (inside the spec's k_u interval), no low-pass.
PlantParams DesignModelPlant() {
  PlantParams p;
  p.driver_seat.rigid_driver = true;
  p.suspension.elastic_model = ElasticModel::kLinear;
  p.suspension.c_viscous_N_s_per_m = 426.0;
  p.bouc_wen.enabled = false;
  p.friction.model = FrictionModel::kOff;
  p.actuator.lowpass_hz = 0.0;
  return p;
}

TEST(DelayProfileStability, CertifiedGainStaysStableUnderTheWorstDelayPattern) {
  const ControllerFile file = LoadControllerFile(kData + "/controllers/default.toml");
  ASSERT_GE(file.certificate.highest_level, 1);
  const double tau_bar = file.certificate.level1.tau_bar_s;
  ASSERT_NEAR(tau_bar, 0.010, 1e-12);
  const double Ts = file.controller.sample_time_s;
  const PlantParams plants[] = {DesignModelPlant(),
                                LoadPlantParams(kData + "/params/paper_nominal.toml")};
  const char* plant_names[] = {"design model", "paper_nominal"};
  for (int pi = 0; pi < 2; ++pi) {
    double worst = 0.0;
    std::string worst_name;
    // Theorem 1 is about the linear law u = K·ξ. The shipped friction compensation (a tanh of ẋ
    // that cancels the scissor's Coulomb friction) has nothing to cancel on the friction-free
    // design model, where it would be a small negative damping near rest; it stays on for the
    // nonlinear plant that has the friction.
    AdaptiveWeightedConfig cfg = file.controller;
    if (pi == 0) cfg.friction_compensation_V = 0.0;
    for (const Pattern& pat : Candidates(tau_bar, Ts)) {
      const Outcome o = RunLoop(plants[pi], cfg, pat);
      ASSERT_TRUE(o.ok) << plant_names[pi] << ", " << pat.name;
      ASSERT_GT(o.peak_x, 0.005) << "the burst should move the seat";
      if (o.residual > worst) {
        worst = o.residual;
        worst_name = pat.name;
      }
    }
    std::cout << "[ worst τ(t) ] " << plant_names[pi] << ": " << worst_name
              << ", residual peak |x| ratio " << worst << "\n";
    // After 4 s at rest the motion left is below 1 % of the burst's peak under every pattern.
    EXPECT_LT(worst, 0.01) << plant_names[pi] << ": worst pattern " << worst_name;
  }
}

TEST(DelayProfileStability, TheCheckFailsForADestabilisingGain) {
  // K = [0, 60, 0, 0]: u = 60·ẋ pushes along the motion (negative damping of ≈ 2.5 kN·s/m);
  // with the same patterns the motion never dies out.
  ControllerFile file = LoadControllerFile(kData + "/controllers/default.toml");
  file.controller.K = {0.0, 60.0, 0.0, 0.0};
  const std::vector<Pattern> c = Candidates(0.010, file.controller.sample_time_s);
  for (const Pattern& pat : {c[0], c[1], c[4]}) {
    const Outcome o = RunLoop(DesignModelPlant(), file.controller, pat);
    EXPECT_GT(o.residual, 0.5) << pat.name;
  }
}

}  // namespace
}  // namespace activeseat
