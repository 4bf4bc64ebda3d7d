// The `comedi` backend: analog in and out of a DAQ card through comedilib. Built only when
// comedilib is found (ACTIVESEAT_HAVE_COMEDI); its configuration and conversions are in
// daq_channel_map.hpp, which builds everywhere.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "device/daq_channel_map.hpp"
#include "device/io_backend.hpp"

namespace activeseat {

/// Counters of the I/O paths.
struct ComediBackendStats {
  std::uint64_t reads = 0;         ///< samples read
  std::uint64_t read_errors = 0;   ///< failed comedi_do_insnlist / comedi_dio_read calls
  std::uint64_t writes = 0;        ///< commands written (write and write_safe)
  std::uint64_t write_errors = 0;  ///< failed comedi_data_write / comedi_dio_write calls
};

/// Laser displacement sensors (4–20 mA over a shunt → volts), accelerometers and the servo drive's
/// analog torque command on a comedi DAQ card, read and written synchronously once per cycle.
///
/// Configure opens the device (comedi_open) and checks, naming the config field in its error:
/// the device file exists and is a comedi device ("device"), every used channel's subdevice has
/// the right type (AI for inputs, AO for the output, DIO/DI/DO for the lines; -1 finds the first
/// of that type), the channel exists, the range index exists and is in volts, the analog
/// reference is supported, and the ranges fit the rig calibration (DaqChannelMap). It then takes
/// the card's calibration polynomials when asked and available (soft calibration file, else the
/// driver's hardware calibration; the linear range map otherwise), configures the digital lines'
/// directions and writes the safe output. The backend does not pace the loop (the RT loop sleeps
/// on CLOCK_MONOTONIC) and has no hardware watchdog: wire the drive enable through the e-stop
/// chain.
///
/// read(): one comedi_do_insnlist with one INSN_READ per used input channel (one system call),
/// plus comedi_dio_read of the e-stop line if configured; seq counts reads, t_device_ns is the
/// host CLOCK_MONOTONIC time. A saturated converter (raw 0 or maxdata) or an unused channel gives
/// counts the calibration reads as invalid. write(): comedi_data_write of the command's DAC code
/// (as volts, dac_counts·dac_volts_per_count, converted to the card's raw code) and the drive
/// enable line. write_safe(): the zero-command code and drive enable released; Deactivate() calls
/// it before it returns (IoBackend). read, write and write_safe are RT-safe (noexcept, no
/// allocation, only comedi ioctls and clock_gettime).
class ComediBackend final : public IoBackend {
 public:
  /// Validates `config` (ConfigError naming the field); opens nothing yet.
  explicit ComediBackend(const ComediBackendConfig& config);
  ~ComediBackend() override;

  ReadStatus read(SensorSample& sample, std::int64_t timeout_ns) noexcept override;
  WriteStatus write(const Command& command) noexcept override;
  WriteStatus write_safe() noexcept override;
  BackendCapabilities caps() const noexcept override { return {false, false}; }
  std::string name() const override { return "comedi"; }

  const ComediBackendStats& stats() const noexcept { return stats_; }
  /// The channel map with the card's converters (after configure; nullptr before).
  const DaqChannelMap* channel_map() const noexcept { return map_.get(); }

 protected:
  BackendResult OnConfigure() override;
  BackendResult OnActivate() override;
  BackendResult OnDeactivate() override;
  BackendResult OnShutdown() override;

 private:
  struct Impl;  // comedilib handles (comedilib.h stays out of this header)
  WriteStatus Output(std::uint32_t raw, bool enable) noexcept;

  ComediBackendConfig cfg_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<DaqChannelMap> map_;
  std::uint32_t seq_ = 0;
  bool enabled_ = false;
  ComediBackendStats stats_;
};

}  // namespace activeseat
