// The safety supervisor of the RT loop: a pure state machine with the rig's software checks.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "device/io_backend.hpp"
#include "device/sensor_sample.hpp"

namespace activeseat {

/// Supervisor states. kIdle: drive disabled, output 0. kArmed: drive enabled, the output gain α
/// ramps from its current value to 1. kRunning: α = 1. kDisarming: α ramps to 0, then kIdle.
/// kFault: drive disabled, output 0, latched until a Reset request is accepted.
enum class SupervisorState : int { kIdle = 0, kArmed, kRunning, kDisarming, kFault };

/// Short name of a state ("idle", "armed", "running", "disarming", "fault").
const char* SupervisorStateName(SupervisorState s) noexcept;

/// Fault bits (SupervisorOutput::faults, ::latched_faults).
enum FaultBit : std::uint32_t {
  kFaultEstop = 1u << 0,           ///< the e-stop input is asserted
  kFaultDeviceWatchdog = 1u << 1,  ///< the device reports a bitten watchdog while enabled
  kFaultSensorInvalid = 1u << 2,   ///< a required channel is NaN, the error value or out of window
  kFaultSensorRange = 1u << 3,     ///< a required channel is outside [min_value, max_value]
  kFaultStale = 1u << 4,           ///< too many cycles without a new sample (none, repeated, old)
  kFaultRate = 1u << 5,            ///< a channel changed faster than max_rate
  kFaultStroke = 1u << 6,          ///< |x_s − x_b| beyond the hard stroke limit
  kFaultCommand = 1u << 7,         ///< the controller's command is not finite
  kFaultOverrun = 1u << 8,         ///< the overrun budget is exhausted
  kFaultReadError = 1u << 9,       ///< the backend's read failed
  kFaultWriteError = 1u << 10,     ///< the backend's write failed while the drive was enabled
  kFaultLink = 1u << 11,  ///< the device link restarted or jumped (kStatusLinkFault: udp session)
};

/// Every FaultBit with its short name, in bit order (the daemon's status "faults").
inline constexpr std::pair<FaultBit, const char*> kFaultBitNames[] = {
    {kFaultEstop, "estop"},
    {kFaultDeviceWatchdog, "device_watchdog"},
    {kFaultSensorInvalid, "sensor_invalid"},
    {kFaultSensorRange, "sensor_range"},
    {kFaultStale, "stale"},
    {kFaultRate, "rate"},
    {kFaultStroke, "stroke"},
    {kFaultCommand, "command"},
    {kFaultOverrun, "overrun"},
    {kFaultReadError, "read_error"},
    {kFaultWriteError, "write_error"},
    {kFaultLink, "link"},
};

/// Limits and budgets of the checks. Defaults: the nominal rig of data/params/paper_nominal.toml
/// at 500 Hz (stroke x_max = 40 mm, end-stop contact at 45 mm, u_max = F_max/k̄_u ≈ 9.26 V) with
/// the speed margin of design notes §3 item 6–7 (0.5 m/s prototype speed, ~3× margin).
struct SupervisorConfig {
  double sample_time_s = 0.002;  ///< T_s, the loop period [s], finite and > 0.
  /// Lowest admissible SI value per channel (SensorChannel order) [m or m/s²], finite.
  std::array<double, kNumSensorChannels> min_value = {-0.05, -0.1, -50.0, -50.0};
  /// Highest admissible SI value per channel, finite and > min_value.
  std::array<double, kNumSensorChannels> max_value = {0.05, 0.1, 50.0, 50.0};
  /// Largest admissible rate of change per channel [SI unit/s], > 0; +inf disables the check.
  /// Default 1.5 m/s for the displacements, off for the accelerometers.
  std::array<double, kNumSensorChannels> max_rate_per_s = {1.5, 1.5, INFINITY, INFINITY};
  /// Channels the checks (and the controller) need. Default: both displacements and the driver
  /// accelerometer (the acceleration source of the default controller).
  std::array<bool, kNumSensorChannels> required = {true, true, false, true};
  /// Consecutive cycles without a new sample, or samples lost in one sequence gap, that are
  /// tolerated [-], >= 0. Default 0: any stale, repeated or lost sample faults.
  int max_missed_samples = 0;
  /// Soft stroke limit [m], > 0: beyond ±soft the command may only push back towards 0.
  double stroke_soft_limit_m = 0.030;
  /// Hard stroke limit [m], > soft: beyond ±hard the supervisor faults. Default 42 mm, inside the
  /// end-stop contact at x_max + clearance = 45 mm.
  double stroke_hard_limit_m = 0.042;
  double u_max_V = 9.26;  ///< command saturation |u| <= u_max [V], finite and > 0.
  /// Slew limit |u_k − u_{k−1}| <= slew·T_s [V/s], > 0; +inf disables. Default 2500 V/s (5 V per
  /// cycle).
  double slew_rate_V_per_s = 2500.0;
  double ramp_s = 0.5;  ///< arm/disarm ramp time of α between 0 and 1 [s], finite and >= 0.
  /// Consecutive cycles with an overrun before the supervisor faults [-], >= 0.
  int max_consecutive_overruns = 2;
  /// Overrun (missed) cycles tolerated per window of overrun_window_cycles [-], >= 0.
  int max_overruns_per_window = 10;
  int overrun_window_cycles = 500;  ///< window length [cycles], >= 1.
};

/// Throws ConfigError naming the first invalid field (e.g. "stroke_hard_limit_m").
void Validate(const SupervisorConfig& config);

/// Operator requests, passed in with the cycle's inputs (the supervisor holds no threads).
enum class SupervisorRequest : int { kNone = 0, kArm, kDisarm, kReset };

/// Everything the supervisor looks at in one cycle.
struct SupervisorInput {
  const SensorSample* sample = nullptr;               ///< the newest sample (calibrated); required
  ReadStatus read_status = ReadStatus::kNoNewSample;  ///< this cycle's read
  double command_V = 0.0;                             ///< the controller's requested command [V]
  int missed_cycles = 0;                      ///< cycles skipped by an overrun just before this one
  WriteStatus last_write = WriteStatus::kOk;  ///< status of the previous cycle's write
  SupervisorRequest request = SupervisorRequest::kNone;
};

/// The supervisor's decision for one cycle.
struct SupervisorOutput {
  double command_V = 0.0;     ///< the command to send [V]
  bool drive_enable = false;  ///< drive enable; false = safe output
  SupervisorState state = SupervisorState::kIdle;
  std::uint32_t faults = 0;          ///< faults detected in this cycle (FaultBit)
  std::uint32_t latched_faults = 0;  ///< every fault since the last accepted reset
  bool new_sample = false;           ///< this cycle brought a new sample
  bool saturated = false;            ///< |u| was clipped to u_max
  bool slew_limited = false;         ///< the slew limit clipped the command
  bool soft_limited = false;         ///< the soft stroke limit removed the command's push
  bool request_refused = false;      ///< the request was not allowed now
  double ramp_gain = 0.0;            ///< α ∈ [0, 1]
};

/// Counters since construction.
struct SupervisorStats {
  std::uint64_t cycles = 0;
  std::uint64_t new_samples = 0;
  std::uint64_t missed_samples = 0;  ///< cycles without a new sample
  std::uint64_t lost_samples = 0;    ///< samples skipped by sequence gaps
  std::uint64_t overrun_cycles = 0;  ///< missed cycles reported by the loop
  std::uint64_t saturations = 0;
  std::uint64_t slew_limits = 0;
  std::uint64_t soft_limits = 0;
  std::uint64_t faults = 0;       ///< transitions into kFault
  std::uint64_t fault_cycle = 0;  ///< cycle index (from 0) of the latest transition into kFault
};

/// The rig's safety state machine (design notes §3): idle → armed → running → fault (latched) →
/// reset → idle, with ramped arm and disarm. Step is a pure function of the stored state and the
/// cycle's input; it is RT-safe (noexcept, no allocation, no system calls).
///
/// Checks, every cycle, in every state (faults are latched in any state):
///  * e-stop status bit; device watchdog bit while the drive is enabled;
///  * read error; write error of the previous cycle while the drive was enabled;
///  * staleness: a cycle without a new sample (no sample, or a sequence number equal to or older
///    than the last one) counts as missed; more than max_missed_samples consecutive missed cycles,
///    or a sequence gap losing more than max_missed_samples samples, faults. Not checked before
///    the first sample;
///  * for a new sample and each required channel: valid bit and finite value (kFaultSensorInvalid),
///    range [min_value, max_value] (kFaultSensorRange), rate |Δv|/(Δseq·T_s) <= max_rate
///    (kFaultRate, against the previous valid value of that channel);
///  * stroke |x_s − x_b| <= stroke_hard_limit_m;
///  * a finite controller command while the drive is enabled;
///  * overruns: more than max_consecutive_overruns consecutive cycles with missed_cycles > 0, or
///    more than max_overruns_per_window missed cycles in a window.
/// On any fault the output of the same Step is safe (0 V, drive disabled, no ramp, no slew) and
/// the state is kFault until a kReset request arrives in a cycle whose checks all pass (a reset
/// while the fault persists is refused and reported). Requests: kArm from kIdle (after the first
/// sample) or kDisarming; kDisarm from kArmed or kRunning; others are refused.
/// Output while enabled: u = α·clamp(u_ctrl, ±u_max); beyond ±stroke_soft_limit_m a command that
/// pushes further out (u·x > 0; a positive command extends the suspension) is set to 0; finally
/// |u − u_prev| <= slew·T_s.
class Supervisor {
 public:
  /// Validates `config` (ConfigError naming the field).
  explicit Supervisor(const SupervisorConfig& config = {});
  /// One cycle. RT-safe.
  SupervisorOutput Step(const SupervisorInput& in) noexcept;
  SupervisorState state() const noexcept { return state_; }
  std::uint32_t latched_faults() const noexcept { return latched_; }
  const SupervisorStats& stats() const noexcept { return stats_; }
  const SupervisorConfig& config() const noexcept { return cfg_; }

 private:
  std::uint32_t Check(const SupervisorInput& in, bool enabled, bool* new_sample) noexcept;

  SupervisorConfig cfg_;
  double ramp_step_;  // Δα per cycle (inf for ramp_s = 0)
  double slew_step_;  // slew·T_s (inf if off)
  SupervisorState state_ = SupervisorState::kIdle;
  std::uint32_t latched_ = 0;
  double alpha_ = 0.0;
  double u_prev_ = 0.0;
  bool have_sample_ = false;
  std::uint32_t last_seq_ = 0;
  int missed_run_ = 0;
  std::array<double, kNumSensorChannels> last_value_{};
  std::array<bool, kNumSensorChannels> have_value_{};
  int overrun_run_ = 0;
  int window_overruns_ = 0;
  int window_pos_ = 0;
  SupervisorStats stats_;
};

}  // namespace activeseat
