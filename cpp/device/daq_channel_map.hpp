// The DAQ card side of the comedi backend that needs no comedilib: its configuration, the
// mapping of the rig's channels to card channels, and the raw-sample ↔ volts ↔ count conversions.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "device/calibration.hpp"
#include "device/sensor_sample.hpp"

namespace toml {
inline namespace v3 {
class table;  // toml++ 3.x (Debian 12: 3.3, Debian 13: 3.4); checked in the .cpp
}  // namespace v3
}  // namespace toml

namespace activeseat {

/// Analog reference of a card channel (comedi AREF_GROUND, AREF_COMMON, AREF_DIFF, AREF_OTHER).
enum class AnalogReference : int { kGround = 0, kCommon = 1, kDifferential = 2, kOther = 3 };

/// One analog channel of the card.
struct DaqAnalogChannel {
  bool used = true;    ///< false: the channel is not read (its sample is invalid, NaN)
  int subdevice = -1;  ///< comedi subdevice index, >= 0; -1 = the card's first AI (AO) subdevice
  int channel = 0;     ///< channel index on that subdevice, >= 0 (checked against the card)
  int range = 0;       ///< index into the subdevice's range table, >= 0 (checked, must be volts)
  AnalogReference reference = AnalogReference::kGround;  ///< ground-referenced by default
};

/// One digital line (drive enable out, e-stop in).
struct DaqDigitalLine {
  bool used = false;        ///< false: no such line (default)
  int subdevice = -1;       ///< comedi subdevice index, >= 0; -1 = the card's first DIO subdevice
  int channel = 0;          ///< bit index on that subdevice, >= 0
  bool active_high = true;  ///< the asserted level is 1 (true) or 0 (false)
};

/// Settings of ComediBackend (TOML table `[comedi]`, see ParseComediBackendConfig).
/// Defaults: /dev/comedi0; the four sensor channels on AI channels 0–3 of the first AI
/// subdevice, range 0 (on NI M-series cards ±10 V), ground-referenced; the drive command on AO
/// channel 0 of the first AO subdevice, range 0; no drive-enable or e-stop line.
struct ComediBackendConfig {
  std::string device = "/dev/comedi0";  ///< comedi device file, non-empty
  /// Sensor channels in SensorChannel order (TOML names platform_displacement,
  /// seat_displacement, seat_acceleration, driver_acceleration).
  std::array<DaqAnalogChannel, kNumSensorChannels> inputs = DefaultInputs();
  DaqAnalogChannel output;  ///< the servo drive's analog torque command (±10 V typical)
  /// Drive-enable output: asserted while the supervisor enables the drive, released by
  /// write_safe (and therefore by deactivate, before it returns).
  DaqDigitalLine drive_enable;
  DaqDigitalLine estop;  ///< e-stop input: asserted → SensorSample kStatusEstop
  /// Use the card's calibration polynomials (comedi soft-calibration file from
  /// comedi_soft_calibrate, or the driver's hardware calibration) when available; otherwise, or
  /// when false, the linear map of the range table (comedi_to_phys / comedi_from_phys).
  bool use_card_calibration = true;
  /// The rig's calibration (the daemon's `[calibration]` table, not parsed from
  /// `[comedi]`): input volts become SensorSample::raw_counts through
  /// Calibration::VoltsToCounts, and Command::dac_counts become output volts through
  /// dac_volts_per_count, so the RT loop's Calibration sees the same counts as with any backend.
  CalibrationConfig calibration;

