// A scripted IoBackend for the device tests: smooth, physically consistent sensor signals made
// from closed-form motions, turned into ADC counts by the rig's Calibration, with one fault
// injected at a chosen cycle. Test support only.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "device/calibration.hpp"
#include "device/clock.hpp"
#include "device/io_backend.hpp"

namespace activeseat::test_support {

/// Faults the scripted backend can inject, one at a time.
enum class InjectedFault {
  kNone,
  kNanSensor,   ///< seat sensor reads the laser's error value (NaN after calibration)
  kOutOfRange,  ///< platform sensor reads a valid voltage outside the supervisor's range
  kStale,       ///< the device stops advancing its sequence number (repeats the last sample)
  kEndStop,     ///< the seat moves to 45 mm stroke (beyond the hard limit)
  kOverrun,     ///< one read takes 20 periods (the fake clock advances)
  kEstop,       ///< the e-stop status bit is set
};

/// Scripted device. Sample k (k = read count) has x_b = 5 mm·sin(2π·1.3 Hz·t) and stroke
/// x = 8 mm·sin(2π·0.7 Hz·t), t = k·T, accelerations their exact second derivatives. From
/// `fault_cycle` on, for `fault_cycles` reads, the fault is injected; afterwards the signals are
/// clean again (so tests can check that the supervisor's fault stays latched).
class ScriptedBackend final : public IoBackend {
 public:
  ScriptedBackend(const Calibration& cal, FakeClock* clock, double period_s)
      : cal_(cal), clock_(clock), T_(period_s) {}

  InjectedFault fault = InjectedFault::kNone;
  long fault_cycle = -1;
  long fault_cycles = 50;
  int stall_periods = 20;  ///< kOverrun: how many periods the slow read takes

  long reads = 0;
  long writes = 0;
  long safe_writes = 0;
  long writes_after_deactivate = 0;
  Command last_command;
  bool last_was_safe = true;
  bool safe_written_in_deactivate = false;

  ReadStatus read(SensorSample& s, std::int64_t) noexcept override {
    if (!configured()) return ReadStatus::kNotReady;
    const long k = reads++;
    const bool inject = fault_cycle >= 0 && k >= fault_cycle && k < fault_cycle + fault_cycles;
    if (inject && fault == InjectedFault::kOverrun && k == fault_cycle && clock_)
      clock_->advance(static_cast<std::int64_t>(stall_periods * T_ * 1e9));
    if (inject && fault == InjectedFault::kStale) return ReadStatus::kOk;  // same seq, same data
    const double t = k * T_;
    const double wb = 2 * M_PI * 1.3, wx = 2 * M_PI * 0.7;
    double xb = 0.005 * std::sin(wb * t), ab = -0.005 * wb * wb * std::sin(wb * t);
    double x = 0.008 * std::sin(wx * t), ax = -0.008 * wx * wx * std::sin(wx * t);
    if (inject && fault == InjectedFault::kEndStop) x = 0.045;
    s.seq = static_cast<std::uint32_t>(k);
    s.t_device_ns = static_cast<std::int64_t>(k * T_ * 1e9);
    s.status = inject && fault == InjectedFault::kEstop ? kStatusEstop : 0u;
    s.raw_counts[kChannelPlatformDisplacement] = cal_.ToCounts(kChannelPlatformDisplacement, xb);
    s.raw_counts[kChannelSeatDisplacement] = cal_.ToCounts(kChannelSeatDisplacement, xb + x);
    s.raw_counts[kChannelSeatAcceleration] = cal_.ToCounts(kChannelSeatAcceleration, ab + ax);
    s.raw_counts[kChannelDriverAcceleration] = cal_.ToCounts(kChannelDriverAcceleration, ab + ax);
    if (inject && fault == InjectedFault::kNanSensor)
      s.raw_counts[kChannelSeatDisplacement] = cal_.VoltsToCounts(
          kChannelSeatDisplacement, cal_.config().channels[kChannelSeatDisplacement].error_value_V);
    if (inject && fault == InjectedFault::kOutOfRange)  // 5.1 V: valid window, but +52.5 mm
      s.raw_counts[kChannelPlatformDisplacement] =
          cal_.VoltsToCounts(kChannelPlatformDisplacement, 5.1);
    return ReadStatus::kOk;
  }
  WriteStatus write(const Command& c) noexcept override {
    if (!active()) return WriteStatus::kNotActive;
    ++writes;
    last_command = c;
    last_was_safe = false;
    return WriteStatus::kOk;
  }
  WriteStatus write_safe() noexcept override {
    if (!configured()) return WriteStatus::kNotReady;
    ++safe_writes;
    last_command = Command{};
    last_command.dac_counts = cal_.CommandToCounts(0.0);
    last_was_safe = true;
    return WriteStatus::kOk;
  }
  BackendCapabilities caps() const noexcept override { return {}; }
  std::string name() const override { return "scripted"; }

 protected:
  BackendResult OnConfigure() override { return {BackendStatus::kOk, "ok"}; }
  BackendResult OnActivate() override { return {BackendStatus::kOk, "ok"}; }
  BackendResult OnDeactivate() override {
    safe_written_in_deactivate = last_was_safe && safe_writes > 0;
    return {BackendStatus::kOk, "ok"};
  }
  BackendResult OnShutdown() override { return {BackendStatus::kOk, "ok"}; }

 private:
  const Calibration& cal_;
  FakeClock* clock_;
  double T_;
};

}  // namespace activeseat::test_support
