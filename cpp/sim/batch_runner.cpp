#include "sim/batch_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "common/config_error.hpp"
#include "metrics/streaming_metrics.hpp"
#include "plant/seat_plant.hpp"
#include "sim/simulator.hpp"

namespace activeseat {
namespace {

// Streams the recorded samples of one run into its metrics.
class RunMetricsSink final : public SampleSink {
 public:
  RunMetricsSink(const BatchRun& run, double fs_hz, double tail_start_s)
      : record_s_(run.record_s),
        tail_start_s_(tail_start_s),
        u_sat_V_(run.u_max_V * (1 - 1e-9)),
        platform_(Weighting::kWk, fs_hz),
        seat_(Weighting::kWk, fs_hz) {}

  void Record(double t, const double* v) noexcept override {
    const double a_d = v[kSigDriverAcceleration];
    const double f_es = std::abs(v[kSigEndStopForce]);
    if (!(f_es <= max_end_stop_)) max_end_stop_ = f_es;
    if (t >= tail_start_s_) tail_.Add(a_d);
    if (!(t <= record_s_)) return;
    platform_.Add(v[kSigPlatformAcceleration]);
    seat_.Add(a_d);
    drive_.Add(a_d);
    force_.Add(v[kSigActuatorForce]);
    x_.Add(v[kSigDeformation]);
    const bool contact = f_es > 0.0;
    if (contact) ++contact_samples_;
    if (contact && !in_contact_) ++hits_;
    in_contact_ = contact;
    if (std::abs(v[kSigCommand]) >= u_sat_V_) ++saturated_samples_;
  }

  void Fill(RunMetrics* m) const {
    const double n = static_cast<double>(drive_.count());
    m->a_w_platform_m_per_s2 = platform_.Rms();
    m->a_w_seat_m_per_s2 = seat_.Rms();
    m->seat =
        m->a_w_platform_m_per_s2 > 0.0 ? m->a_w_seat_m_per_s2 / m->a_w_platform_m_per_s2 : NAN;
    m->vdv_seat_m_per_s175 = seat_.Vdv();
    m->max_abs_actuator_force_N = force_.Peak();
    m->force_rms_N = force_.Rms();
    m->max_abs_deformation_m = x_.Peak();
    m->x_rms_m = x_.Rms();
    m->end_stop_hits = hits_;
    m->end_stop_time_percent = 100.0 * (static_cast<double>(contact_samples_) / n);
    m->saturation_time_percent = 100.0 * (static_cast<double>(saturated_samples_) / n);
    m->max_abs_end_stop_force_N = max_end_stop_;
    const double a_drive = drive_.Rms();
    const double a_tail = tail_.Rms();
    m->tail_to_drive_rms_ratio = a_drive > 0.0 ? a_tail / a_drive : 0.0;
    m->settles = a_tail <= settle_ratio_ * a_drive;
  }
  void set_settle_ratio(double r) { settle_ratio_ = r; }

 private:
  double record_s_, tail_start_s_, u_sat_V_;
  double settle_ratio_ = 0.1;
  StreamingWeightedStats platform_, seat_;
  StreamingStats drive_, tail_, force_, x_;
  long contact_samples_ = 0, saturated_samples_ = 0, hits_ = 0;
  bool in_contact_ = false;
  double max_end_stop_ = 0.0;
};

// Re-raises `e` with its field prefixed by `prefix` (the message keeps its text).
[[noreturn]] void Prefixed(const ConfigError& e, const std::string& prefix) {
  std::string text = e.what();
  text = text.substr(std::min(text.size(), e.field().size()));
  if (text.rfind(": ", 0) == 0)
    text = text.substr(2);
  else if (text.rfind(" ", 0) == 0)
    text = text.substr(1);
  throw ConfigError(prefix + e.field(), text);
}

}  // namespace

void Validate(const BatchRun& run, const std::string& field) {
  if (!run.excitation)  // a programming mistake: a logic error (ValueError in Python)
    throw std::invalid_argument(field + ".excitation: is null (give an excitation)");
  try {
    Validate(run.plant);
  } catch (const ConfigError& e) {
    Prefixed(e, field + ".plant.");
  }
  try {
    Validate(run.options);
  } catch (const ConfigError& e) {
    Prefixed(e, field + ".options.");
  }
  if (run.options.record_every != 1)
    throw ConfigError(field + ".options.record_every",
                      "= " + std::to_string(run.options.record_every) +
                          " (the batch runner needs every sample: 1)");
  RequirePositive(field + ".record_s", run.record_s);
  if (!(run.u_max_V > 0.0))  // +inf allowed: never saturates
    throw ConfigError(field + ".u_max_V", "= " + FormatValue(run.u_max_V) + " (must be > 0)");
  RequirePositive(field + ".settle_window_s", run.settle_window_s);
  RequirePositive(field + ".settle_ratio", run.settle_ratio);
}

RunMetrics SimulateRunMetrics(const BatchRun& run) {
  Validate(run);
  const auto wall0 = std::chrono::steady_clock::now();
  const SeatPlant plant(run.plant);
  PassiveController passive;
  Controller& controller = run.controller ? *run.controller : passive;
  const double t_end =
      std::isnan(run.options.t_end_s) ? run.excitation->duration_s() : run.options.t_end_s;
  RunMetricsSink sink(run, 1.0 / run.options.sample_time_s, t_end - run.settle_window_s);
  sink.set_settle_ratio(run.settle_ratio);
  const SimulationResult r = Simulate(plant, *run.excitation, controller, run.options, &sink);
  RunMetrics m;
  m.status = r.status;
  m.message = r.message;
  m.num_steps = r.num_steps;
  m.num_rhs_evals = r.num_rhs_evals;
  if (r.status == SimulationStatus::kOk) sink.Fill(&m);
  m.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return m;
}

std::vector<RunMetrics> RunBatch(const std::vector<BatchRun>& runs) {
  for (std::size_t i = 0; i < runs.size(); ++i)
    Validate(runs[i], "runs[" + std::to_string(i) + "]");
  std::vector<RunMetrics> out;
  out.reserve(runs.size());
  for (const BatchRun& run : runs) out.push_back(SimulateRunMetrics(run));
  return out;
}

}  // namespace activeseat
