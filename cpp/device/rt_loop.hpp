// The real-time cycle: read → calibrate → controller → supervisor → write → log, on a Clock.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "device/calibration.hpp"
#include "device/clock.hpp"
#include "device/io_backend.hpp"
#include "device/log_ring.hpp"
#include "device/supervisor.hpp"
#include "runtime/adaptive_weighted_controller.hpp"
#include "sim/controller.hpp"

namespace activeseat {

/// One log record per cycle (plain data; pushed into a LogRing by the RT loop).
struct LogRecord {
  std::uint64_t cycle = 0;          ///< cycle index since Run started counting (from 0)
  std::int64_t t_scheduled_ns = 0;  ///< the cycle's slot on the loop clock [ns]
  std::int64_t t_wake_ns = 0;       ///< when the cycle started [ns]
  std::int64_t latency_ns = 0;      ///< wake latency (self-paced) or period deviation (paced)
  std::int64_t prev_exec_ns = 0;    ///< execution time of the previous cycle [ns]
  std::int32_t missed_cycles = 0;   ///< cycles skipped by an overrun just before this one
  /// Σ missed_cycles of every cycle up to and including this one: the cycle's slot is
  /// cycle + missed_total periods after the first (the telemetry `time` column).
  std::uint64_t missed_total = 0;
  ReadStatus read_status = ReadStatus::kNoNewSample;
  WriteStatus write_status = WriteStatus::kOk;
  SensorSample sample;                ///< the newest sample (stale if read_status != kOk)
  double controller_command_V = 0.0;  ///< the controller's request [V]
  double controller_rho = 0.0;        ///< ρ reported by the controller (NaN if none)
  ControlStatus controller_status = ControlStatus::kOk;
  Command command;  ///< what was sent (safe output: drive_enable false, 0 V)
  SupervisorState state = SupervisorState::kIdle;
  std::uint32_t faults = 0;          ///< faults detected in this cycle
  std::uint32_t latched_faults = 0;  ///< faults latched since the last reset
  double ramp_gain = 0.0;            ///< supervisor α
  /// The controller's internal signals of its latest Step (filter states x3, x4, ẋ̂, ρ, α, ...),
  /// if the loop has a ControllerSignalSource; zeros otherwise.
  AdaptiveWeightedSignals controller_signals;
};

static_assert(std::is_trivially_copyable_v<LogRecord>);

/// A controller (or a holder of one) whose internal signals the loop logs. RT-safe.
class ControllerSignalSource {
 public:
  virtual ~ControllerSignalSource() = default;
  /// The signals of the latest Step, or null if the controller has none. RT-safe.
  virtual const AdaptiveWeightedSignals* signals() const noexcept = 0;
};

/// Loop settings.
struct RtLoopConfig {
  /// T_s, loop period [s], finite and > 0; must equal the supervisor's sample_time_s and the
  /// controller's sample time.
  double period_s = 0.002;
  /// Read timeout for backends that pace the loop [s], finite and > 0. Default 1.5 periods (design
  /// notes §2.1). Self-paced backends are read without blocking.
  double paced_read_timeout_s = 0.003;
  /// Width of one bin of the jitter histogram [ns], >= 1. Default 10 µs (64 bins: 0–640 µs, the
  /// last bin collects everything above).
  std::int64_t jitter_bin_ns = 10000;
};

/// Throws ConfigError naming the first invalid field.
void Validate(const RtLoopConfig& config);

inline constexpr int kJitterBins = 64;

/// Loop statistics (updated by the RT thread; read them after Run returns).
struct RtLoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t overrun_events = 0;  ///< cycles that started one or more periods late
  std::uint64_t missed_cycles = 0;   ///< periods skipped because of overruns (never caught up)
  std::uint64_t no_new_sample = 0;   ///< reads that brought nothing new
  std::uint64_t read_errors = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t log_overflows = 0;   ///< records the log ring refused (never silent)
  std::uint64_t backend_resets = 0;  ///< IoBackend::ResetFault calls that reset the device model
  std::int64_t max_latency_ns = 0;
  std::int64_t max_exec_ns = 0;
  std::array<std::uint64_t, kJitterBins> jitter_histogram{};  ///< counts of latency_ns per bin
};

