#include "device/rt_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "common/config_error.hpp"

namespace activeseat {

void Validate(const RtLoopConfig& c) {
  RequirePositive("period_s", c.period_s);
  RequirePositive("paced_read_timeout_s", c.paced_read_timeout_s);
  if (c.jitter_bin_ns < 1)
    throw ConfigError("jitter_bin_ns", "= " + std::to_string(c.jitter_bin_ns) + " (must be >= 1)");
}

RtLoop::RtLoop(Clock& clock, IoBackend& backend, Controller& controller,
               const Calibration& calibration, const SupervisorConfig& supervisor,
               LogRing<LogRecord>* log, const RtLoopConfig& config)
    : clock_(clock),
      backend_(backend),
      controller_(controller),
      calibration_(calibration),
      supervisor_(supervisor),
      log_(log),
      cfg_(config) {
  Validate(cfg_);
  if (std::fabs(supervisor.sample_time_s - cfg_.period_s) > 1e-12 * cfg_.period_s)
    throw ConfigError("supervisor.sample_time_s",
                      "= " + FormatValue(supervisor.sample_time_s) +
                          " (must equal period_s = " + FormatValue(cfg_.period_s) + ")");
  const double ctrl_T = controller_.sample_time_s();
  if (std::isfinite(ctrl_T) && std::fabs(ctrl_T - cfg_.period_s) > 1e-9 * cfg_.period_s)
    throw ConfigError(
        "controller.sample_time_s",
        "= " + FormatValue(ctrl_T) + " (must equal period_s = " + FormatValue(cfg_.period_s) + ")");
  paced_ = backend_.caps().paces_loop;
  period_ns_ = static_cast<std::int64_t>(std::llround(cfg_.period_s * 1e9));
  read_timeout_ns_ =
      paced_ ? static_cast<std::int64_t>(std::llround(cfg_.paced_read_timeout_s * 1e9)) : 0;
  ctrl_out_.command_V = 0.0;
}

const LogRecord& RtLoop::RunCycle() noexcept {
  if (!started_) {
    started_ = true;
    next_ns_ = clock_.now_ns();
    prev_wake_ns_ = next_ns_ - period_ns_;
  }
  int missed = 0;
  std::int64_t latency = 0;
  if (!paced_) clock_.sleep_until(next_ns_);
  const std::int64_t wake = clock_.now_ns();
  if (!paced_) {
    latency = wake - next_ns_;
    if (latency >= period_ns_) {
      const std::int64_t skip = latency / period_ns_;
      missed = static_cast<int>(std::min<std::int64_t>(skip, 1 << 30));
      next_ns_ += skip * period_ns_;  // skip, never catch up
      ++stats_.overrun_events;
      stats_.missed_cycles += static_cast<std::uint64_t>(skip);
    }
  } else {
    latency = std::llabs(wake - prev_wake_ns_ - period_ns_);
  }
  prev_wake_ns_ = wake;
  stats_.max_latency_ns = std::max(stats_.max_latency_ns, latency);
  const std::int64_t bin =
      std::clamp<std::int64_t>(latency / cfg_.jitter_bin_ns, 0, kJitterBins - 1);
  ++stats_.jitter_histogram[static_cast<std::size_t>(bin)];

  // An operator's reset while in fault first resets a device model that can itself be faulted
  // (the sim plant after a divergence), so that this cycle's sample can clear the fault.
  const auto request =
      static_cast<SupervisorRequest>(request_.exchange(0, std::memory_order_acq_rel));
  if (request == SupervisorRequest::kReset && supervisor_.state() == SupervisorState::kFault &&
      backend_.ResetFault())
    ++stats_.backend_resets;

  // Read and calibrate.
  const ReadStatus rs = backend_.read(sample_, read_timeout_ns_);
  if (rs == ReadStatus::kOk) {
    sample_.t_host_ns = clock_.now_ns();
    calibration_.Apply(sample_);
  } else if (rs == ReadStatus::kNoNewSample) {
    ++stats_.no_new_sample;
  } else {
    ++stats_.read_errors;
  }

  // Controller, once per new sample.
  if (rs == ReadStatus::kOk) {
    const std::int32_t adv =
        have_ctrl_seq_ ? static_cast<std::int32_t>(sample_.seq - ctrl_seq_) : 1;
    if (adv > 0) {
      if (have_ctrl_seq_) ctrl_time_s_ += adv * cfg_.period_s;
      have_ctrl_seq_ = true;
      ctrl_seq_ = sample_.seq;
      SensorSignals s;
      s.time_s = ctrl_time_s_;
      s.sample_time_s = cfg_.period_s;
      s.platform_displacement_m = sample_.platform_displacement_m;
      s.seat_displacement_m = sample_.seat_displacement_m;
      s.seat_acceleration_m_per_s2 = sample_.seat_acceleration_m_per_s2;
      s.driver_acceleration_m_per_s2 = sample_.driver_acceleration_m_per_s2;
      ctrl_out_ = controller_.Step(s);
    }
  }

  // Supervisor.
  SupervisorInput in;
  in.sample = &sample_;
  in.read_status = rs;
  in.command_V = ctrl_out_.command_V;
  in.missed_cycles = missed;
  in.last_write = last_write_;
  in.request = request;
  if (stop_after_disarm_.load(std::memory_order_acquire)) in.request = SupervisorRequest::kDisarm;
  const SupervisorOutput sup = supervisor_.Step(in);
  if (in.request != SupervisorRequest::kNone) {
    last_refused_.store(sup.request_refused, std::memory_order_relaxed);
    pub_state_.store(static_cast<int>(sup.state), std::memory_order_relaxed);
    requests_taken_.fetch_add(1, std::memory_order_release);
  }

  // Write.
  Command cmd;
  cmd.echo_sample_seq = sample_.seq;
  cmd.t_host_ns = clock_.now_ns();
  cmd.drive_enable = sup.drive_enable;
  cmd.command_V = sup.drive_enable ? sup.command_V : 0.0;
  cmd.dac_counts = calibration_.CommandToCounts(cmd.command_V);
  const WriteStatus ws = sup.drive_enable ? backend_.write(cmd) : backend_.write_safe();
  if (ws != WriteStatus::kOk) ++stats_.write_errors;
  last_write_ = ws;

  // Log.
  rec_.cycle = stats_.cycles;
  rec_.t_scheduled_ns = paced_ ? wake : next_ns_;
  rec_.t_wake_ns = wake;
  rec_.latency_ns = latency;
  rec_.prev_exec_ns = prev_exec_ns_;
  rec_.missed_cycles = missed;
  rec_.missed_total = stats_.missed_cycles;
  rec_.read_status = rs;
  rec_.write_status = ws;
  rec_.sample = sample_;
  rec_.controller_command_V = ctrl_out_.command_V;
  rec_.controller_rho = ctrl_out_.rho;
  rec_.controller_status = ctrl_out_.status;
  rec_.command = cmd;
  rec_.state = sup.state;
  rec_.faults = sup.faults;
  rec_.latched_faults = sup.latched_faults;
  rec_.ramp_gain = sup.ramp_gain;
  if (signals_) {
    const AdaptiveWeightedSignals* sig = signals_->signals();
    if (sig) rec_.controller_signals = *sig;
  }
  if (log_ && !log_->push(rec_)) ++stats_.log_overflows;

  ++stats_.cycles;
  pub_state_.store(static_cast<int>(sup.state), std::memory_order_relaxed);
  pub_latched_.store(sup.latched_faults, std::memory_order_relaxed);
  pub_cycles_.store(stats_.cycles, std::memory_order_release);
  next_ns_ += period_ns_;
  prev_exec_ns_ = clock_.now_ns() - wake;
  stats_.max_exec_ns = std::max(stats_.max_exec_ns, prev_exec_ns_);
  return rec_;
}

std::uint64_t RtLoop::Run(std::int64_t max_cycles, bool disarm_at_end) noexcept {
  std::uint64_t n = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    if (max_cycles >= 0 && static_cast<std::int64_t>(n) >= max_cycles) {
      if (!disarm_at_end) break;
      stop_after_disarm_.store(true, std::memory_order_release);
    }
    if (stop_after_disarm_.load(std::memory_order_acquire)) {
      const SupervisorState s = supervisor_.state();
      if (s == SupervisorState::kIdle || s == SupervisorState::kFault) break;
    }
    RunCycle();
    ++n;
  }
  return n;
}

}  // namespace activeseat
