// Per-channel conversion between device counts, volts and SI units.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "device/sensor_sample.hpp"

namespace activeseat {

/// One analog input channel: ADC counts → volts → SI.
///   volts = adc_volts_per_count·counts + adc_offset_V,
///   value = (volts − sensor_zero_V)·si_per_volt.
/// A sample is valid when volts lies in [valid_min_V, valid_max_V] and is not within
/// error_tolerance_V of error_value_V (when has_error_value). Defaults: a laser displacement sensor
/// with a 4–20 mA output over a 250 Ω shunt (1–5 V for a 100 mm range, centred at 3 V, 0.025 m/V),
/// read by a ±10 V 16-bit ADC; the NAMUR-style window 3.6–21 mA (0.9–5.25 V) and the ILD1402 error
/// value 3.75 mA (0.9375 V) (design notes §3 item 7).
struct ChannelCalibration {
  /// ADC LSB [V/count], finite and != 0. Default 20 V / 65536 (±10 V, 16 bit).
  double adc_volts_per_count = 20.0 / 65536.0;
  double adc_offset_V = 0.0;   ///< ADC offset [V], finite.
  double sensor_zero_V = 3.0;  ///< sensor output at value 0 [V], finite.
  /// Scale [SI unit per V], finite and != 0 (its sign sets the polarity). Default 0.1 m / 4 V.
  double si_per_volt = 0.025;
  double valid_min_V = 0.9;         ///< lower end of the valid window [V], finite, < valid_max_V.
  double valid_max_V = 5.25;        ///< upper end of the valid window [V], finite.
  bool has_error_value = true;      ///< whether the sensor outputs a dedicated error value
  double error_value_V = 0.9375;    ///< that error value [V], finite.
  double error_tolerance_V = 0.01;  ///< half-width of the error band [V], finite and >= 0.
};

/// The analog output to the drive: volts → DAC counts.
///   counts = round((sign·command_V·volts_per_V + offset_V)/dac_volts_per_count), clamped to
///   [dac_min_counts, dac_max_counts].
struct OutputCalibration {
  double dac_volts_per_count = 20.0 / 65536.0;  ///< DAC LSB [V/count], finite and > 0.
  double offset_V = 0.0;                        ///< drive analog offset compensation [V], finite.
  double polarity = 1.0;  ///< +1 or −1: sign of the drive input for a positive command.
  std::int32_t dac_min_counts = -32768;  ///< lowest DAC code, < dac_max_counts.
  std::int32_t dac_max_counts = 32767;   ///< highest DAC code.
};

/// The calibration of every channel, from the rig configuration. Defaults: the two laser
/// displacement sensors (the seat's over a 200 mm range, 0.05 m/V) and two ±5 V accelerometers of
/// 10 m/s² per V centred at 0 V (valid window ±10 V, no error value).
struct CalibrationConfig {
  std::array<ChannelCalibration, kNumSensorChannels> channels = DefaultChannels();
  OutputCalibration output;

  static std::array<ChannelCalibration, kNumSensorChannels> DefaultChannels();
};

/// Throws ConfigError naming the first invalid field, e.g. "channels[1].si_per_volt".
void Validate(const CalibrationConfig& config);

/// Applies a validated CalibrationConfig. All conversions are RT-safe (noexcept, no allocation).
class Calibration {
 public:
  /// Validates `config` (ConfigError naming the field).
  explicit Calibration(const CalibrationConfig& config = {});

  /// Fills the SI values and the channel-valid bits of `sample` from its raw_counts. An invalid
  /// channel gets the value NaN and a cleared valid bit. RT-safe.
  void Apply(SensorSample& sample) const noexcept;
  /// SI value of `counts` on channel `c`, NaN if outside the valid window or at the error value.
  double ToSi(int c, std::int32_t counts) const noexcept;
  /// Voltage of `counts` on channel `c` [V].
  double ToVolts(int c, std::int32_t counts) const noexcept;
  /// The counts an ideal ADC reads for SI value `value` on channel `c` (rounded, saturated to the
  /// int32 range); the inverse of ToSi up to one LSB. Used by simulated devices. RT-safe.
  std::int32_t ToCounts(int c, double value) const noexcept;
  /// The counts an ideal ADC reads for a voltage `volts` on channel `c` (e.g. the error value).
  std::int32_t VoltsToCounts(int c, double volts) const noexcept;

  /// DAC counts for command `command_V` (clamped to the DAC range; NaN gives the zero code).
  std::int32_t CommandToCounts(double command_V) const noexcept;
  /// The command voltage [V] that DAC code `counts` stands for (inverse of CommandToCounts).
  double CountsToCommand(std::int32_t counts) const noexcept;

  const CalibrationConfig& config() const noexcept { return cfg_; }

 private:
  CalibrationConfig cfg_;
};

}  // namespace activeseat
