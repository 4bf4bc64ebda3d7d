// The plain data that crosses the device boundary every cycle: one sensor sample in, one command
// out. Fixed size and trivially copyable, so they can be logged, queued and sent without
// allocation.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

namespace activeseat {

/// Analog input channels of the rig, in the order of SensorSample::raw_counts.
enum SensorChannel : int {
  kChannelPlatformDisplacement = 0,  ///< laser sensor on the platform, x_b [m]
  kChannelSeatDisplacement = 1,      ///< laser sensor on the seat frame, x_s [m]
  kChannelSeatAcceleration = 2,      ///< accelerometer on the seat frame, ẍ_s [m/s²]
  kChannelDriverAcceleration = 3,    ///< accelerometer on the driver mass, ẍ_d [m/s²]
  kNumSensorChannels = 4
};

/// Bits of SensorSample::status. Bits 0..3 are per-channel "valid" bits (set by Calibration when
/// the raw value lies in the channel's valid window and is not the sensor's error value); bits from
/// 8 up are reported by the I/O device itself.
enum SampleStatusBit : std::uint32_t {
  kStatusChannelValid0 = 1u << 0,  ///< channel 0 valid; channel c is bit c
  kStatusAllChannelsValid = 0xFu,  ///< mask of the four channel-valid bits
  /// Host side (udp backend): the link saw a sample of another box session or a sequence jump
  /// beyond the window since the last reset (UdpBackend); the supervisor faults (kFaultLink).
  kStatusLinkFault = 1u << 4,
  kStatusHostBits = 0xFFu,          ///< bits 0..7 are the host's (a box's values there are ignored)
  kStatusEstop = 1u << 8,           ///< the e-stop input is asserted (device side)
  kStatusWatchdogBitten = 1u << 9,  ///< the device watchdog has dropped to safe output
  kStatusDacClamped = 1u << 10,     ///< the device clamped the DAC value it was sent
  kStatusDriveEnabled = 1u << 11,   ///< the drive-enable output is on (device side)
};

/// One sample of every sensor. Backends fill seq, the timestamps, raw_counts, device_status and
/// last_command_seq; Calibration fills the SI values and the channel-valid bits of status.
struct SensorSample {
  std::uint32_t seq = 0;         ///< advances by one per new device sample (staleness detection)
  std::uint32_t status = 0;      ///< SampleStatusBit bits
  std::int64_t t_host_ns = 0;    ///< host CLOCK_MONOTONIC (or fake clock) time of reception [ns]
  std::int64_t t_device_ns = 0;  ///< device sample instant on the device clock [ns]
  std::uint32_t last_command_seq = 0;  ///< seq of the last command the device applied
  std::array<std::int32_t, kNumSensorChannels> raw_counts{};  ///< ADC counts as read
  double platform_displacement_m = 0.0;                       ///< x_b [m]
  double seat_displacement_m = 0.0;                           ///< x_s (absolute) [m]
  double seat_acceleration_m_per_s2 = 0.0;                    ///< ẍ_s [m/s²]
  double driver_acceleration_m_per_s2 = 0.0;                  ///< ẍ_d [m/s²]

  /// The SI value of channel `c` (one of SensorChannel).
  double value(int c) const noexcept {
    switch (c) {
      case kChannelPlatformDisplacement:
        return platform_displacement_m;
      case kChannelSeatDisplacement:
        return seat_displacement_m;
      case kChannelSeatAcceleration:
        return seat_acceleration_m_per_s2;
      default:
        return driver_acceleration_m_per_s2;
    }
  }
  /// Sets the SI value of channel `c`.
  void set_value(int c, double v) noexcept {
    switch (c) {
      case kChannelPlatformDisplacement:
        platform_displacement_m = v;
        break;
      case kChannelSeatDisplacement:
        seat_displacement_m = v;
        break;
      case kChannelSeatAcceleration:
        seat_acceleration_m_per_s2 = v;
        break;
      default:
        driver_acceleration_m_per_s2 = v;
    }
  }
  /// Stroke (suspension deformation) x = x_s − x_b [m].
  double stroke_m() const noexcept { return seat_displacement_m - platform_displacement_m; }
};

/// One command to the drive. The loop fills command_V and dac_counts (Calibration); the backend
/// sends dac_counts (or, for the simulated plant, applies the voltage those counts produce).
struct Command {
  std::uint32_t seq = 0;              ///< command sequence number (set by the backend)
  std::uint32_t echo_sample_seq = 0;  ///< seq of the sample this command was computed from
  std::int64_t t_host_ns = 0;         ///< host time when the command was issued [ns]
  double command_V = 0.0;             ///< u, drive command [V] (after every supervisor limit)
  std::int32_t dac_counts = 0;        ///< u in DAC counts, already saturated to the DAC range
  bool drive_enable = false;          ///< drive enable (servo on); false = safe state
};

static_assert(std::is_trivially_copyable_v<SensorSample>);
static_assert(std::is_trivially_copyable_v<Command>);

}  // namespace activeseat
