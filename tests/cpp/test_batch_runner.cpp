// Batch runner and streaming metrics against independent second paths: the streaming
// accumulators against the record functions of vibration_metrics.hpp on the same signals, the
// sink simulation against the recording one, and the streamed run metrics against Simulate()
// followed by the record metrics on the stored driven signals.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/config_error.hpp"
#include "metrics/streaming_metrics.hpp"
#include "metrics/vibration_metrics.hpp"
#include "plant/random_excitation.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "sim/batch_runner.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

std::vector<double> Noise(std::size_t n, unsigned seed) {
  std::mt19937 g(seed);
  std::normal_distribution<double> d(0.0, 1.3);
  std::vector<double> x(n);
  for (double& v : x) v = d(g);
  return x;
}

TEST(StreamingMetrics, EqualTheRecordFunctionsOnTheSameSignal) {
  const double fs = 500.0;
  const std::vector<double> a = Noise(20000, 3), b = Noise(20000, 4);
  StreamingWeightedStats wa(Weighting::kWk, fs), wb(Weighting::kWk, fs);
  StreamingStats plain;
  for (std::size_t i = 0; i < a.size(); ++i) {
    wa.Add(a[i]);
    wb.Add(b[i]);
    plain.Add(a[i]);
  }
  const std::vector<double> aw = ApplyWeighting(a, fs, Weighting::kWk);
  // Same operations in the same order: equal to the last bit.
  EXPECT_EQ(wa.Rms(), WeightedRms(a, fs));
  EXPECT_EQ(wa.Vdv(), Vdv(aw, fs));
  EXPECT_EQ(wa.Peak(), Peak(aw));
  EXPECT_EQ(wb.Rms() / wa.Rms(), Seat(a, b, fs));
  EXPECT_EQ(plain.Rms(), Rms(a));
  EXPECT_EQ(plain.Peak(), Peak(a));
  EXPECT_EQ(wa.count(), a.size());
  // And independently of the library: Gaussian noise has VDV/(a_w T^¼) = 3^¼ (ISO 2631-1 6.3.3).
  const double ratio = wa.Vdv() / (wa.Rms() * std::pow(a.size() / fs, 0.25));
  EXPECT_NEAR(ratio, std::pow(3.0, 0.25), 0.03);
}

// Records every sample the simulator hands over.
class VectorSink final : public SampleSink {
 public:
  void Record(double t, const double* v) noexcept override {
    t_.push_back(t);
    v_.insert(v_.end(), v, v + kNumSimulationSignals);
  }
  std::vector<double> t_, v_;
};

AdaptiveWeightedConfig TestDesign() {
  AdaptiveWeightedConfig cfg;
  cfg.K = {52.07, -23.94, -0.8065, 0.0047};  // the nominal design of the reference study
  cfg.sample_time_s = 0.002;
  return cfg;
}

std::shared_ptr<const Excitation> Random(double rms, double duration, std::uint64_t seed) {
  BandLimitedRandomParams p;
  p.rms_acceleration_m_per_s2 = rms;
  p.duration_s = duration;
  p.seed = seed;
  return std::make_shared<BandLimitedRandomExcitation>(p);
}

TEST(BatchRunner, SinkSimulationHandsOverExactlyTheRecordedSamples) {
  SeatPlant plant(PlantParams{});
  const auto exc = Random(1.5, 3.0, 5);
  AdaptiveWeightedController c1(TestDesign()), c2(TestDesign());
  SimulationOptions o;
  o.t_end_s = 4.0;
  const SimulationResult full = Simulate(plant, *exc, c1, o);
  VectorSink sink;
  const SimulationResult streamed = Simulate(plant, *exc, c2, o, &sink);
  ASSERT_EQ(full.status, SimulationStatus::kOk);
  ASSERT_EQ(streamed.status, SimulationStatus::kOk);
  EXPECT_TRUE(streamed.time.empty());
  ASSERT_EQ(sink.t_.size(), full.time.size());
  for (std::size_t k = 0; k < full.time.size(); ++k) {
    ASSERT_EQ(sink.t_[k], full.time[k]);
    for (int i = 0; i < kNumSimulationSignals; ++i) {
      const double a = sink.v_[k * kNumSimulationSignals + i], b = full.signals(k, i);
      ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << k << " " << i;  // rho: NaN at end
    }
  }
  EXPECT_EQ(streamed.num_steps, full.num_steps);
  EXPECT_EQ(streamed.num_rhs_evals, full.num_rhs_evals);
}

std::vector<double> Column(const SimulationResult& r, int col, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = r.signals(k, col);
  return v;
}