  static std::array<DaqAnalogChannel, kNumSensorChannels> DefaultInputs();
};

/// Throws ConfigError naming the first invalid field (e.g. "inputs.seat_displacement.channel",
/// "calibration.channels[1].si_per_volt").
void Validate(const ComediBackendConfig& config);

/// Parses the TOML table of the comedi backend (`[comedi]`); `prefix` (e.g.
/// "comedi") is prepended to the field names of the errors. Keys: device (string),
/// use_card_calibration (bool), sub-tables inputs.<channel name> and output {used (inputs
/// only), subdevice, channel, range, reference = "ground"|"common"|"diff"|"other"}, and
/// drive_enable / estop {subdevice, channel, active_high} (a present table means used = true).
/// Absent keys keep the defaults; unknown keys, wrong types and invalid values throw ConfigError
/// naming the key (e.g. "comedi.inputs.seat_displacement.range"). The result's
/// calibration is the default: the caller sets it from the rig's calibration.
ComediBackendConfig ParseComediBackendConfig(const toml::table& table, std::string_view prefix);

/// TOML / error-message name of sensor channel `c` (io.py column name, "platform_displacement"...).
const char* SensorChannelName(int c) noexcept;

/// A conversion polynomial y = Σ_{i=0..order} c_i·(x − x0)^i (comedi_polynomial_t), order 0..3.
struct DaqPolynomial {
  std::array<double, 4> coefficients{};  ///< c_0..c_3
  double expansion_origin = 0.0;         ///< x0
  int order = 1;
  double Evaluate(double x) const noexcept;
};

/// One entry of a comedi range table (comedi_range), in volts.
struct DaqRange {
  double min_V = -10.0;
  double max_V = 10.0;
};

/// raw → volts of a linear range: v = min + (max − min)·raw/maxdata (comedi_to_phys).
DaqPolynomial LinearToVolts(const DaqRange& range, std::uint32_t maxdata) noexcept;
/// volts → raw of a linear range: raw = (v − min)·maxdata/(max − min) (comedi_from_phys).
DaqPolynomial LinearFromVolts(const DaqRange& range, std::uint32_t maxdata) noexcept;

/// What configure learned about one analog channel of the card.
struct DaqChannelInfo {
  std::uint32_t maxdata = 65535;  ///< largest raw sample value
  DaqRange range;
  DaqPolynomial to_volts = LinearToVolts(DaqRange{}, 65535);      ///< raw → volts
  DaqPolynomial from_volts = LinearFromVolts(DaqRange{}, 65535);  ///< volts → raw (output)
};

/// Counts that the calibration of channel `c` reads as invalid (NaN): a voltage well outside its
/// valid window. Used for unused channels, converter saturation and NaN log values.
std::int32_t InvalidReadingCounts(const Calibration& calibration, int c) noexcept;

/// The channel map with its converters, built once in configure (non-RT), applied per cycle
/// (RT-safe: noexcept, no allocation).
class DaqChannelMap {
 public:
  /// Checks the card's ranges against the rig calibration: each used input range must contain
  /// that channel's valid window [valid_min_V, valid_max_V] (ConfigError
  /// "inputs.<name>.range"), the output range must contain the DAC span
  /// [dac_min_counts, dac_max_counts]·dac_volts_per_count ("output.range"), and maxdata >= 1.
  DaqChannelMap(const ComediBackendConfig& config,
                const std::array<DaqChannelInfo, kNumSensorChannels>& inputs,
                const DaqChannelInfo& output);

  /// Volts of a raw input sample on channel `c`; NaN at raw 0 and raw maxdata (the converter is
  /// saturated: comedi's COMEDI_OOR_NAN behaviour) and for an unused channel.
  double InputVolts(int c, std::uint32_t raw) const noexcept;
  /// SensorSample::raw_counts for a raw input sample: Calibration::VoltsToCounts of InputVolts,
  /// or InvalidReadingCounts when that is NaN.
  std::int32_t InputCounts(int c, std::uint32_t raw) const noexcept;
  /// Output volts of DAC code `dac_counts` (Command::dac_counts): dac_counts·dac_volts_per_count.
  double OutputVolts(std::int32_t dac_counts) const noexcept;
  /// Raw output sample for `volts`: from_volts, rounded, clamped to [0, maxdata].
  std::uint32_t OutputRaw(double volts) const noexcept;
  /// Raw output sample of the safe output: the zero command, Calibration::CommandToCounts(0)
  /// (0 V unless the calibration compensates a drive offset).
  std::uint32_t SafeOutputRaw() const noexcept { return safe_raw_; }

  const Calibration& calibration() const noexcept { return cal_; }

 private:
  ComediBackendConfig cfg_;
  Calibration cal_;
  std::array<DaqChannelInfo, kNumSensorChannels> in_;
  DaqChannelInfo out_;
  std::array<std::int32_t, kNumSensorChannels> invalid_{};
  std::uint32_t safe_raw_ = 0;
};

}  // namespace activeseat
