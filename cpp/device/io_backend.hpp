// The hardware boundary: a lifecycle-managed I/O device with RT-safe read and write.
#pragma once

#include <cstdint>
#include <string>

#include "device/sensor_sample.hpp"

namespace activeseat {

/// Lifecycle states (ros2_control semantics, design notes §1.1): kUnconfigured (no
/// communication), kInactive (communication up, samples may be read, the drive must not move),
/// kActive (commands reach the drive), kFinalized (closed, terminal).
enum class LifecycleState { kUnconfigured, kInactive, kActive, kFinalized };

/// Outcome of a lifecycle transition (non-RT).
enum class BackendStatus {
  kNotRun,      ///< no transition attempted yet
  kOk,          ///< the transition happened
  kWrongState,  ///< not allowed from the current state; nothing changed
  kError,       ///< the device failed; see the message (state unchanged, safe output written)
};

/// A lifecycle transition's result: status and a human-readable message.
struct BackendResult {
  BackendStatus status = BackendStatus::kNotRun;
  std::string message;
  bool ok() const noexcept { return status == BackendStatus::kOk; }
};

/// Outcome of IoBackend::read (RT).
enum class ReadStatus : int {
  kOk = 0,           ///< a new sample was delivered
  kNoNewSample = 1,  ///< nothing new before the timeout; the sample is untouched
  kNotReady = 2,     ///< the backend is not configured (or finalized)
  kError = 3,        ///< the device failed (I/O error)
};

/// Outcome of IoBackend::write and write_safe (RT).
enum class WriteStatus : int {
  kOk = 0,
  kNotActive = 1,  ///< write() outside kActive: the command was not sent (write_safe instead)
  kNotReady = 2,   ///< not configured
  kError = 3,      ///< the device failed (I/O error)
};

/// What a backend can do.
struct BackendCapabilities {
  /// The device owns the sample clock and read() waits for its next sample: the loop must not
  /// sleep on its own clock (ros2_control's "blocking read" mode, design notes §2.1).
  bool paces_loop = false;
  /// The device has a watchdog that drops to safe output when commands stop.
  bool hardware_watchdog = false;
};

/// One I/O device. The lifecycle (non-RT, may allocate and block) is configure → activate →
/// deactivate → shutdown; the public transitions are implemented here and call the backend's
/// hooks, so that the order is enforced for every backend:
///   * Deactivate() writes the safe output (write_safe) *before* the backend's OnDeactivate and
///     before it returns (design notes §1.7: the final safe write must happen inside the hardware
///     component's deactivate, ordered by construction). Shutdown() deactivates first if needed.
///   * A failed OnActivate leaves the state kInactive and writes the safe output.
/// read(), write() and write_safe() are RT-safe: noexcept, no allocation, no locks, bounded
/// system calls (socket I/O only), and return status codes.
class IoBackend {
 public:
  virtual ~IoBackend() = default;

  /// kUnconfigured → kInactive: open the device, allocate, self-test.
  BackendResult Configure();
  /// kInactive → kActive: commands may now reach the drive.
  BackendResult Activate();
  /// kActive → kInactive: writes the safe output first, then OnDeactivate.
  BackendResult Deactivate();
  /// Any state → kFinalized (deactivating first); closes the device. Idempotent.
  BackendResult Shutdown();

  LifecycleState state() const noexcept { return state_; }

  /// Delivers the newest sample the device has produced since the last call, waiting at most
  /// `timeout_ns` (0 = never block). Fills seq, timestamps, raw_counts and device status bits;
  /// the loop applies the Calibration. RT-safe.
  virtual ReadStatus read(SensorSample& sample, std::int64_t timeout_ns) noexcept = 0;
  /// Sends `command` (its dac_counts and drive_enable) in kActive; kNotActive otherwise. RT-safe.
  virtual WriteStatus write(const Command& command) noexcept = 0;
  /// Sends the safe output: zero command, drive disabled. Idempotent, allowed in every state
  /// after configure. RT-safe.
  virtual WriteStatus write_safe() noexcept = 0;
  /// Called by the RT loop in the cycle that takes an operator's reset while the supervisor is
  /// in fault, before that cycle's read: a backend whose device model can itself be faulted
  /// (the sim backend's plant after a divergence) brings it back to rest here, so the reset
  /// can clear the fault. Returns true if it reset something. Default: nothing. RT-safe.
  virtual bool ResetFault() noexcept { return false; }
  virtual BackendCapabilities caps() const noexcept = 0;
  /// Short name, e.g. "sim", "udp".
  virtual std::string name() const = 0;

 protected:
  virtual BackendResult OnConfigure() = 0;
  virtual BackendResult OnActivate() = 0;
  virtual BackendResult OnDeactivate() = 0;
  virtual BackendResult OnShutdown() = 0;
  /// True in kActive (for write()).
  bool active() const noexcept { return state_ == LifecycleState::kActive; }
  /// True in kInactive or kActive (for read() and write_safe()).
  bool configured() const noexcept {
    return state_ == LifecycleState::kInactive || state_ == LifecycleState::kActive;
  }

 private:
  LifecycleState state_ = LifecycleState::kUnconfigured;
};

}  // namespace activeseat
