// The time-varying actuation delays of cpp/sim/delay_profile.hpp (kSine, kUniformRandom) as the
// simulator delivers them. The delivered times are read back from the plant: the actuator's
// first-order low-pass u̇_f = ω·(u_delayed − u_f) is linear, so its state at the sample instants
// (F_a / k_u with a constant gain) fixes the instant at which the held command switched. The
// expected delays come from the profile's documented formula (sine) or from its documented
// distribution (uniform in [τ_min, τ]), never from the simulator's code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "plant/seat_plant.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

constexpr double kPi = 3.14159265358979323846;
// k_u(h0) = 2·i·k_T/√(L² − h0²) = 2·20·0.38/√(0.16 − 0.0225) (eq. 39, default scissor).
const double kGain = 2.0 * 20.0 * 0.38 / std::sqrt(0.16 - 0.0225);

class Rest final : public Excitation {
 public:
  explicit Rest(double t) : t_(t) {}
  PlatformMotion Evaluate(double) const noexcept override { return {}; }
  double duration_s() const noexcept override { return t_; }
  std::string name() const override { return "rest"; }

 private:
  double t_;
};

// u_k = command(k), k = t_k / T_s: a known, distinct command every sample.
class SequenceController final : public Controller {
 public:
  explicit SequenceController(double (*command)(long)) : command_(command) {}
  void Reset() noexcept override {}
  ControlOutput Step(const SensorSignals& s) noexcept override {
    ControlOutput o;
    o.command_V = command_(std::lround(s.time_s / s.sample_time_s));
    return o;
  }
  std::string name() const override { return "sequence"; }

 private:
  double (*command_)(long);
};

double Alternating(long k) { return k % 2 == 0 ? 1.0 : -1.0; }
double Ramp(long k) { return 0.001 * static_cast<double>(k + 1); }

// A calm linear plant whose actuator has a constant gain, a low-pass and no saturation in reach.
PlantParams ProbePlant(double lowpass_hz) {
  PlantParams p;
  p.driver_seat.rigid_driver = true;
  p.suspension.elastic_model = ElasticModel::kLinear;
  p.suspension.c_viscous_N_s_per_m = 600.0;
  p.bouc_wen.enabled = false;
  p.friction.model = FrictionModel::kOff;
  p.actuator.gain_model = ActuatorGainModel::kConstant;
  p.actuator.F_max_N = 1e6;
  p.actuator.lowpass_hz = lowpass_hz;
  return p;
}

SimulationResult RunProbe(const PlantParams& p, const DelayProfile& d, double Ts, double t_end,
                          double (*command)(long)) {
  const SeatPlant plant(p);
  Rest floor(t_end);
  SequenceController ctrl(command);
  SimulationOptions o;
  o.sample_time_s = Ts;
  o.substeps = 100;
  o.delay = d;
  SimulationResult r = Simulate(plant, floor, ctrl, o);
  EXPECT_EQ(r.status, SimulationStatus::kOk) << r.message;
  return r;
}

// With T_s > τ̄ every command arrives inside its own sample interval, so each interval holds one
// switch, from u_{k−1} to u_k at t_k + τ_k. With a = u_f(t_k), E = exp(−ω T_s):
//   u_f(t_{k+1}) = u_k + (u_{k−1} − u_k)·E·exp(ω τ_k) + (a − u_{k−1})·E,
// which is solved for τ_k here.
std::vector<double> RecoveredDelays(const SimulationResult& r, double Ts, double omega,
                                    double (*command)(long)) {
  std::vector<double> tau;
  const double E = std::exp(-omega * Ts);
  for (long k = 0; k + 1 < static_cast<long>(r.time.size()); ++k) {
    const double a = r.signals(k, kSigActuatorForce) / kGain;
    const double b = r.signals(k + 1, kSigActuatorForce) / kGain;
    const double prev = k == 0 ? 0.0 : command(k - 1), cur = command(k);
    tau.push_back(std::log((b - cur - (a - prev) * E) / ((prev - cur) * E)) / omega);
  }
  return tau;
}