// The run metrics recomputed from the stored signals with the record functions.
void ExpectMatchesRecord(const BatchRun& run, const RunMetrics& m) {
  const SeatPlant plant(run.plant);
  PassiveController passive;
  std::shared_ptr<Controller> c = run.controller;
  const SimulationResult r = Simulate(plant, *run.excitation, c ? *c : passive, run.options);
  ASSERT_EQ(r.status, SimulationStatus::kOk);
  ASSERT_EQ(m.status, SimulationStatus::kOk) << m.message;
  std::size_t n = 0;
  while (n < r.time.size() && r.time[n] <= run.record_s) ++n;
  const double fs = 1.0 / run.options.sample_time_s;
  const auto a_p = Column(r, kSigPlatformAcceleration, n);
  const auto a_d = Column(r, kSigDriverAcceleration, n);
  const auto f_a = Column(r, kSigActuatorForce, n);
  const auto x = Column(r, kSigDeformation, n);
  const auto f_es = Column(r, kSigEndStopForce, n);
  const auto u = Column(r, kSigCommand, n);
  EXPECT_DOUBLE_EQ(m.a_w_platform_m_per_s2, WeightedRms(a_p, fs));
  EXPECT_DOUBLE_EQ(m.a_w_seat_m_per_s2, WeightedRms(a_d, fs));
  EXPECT_DOUBLE_EQ(m.seat, Seat(a_p, a_d, fs));
  EXPECT_DOUBLE_EQ(m.vdv_seat_m_per_s175, Vdv(ApplyWeighting(a_d, fs, Weighting::kWk), fs));
  EXPECT_DOUBLE_EQ(m.max_abs_actuator_force_N, Peak(f_a));
  EXPECT_DOUBLE_EQ(m.force_rms_N, Rms(f_a));
  EXPECT_DOUBLE_EQ(m.max_abs_deformation_m, Peak(x));
  EXPECT_DOUBLE_EQ(m.x_rms_m, Rms(x));
  long hits = 0, contact = 0, sat = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool in = f_es[k] != 0.0;
    contact += in;
    hits += in && (k == 0 || f_es[k - 1] == 0.0);
    sat += std::abs(u[k]) >= run.u_max_V * (1 - 1e-9);
  }
  EXPECT_EQ(m.end_stop_hits, hits);
  EXPECT_DOUBLE_EQ(m.end_stop_time_percent, 100.0 * contact / n);
  EXPECT_DOUBLE_EQ(m.saturation_time_percent, 100.0 * sat / n);
  std::vector<double> tail;
  for (std::size_t k = 0; k < r.time.size(); ++k)
    if (r.time[k] >= run.options.t_end_s - run.settle_window_s)
      tail.push_back(r.signals(k, kSigDriverAcceleration));
  const double ratio = Rms(tail) / Rms(a_d);
  EXPECT_DOUBLE_EQ(m.tail_to_drive_rms_ratio, ratio);
  EXPECT_EQ(m.settles, ratio <= run.settle_ratio);
}

TEST(BatchRunner, StreamedMetricsEqualTheRecordMetricsOfTheStoredSignals) {
  std::vector<BatchRun> runs(3);
  // Active seat, moderate input; passive seat hard enough to hit the end stops; active seat with a
  // low voltage limit so that it saturates.
  runs[0].excitation = Random(1.0, 4.0, 11);
  runs[0].controller = std::make_shared<AdaptiveWeightedController>(TestDesign());
  runs[0].u_max_V = TestDesign().u_max_V;
  runs[1].excitation = Random(6.0, 4.0, 12);
  AdaptiveWeightedConfig low = TestDesign();
  low.u_max_V = 0.5;
  runs[2].excitation = Random(2.0, 4.0, 13);
  runs[2].controller = std::make_shared<AdaptiveWeightedController>(low);
  runs[2].u_max_V = 0.5;
  for (BatchRun& r : runs) {
    r.options.t_end_s = 4.0 + 3.0;
    r.record_s = 4.0;
    r.options.delay.tau_s = 0.004;
  }
  const std::vector<RunMetrics> m = RunBatch(runs);
  ASSERT_EQ(m.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    SCOPED_TRACE(i);
    ExpectMatchesRecord(runs[i], m[i]);
  }
  // The scenarios do what they are meant to (else the comparisons above test little).
  EXPECT_GT(m[1].end_stop_hits, 0);
  EXPECT_GT(m[2].saturation_time_percent, 0.0);
  EXPECT_EQ(m[1].saturation_time_percent, 0.0);  // passive: u_max = +inf never saturates
}

TEST(BatchRunner, InvalidRunsNameTheField) {
  std::vector<BatchRun> runs(2);
  for (BatchRun& r : runs) {
    r.excitation = Random(1.0, 1.0, 1);
    r.record_s = 1.0;
  }
  auto expect_field = [&](const std::string& field) {
    try {
      RunBatch(runs);
      ADD_FAILURE() << "expected ConfigError for " << field;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  runs[1].record_s = -1.0;
  expect_field("runs[1].record_s");
  runs[1].record_s = 1.0;
  runs[1].options.record_every = 2;
  expect_field("runs[1].options.record_every");
  runs[1].options.record_every = 1;
  runs[0].plant.driver_seat.m_d_kg = -3.0;
  expect_field("runs[0].plant.driver_seat.m_d_kg");
  runs[0].plant.driver_seat.m_d_kg = 65.0;
  // A null excitation is a programming mistake: a logic error naming the field, not a ConfigError.
  runs[0].excitation = nullptr;
  try {
    RunBatch(runs);
    ADD_FAILURE() << "accepted a null excitation";
  } catch (const ConfigError& e) {
    ADD_FAILURE() << "a ConfigError: " << e.what();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("runs[0].excitation: is null", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace activeseat
