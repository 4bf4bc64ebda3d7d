#include "device/supervisor.hpp"

#include <algorithm>
#include <string>

#include "common/config_error.hpp"

namespace activeseat {

const char* SupervisorStateName(SupervisorState s) noexcept {
  switch (s) {
    case SupervisorState::kIdle:
      return "idle";
    case SupervisorState::kArmed:
      return "armed";
    case SupervisorState::kRunning:
      return "running";
    case SupervisorState::kDisarming:
      return "disarming";
    case SupervisorState::kFault:
      return "fault";
  }
  return "unknown";
}

void Validate(const SupervisorConfig& c) {
  RequirePositive("sample_time_s", c.sample_time_s);
  for (int i = 0; i < kNumSensorChannels; ++i) {
    const std::string idx = "[" + std::to_string(i) + "]";
    RequireFinite("min_value" + idx, c.min_value[i]);
    RequireFinite("max_value" + idx, c.max_value[i]);
    if (!(c.max_value[i] > c.min_value[i]))
      throw ConfigError("max_value" + idx, "= " + FormatValue(c.max_value[i]) +
                                               " (must exceed min_value" + idx + " = " +
                                               FormatValue(c.min_value[i]) + ")");
    if (!(c.max_rate_per_s[i] > 0.0))
      throw ConfigError("max_rate_per_s" + idx,
                        "= " + FormatValue(c.max_rate_per_s[i]) + " (must be > 0 or inf)");
  }
  if (c.max_missed_samples < 0)
    throw ConfigError("max_missed_samples",
                      "= " + std::to_string(c.max_missed_samples) + " (must be >= 0)");
  RequirePositive("stroke_soft_limit_m", c.stroke_soft_limit_m);
  RequirePositive("stroke_hard_limit_m", c.stroke_hard_limit_m);
  if (!(c.stroke_hard_limit_m > c.stroke_soft_limit_m))
    throw ConfigError("stroke_hard_limit_m", "= " + FormatValue(c.stroke_hard_limit_m) +
                                                 " (must exceed stroke_soft_limit_m = " +
                                                 FormatValue(c.stroke_soft_limit_m) + ")");
  RequirePositive("u_max_V", c.u_max_V);
  if (!(c.slew_rate_V_per_s > 0.0))
    throw ConfigError("slew_rate_V_per_s",
                      "= " + FormatValue(c.slew_rate_V_per_s) + " (must be > 0 or inf)");
  RequireNonNegative("ramp_s", c.ramp_s);
  if (c.max_consecutive_overruns < 0)
    throw ConfigError("max_consecutive_overruns",
                      "= " + std::to_string(c.max_consecutive_overruns) + " (must be >= 0)");
  if (c.max_overruns_per_window < 0)
    throw ConfigError("max_overruns_per_window",
                      "= " + std::to_string(c.max_overruns_per_window) + " (must be >= 0)");
  if (c.overrun_window_cycles < 1)
    throw ConfigError("overrun_window_cycles",
                      "= " + std::to_string(c.overrun_window_cycles) + " (must be >= 1)");
}

Supervisor::Supervisor(const SupervisorConfig& config) : cfg_(config) {
  Validate(cfg_);
  ramp_step_ = cfg_.ramp_s > 0.0 ? cfg_.sample_time_s / cfg_.ramp_s : INFINITY;
  slew_step_ = cfg_.slew_rate_V_per_s * cfg_.sample_time_s;
}

std::uint32_t Supervisor::Check(const SupervisorInput& in, bool enabled,
                                bool* new_sample) noexcept {
  std::uint32_t f = 0;
  const SensorSample& s = *in.sample;
  *new_sample = false;
  if (in.read_status == ReadStatus::kError || in.read_status == ReadStatus::kNotReady)
    f |= kFaultReadError;
  if (enabled && in.last_write != WriteStatus::kOk) f |= kFaultWriteError;

  // Staleness and sequence gaps.
  std::int64_t gap = 1;
  if (in.read_status == ReadStatus::kOk) {
    if (!have_sample_) {
      *new_sample = true;
    } else {
      gap = static_cast<std::int32_t>(s.seq - last_seq_);  // serial-number arithmetic
      *new_sample = gap > 0;
    }
  }
  if (*new_sample) {
    missed_run_ = 0;
    if (have_sample_ && gap - 1 > cfg_.max_missed_samples) f |= kFaultStale;
    if (have_sample_ && gap > 1) stats_.lost_samples += static_cast<std::uint64_t>(gap - 1);
  } else if (have_sample_) {
    ++stats_.missed_samples;
    if (++missed_run_ > cfg_.max_missed_samples) f |= kFaultStale;
  }

  if (*new_sample) {
    ++stats_.new_samples;
    if (s.status & kStatusEstop) f |= kFaultEstop;
    if (s.status & kStatusLinkFault) f |= kFaultLink;
    if (enabled && (s.status & kStatusWatchdogBitten)) f |= kFaultDeviceWatchdog;
    const double dt = static_cast<double>(have_sample_ ? gap : 1) * cfg_.sample_time_s;
    for (int c = 0; c < kNumSensorChannels; ++c) {
      const double v = s.value(c);
      const bool valid = (s.status & (kStatusChannelValid0 << c)) && std::isfinite(v);
      if (cfg_.required[c]) {
        if (!valid) {
          f |= kFaultSensorInvalid;
        } else if (v < cfg_.min_value[c] || v > cfg_.max_value[c]) {
          f |= kFaultSensorRange;
        }
      }
      if (valid && have_value_[c] && std::fabs(v - last_value_[c]) > cfg_.max_rate_per_s[c] * dt)
        f |= kFaultRate;
      have_value_[c] = valid;
      if (valid) last_value_[c] = v;
    }
    if (cfg_.required[kChannelPlatformDisplacement] && cfg_.required[kChannelSeatDisplacement] &&
        std::fabs(s.stroke_m()) > cfg_.stroke_hard_limit_m)
      f |= kFaultStroke;
    last_seq_ = s.seq;
    have_sample_ = true;
  }
  if (enabled && !std::isfinite(in.command_V)) f |= kFaultCommand;

  // Overrun budget.
  if (in.missed_cycles > 0) {
    stats_.overrun_cycles += static_cast<std::uint64_t>(in.missed_cycles);
    window_overruns_ += in.missed_cycles;
    if (++overrun_run_ > cfg_.max_consecutive_overruns) f |= kFaultOverrun;
    if (window_overruns_ > cfg_.max_overruns_per_window) f |= kFaultOverrun;
  } else {
    overrun_run_ = 0;
  }
  if (++window_pos_ >= cfg_.overrun_window_cycles) {
    window_pos_ = 0;
    window_overruns_ = 0;
  }
  return f;
}

SupervisorOutput Supervisor::Step(const SupervisorInput& in) noexcept {
  SupervisorOutput out;
  const bool was_enabled = state_ == SupervisorState::kArmed ||
                           state_ == SupervisorState::kRunning ||
                           state_ == SupervisorState::kDisarming;
  bool new_sample = false;
  const std::uint32_t f = in.sample ? Check(in, was_enabled, &new_sample) : kFaultReadError;
  out.faults = f;
  out.new_sample = new_sample;
  const std::uint64_t cycle = stats_.cycles++;

  if (f != 0) {
    if (state_ != SupervisorState::kFault) {
      ++stats_.faults;
      stats_.fault_cycle = cycle;
    }
    state_ = SupervisorState::kFault;
    latched_ |= f;
    if (in.request != SupervisorRequest::kNone) out.request_refused = true;
  } else {
    switch (in.request) {
      case SupervisorRequest::kNone:
        break;
      case SupervisorRequest::kArm:
        if ((state_ == SupervisorState::kIdle && have_sample_) ||
            state_ == SupervisorState::kDisarming)
          state_ = SupervisorState::kArmed;
        else if (state_ != SupervisorState::kArmed && state_ != SupervisorState::kRunning)
          out.request_refused = true;
        break;
      case SupervisorRequest::kDisarm:
        if (state_ == SupervisorState::kArmed || state_ == SupervisorState::kRunning)
          state_ = SupervisorState::kDisarming;
        else if (state_ != SupervisorState::kDisarming && state_ != SupervisorState::kIdle)
          out.request_refused = true;
        break;
      case SupervisorRequest::kReset:
        if (state_ == SupervisorState::kFault && have_sample_ && new_sample) {
          state_ = SupervisorState::kIdle;
          latched_ = 0;
        } else {
          out.request_refused = true;
        }
        break;
    }
  }

  // Ramp.
  if (state_ == SupervisorState::kArmed) {
    alpha_ = std::min(1.0, alpha_ + ramp_step_);
    if (alpha_ >= 1.0) state_ = SupervisorState::kRunning;
  } else if (state_ == SupervisorState::kDisarming) {
    alpha_ = std::max(0.0, alpha_ - ramp_step_);
    if (alpha_ <= 0.0) state_ = SupervisorState::kIdle;
  } else if (state_ != SupervisorState::kRunning) {
    alpha_ = 0.0;
  }

  const bool enabled = state_ == SupervisorState::kArmed || state_ == SupervisorState::kRunning ||
                       state_ == SupervisorState::kDisarming;
  double u = 0.0;
  if (enabled) {
    u = in.command_V;
    if (u > cfg_.u_max_V || u < -cfg_.u_max_V) {
      u = std::clamp(u, -cfg_.u_max_V, cfg_.u_max_V);
      out.saturated = true;
      ++stats_.saturations;
    }
    u *= alpha_;
    const double x = in.sample->stroke_m();
    if (std::fabs(x) > cfg_.stroke_soft_limit_m && u * x > 0.0) {
      u = 0.0;
      out.soft_limited = true;
      ++stats_.soft_limits;
    }
    if (std::fabs(u - u_prev_) > slew_step_) {
      u = u_prev_ + (u > u_prev_ ? slew_step_ : -slew_step_);
      out.slew_limited = true;
      ++stats_.slew_limits;
    }
  }
  u_prev_ = u;  // 0 in the safe states: re-arming starts from 0
  out.command_V = u;
  out.drive_enable = enabled;
  out.state = state_;
  out.latched_faults = latched_;
  out.ramp_gain = alpha_;
  return out;
}

}  // namespace activeseat