TEST(DelayProfile, SineDelaysAreDeliveredAtTheProfileTimes) {
  // τ_k = τ − (τ − τ_min)·(1 + cos 2πf t_k)/2 (delay_profile.hpp), τ = the plant's τ̄ = 8 ms
  // (tau_s NaN), τ_min = 1.5 ms, f = 0.7 Hz; T_s = 20 ms > τ̄.
  PlantParams p = ProbePlant(10.0);
  p.actuator.tau_bar_s = 0.008;
  DelayProfile d;
  d.kind = DelayKind::kSine;
  d.tau_min_s = 0.0015;
  d.frequency_hz = 0.7;
  const double Ts = 0.02;
  const SimulationResult r = RunProbe(p, d, Ts, 6.0, Alternating);
  const std::vector<double> tau = RecoveredDelays(r, Ts, 2.0 * kPi * 10.0, Alternating);
  ASSERT_EQ(tau.size(), 300u);
  double worst = 0.0, lo = 1.0, hi = 0.0;
  for (size_t k = 0; k < tau.size(); ++k) {
    const double t = k * Ts;
    const double expected = 0.008 - 0.0065 * 0.5 * (1.0 + std::cos(2.0 * kPi * 0.7 * t));
    worst = std::max(worst, std::abs(tau[k] - expected));
    lo = std::min(lo, tau[k]);
    hi = std::max(hi, tau[k]);
  }
  EXPECT_LT(worst, 1e-7) << "largest error of a delivered time " << worst << " s";
  // The profile spans its whole range [τ_min, τ̄].
  EXPECT_NEAR(lo, 0.0015, 2e-5);
  EXPECT_NEAR(hi, 0.008, 2e-5);
}