/// The RT cycle around one IoBackend, one Controller and a Supervisor. The backend's lifecycle is
/// the caller's (configure and activate before Run, deactivate after). Each cycle:
///  1. Self-paced backends: sleep_until(slot) on the Clock; at wake, if the cycle is one or more
///     whole periods late, the missed periods are counted and skipped (the slot jumps forward,
///     never a burst of catch-up cycles). Paced backends (caps().paces_loop): no sleep, the read
///     waits up to paced_read_timeout_s for the device's sample.
///  2. A reset request (Request) taken while the supervisor is in fault first calls
///     IoBackend::ResetFault (the sim backend brings its plant back to rest), then read, then
///     Calibration::Apply; the host timestamp is the loop clock at reception.
///  3. The controller is stepped once per new sample (a new sequence number) with time
///     t = seq-advance·T_s; otherwise its previous request is held.
///  4. Supervisor::Step with the request posted by Request() (one per cycle).
///  5. write() when the supervisor enables the drive, write_safe() otherwise.
///  6. One LogRecord pushed into the log ring (if given); a full ring counts an overflow.
/// Run and RunCycle are RT-safe: noexcept, no allocation, no locks; the only system calls are the
/// clock's and the backend's I/O.
class RtLoop {
 public:
  /// All references must outlive the loop. `log` may be null (no logging). Validates `config`
  /// and the supervisor config (ConfigError), and that their periods and the controller's
  /// (Controller::sample_time_s, if finite) agree.
  RtLoop(Clock& clock, IoBackend& backend, Controller& controller, const Calibration& calibration,
         const SupervisorConfig& supervisor, LogRing<LogRecord>* log, const RtLoopConfig& config);

  /// Posts an operator request for the next cycle (any thread; a newer request replaces an older
  /// one not yet taken). Lock-free.
  void Request(SupervisorRequest r) noexcept {
    request_.store(static_cast<int>(r), std::memory_order_release);
  }
  /// Asks Run to return after the current cycle (any thread). Lock-free.
  void RequestStop() noexcept { stop_.store(true, std::memory_order_release); }
  /// Asks Run to disarm and return once the supervisor is idle or faulted (any thread; the
  /// shutdown ramp). From the next cycle on the loop posts kDisarm itself every cycle, in place
  /// of any operator request (an arm racing the shutdown cannot win). Lock-free.
  void RequestStopAfterDisarm() noexcept {
    stop_after_disarm_.store(true, std::memory_order_release);
  }
  /// Logs the internal signals of `source` in every record (call before Run; may be null).
  void SetSignalSource(const ControllerSignalSource* source) noexcept { signals_ = source; }

  /// Published by the RT thread after every cycle, readable from any thread (lock-free):
  /// cycles run, supervisor state, latched faults, and the requests taken so far (with whether
  /// the supervisor refused the latest one), so that a request can be waited for.
  std::uint64_t published_cycles() const noexcept {
    return pub_cycles_.load(std::memory_order_acquire);
  }
  SupervisorState published_state() const noexcept {
    return static_cast<SupervisorState>(pub_state_.load(std::memory_order_acquire));
  }
  std::uint32_t published_latched_faults() const noexcept {
    return pub_latched_.load(std::memory_order_acquire);
  }
  std::uint64_t requests_taken() const noexcept {
    return requests_taken_.load(std::memory_order_acquire);
  }
  bool last_request_refused() const noexcept {
    return last_refused_.load(std::memory_order_acquire);
  }

  /// Runs cycles until `max_cycles` have run (< 0: no limit), RequestStop, or — after
  /// RequestStopAfterDisarm, or at the end of max_cycles if `disarm_at_end` — until the forced
  /// disarm has brought the supervisor to idle or fault (the ramp down runs after max_cycles).
  /// Returns the cycles run. RT-safe.
  std::uint64_t Run(std::int64_t max_cycles, bool disarm_at_end = false) noexcept;
  /// One cycle; returns its log record (also pushed into the ring). RT-safe.
  const LogRecord& RunCycle() noexcept;

  const RtLoopStats& stats() const noexcept { return stats_; }
  const Supervisor& supervisor() const noexcept { return supervisor_; }
  /// The latest cycle's record.
  const LogRecord& last() const noexcept { return rec_; }

 private:
  Clock& clock_;
  IoBackend& backend_;
  Controller& controller_;
  const Calibration& calibration_;
  Supervisor supervisor_;
  LogRing<LogRecord>* log_;
  RtLoopConfig cfg_;
  bool paced_;
  std::int64_t period_ns_;
  std::int64_t read_timeout_ns_;
  std::atomic<int> request_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> stop_after_disarm_{false};
  const ControllerSignalSource* signals_ = nullptr;
  std::atomic<std::uint64_t> pub_cycles_{0};
  std::atomic<int> pub_state_{0};
  std::atomic<std::uint32_t> pub_latched_{0};
  std::atomic<std::uint64_t> requests_taken_{0};
  std::atomic<bool> last_refused_{false};
  // Working memory.
  bool started_ = false;
  std::int64_t next_ns_ = 0;
  std::int64_t prev_wake_ns_ = 0;
  std::int64_t prev_exec_ns_ = 0;
  SensorSample sample_;
  bool have_ctrl_seq_ = false;
  std::uint32_t ctrl_seq_ = 0;
  double ctrl_time_s_ = 0.0;
  ControlOutput ctrl_out_;
  WriteStatus last_write_ = WriteStatus::kOk;
  LogRecord rec_;
  RtLoopStats stats_;
};

}  // namespace activeseat