TEST(DelayProfile, UniformRandomDelaysFillTheRangeIndependently) {
  PlantParams p = ProbePlant(10.0);
  DelayProfile d;
  d.kind = DelayKind::kUniformRandom;
  d.tau_s = 0.010;
  d.tau_min_s = 0.002;
  d.seed = 7;
  const double Ts = 0.02;
  const SimulationResult r = RunProbe(p, d, Ts, 40.0, Alternating);
  std::vector<double> tau = RecoveredDelays(r, Ts, 2.0 * kPi * 10.0, Alternating);
  const size_t n = tau.size();
  ASSERT_EQ(n, 2000u);
  // Every delivered delay lies in [τ_min, τ].
  for (size_t k = 0; k < n; ++k) {
    EXPECT_GE(tau[k], 0.002 - 1e-7) << "k = " << k;
    EXPECT_LE(tau[k], 0.010 + 1e-7) << "k = " << k;
  }
  // Mean (τ_min + τ)/2 = 6 ms, σ of the mean = 8 ms/√12/√2000 = 0.052 ms: within 4σ.
  double mean = 0.0;
  for (double t : tau) mean += t / n;
  EXPECT_NEAR(mean, 0.006, 4 * 0.008 / std::sqrt(12.0 * n));
  // Lag-1 autocorrelation of independent draws: |r| < 4/√n.
  double num = 0.0, den = 0.0;
  for (size_t k = 0; k < n; ++k) {
    den += (tau[k] - mean) * (tau[k] - mean);
    if (k + 1 < n) num += (tau[k] - mean) * (tau[k + 1] - mean);
  }
  EXPECT_LT(std::abs(num / den), 4.0 / std::sqrt(static_cast<double>(n)));
  // Kolmogorov–Smirnov distance to U(2 ms, 10 ms): below the 1 % critical value 1.63/√n.
  std::vector<double> sorted = tau;
  std::sort(sorted.begin(), sorted.end());
  double ks = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double F = std::clamp((sorted[i] - 0.002) / 0.008, 0.0, 1.0);
    ks = std::max({ks, std::abs(F - static_cast<double>(i) / n),
                   std::abs(F - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(ks, 1.63 / std::sqrt(static_cast<double>(n))) << "KS distance " << ks;
  // Reproducible: the same seed gives the same run; another seed another sequence.
  const SimulationResult again = RunProbe(p, d, Ts, 40.0, Alternating);
  // (The rho column is NaN for this controller, so compare the command path column by column.)
  EXPECT_TRUE(again.signals.col(kSigActuatorForce) == r.signals.col(kSigActuatorForce));
  EXPECT_TRUE(again.signals.col(kSigDelayedCommand) == r.signals.col(kSigDelayedCommand));
  d.seed = 8;
  const std::vector<double> other =
      RecoveredDelays(RunProbe(p, d, Ts, 40.0, Alternating), Ts, 2.0 * kPi * 10.0, Alternating);
  int same = 0;
  for (size_t k = 0; k < n; ++k) same += std::abs(other[k] - tau[k]) < 1e-6;
  EXPECT_LT(same, 20);
}

// At the usual rate (T_s = 2 ms, τ̄ = 10 ms) several commands are in flight. The held command at
// t_n is then the newest one that has arrived, u_J with J = max{j : t_j + τ_j <= t_n}: a command
// overtaken by a newer one that arrives earlier is never applied.
long ExpectedActive(const std::vector<double>& arrival, long n, double Ts) {
  long J = -1;
  for (long j = 0; j < n; ++j)
    if (arrival[j] <= n * Ts + 1e-12) J = j;
  return J;
}

TEST(DelayProfile, FastSineDelayHoldsTheNewestArrivedCommand) {
  // f = 40 Hz makes dτ/dt reach (τ − τ_min)·π·f = 1.13 > 1, so some commands are overtaken.
  PlantParams p = ProbePlant(25.0);
  DelayProfile d;
  d.kind = DelayKind::kSine;
  d.tau_s = 0.010;
  d.tau_min_s = 0.001;
  d.frequency_hz = 40.0;
  const double Ts = 0.002, omega = 2.0 * kPi * 25.0;
  const SimulationResult r = RunProbe(p, d, Ts, 2.0, Ramp);
  const long N = static_cast<long>(r.time.size());
  std::vector<double> arrival(N);
  for (long j = 0; j < N; ++j) {
    const double t = j * Ts;
    arrival[j] = t + 0.010 - 0.009 * 0.5 * (1.0 + std::cos(2.0 * kPi * 40.0 * t));
  }
  // A command is never applied when a newer one arrives no later (it is overtaken). The applied
  // ones, in arrival order, make the expected piecewise-constant input of the filter.
  std::vector<long> applied;
  long overtaken = 0;
  for (long j = 0; j < N; ++j) {
    bool stale = false;
    for (long i = j + 1; i < N && i * Ts <= arrival[j]; ++i)
      stale = stale || arrival[i] <= arrival[j];
    if (stale) {
      ++overtaken;
    } else {
      applied.push_back(j);
    }
  }
  long mismatches = 0;
  double uf = 0.0, u_held = 0.0, t = 0.0, worst_uf = 0.0;
  size_t e = 0;
  for (long n = 0; n < N; ++n) {
    // Exact filter from t to t_n through the applied arrivals in between.
    const double tn = n * Ts;
    for (; e < applied.size() && arrival[applied[e]] <= tn + 1e-12; ++e) {
      uf = u_held + (uf - u_held) * std::exp(-omega * (arrival[applied[e]] - t));
      t = arrival[applied[e]];
      u_held = Ramp(applied[e]);
    }
    uf = u_held + (uf - u_held) * std::exp(-omega * (tn - t));
    t = tn;
    worst_uf = std::max(worst_uf, std::abs(r.signals(n, kSigActuatorForce) / kGain - uf));
    const long J = ExpectedActive(arrival, n, Ts);
    const double expected = J < 0 ? 0.0 : Ramp(J);
    if (std::abs(r.signals(n, kSigDelayedCommand) - expected) > 1e-12) ++mismatches;
    EXPECT_EQ(expected, u_held) << "the two references disagree at n = " << n;
  }
  EXPECT_EQ(mismatches, 0) << "samples whose held command is not the newest arrived one";
  EXPECT_GT(overtaken, 10) << "the test should exercise overtaken (stale) commands";
  EXPECT_LT(worst_uf, 1e-7) << "filter state off by " << worst_uf << " V";
}

TEST(DelayProfile, UniformRandomDelayAtTheUsualRateStaysWithinItsBounds) {
  // Delays unknown but bounded: the held command at t_n was issued at most τ̄ + T_s before and at
  // least τ_min before; everything issued ≥ τ̄ before has arrived; the index never goes back.
  PlantParams p = ProbePlant(25.0);
  DelayProfile d;
  d.kind = DelayKind::kUniformRandom;
  d.tau_s = 0.010;
  d.tau_min_s = 0.003;
  d.seed = 3;
  const double Ts = 0.002;
  const SimulationResult r = RunProbe(p, d, Ts, 4.0, Ramp);
  long prev = -1, skipped = 0;
  for (long n = 1; n < static_cast<long>(r.time.size()); ++n) {
    const double u = r.signals(n, kSigDelayedCommand);
    const long J = u == 0.0 ? -1 : std::lround(u / 0.001) - 1;
    if (n >= 6) {
      // t_J >= t_n − τ̄ (5 samples): J >= n − 5; t_J + τ_min <= t_n: J <= n − 2.
      EXPECT_GE(J, n - 5) << "n = " << n;
      EXPECT_LE(J, n - 2) << "n = " << n;
    }
    EXPECT_GE(J, prev) << "n = " << n;
    skipped += J > prev + 1;
    prev = J;
  }
  EXPECT_GT(skipped, 50) << "random delays should overtake commands now and then";
}

}  // namespace
}  // namespace activeseat
