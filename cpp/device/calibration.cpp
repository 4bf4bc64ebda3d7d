#include "device/calibration.hpp"

#include <cmath>
#include <limits>

#include "common/config_error.hpp"

namespace activeseat {

std::array<ChannelCalibration, kNumSensorChannels> CalibrationConfig::DefaultChannels() {
  std::array<ChannelCalibration, kNumSensorChannels> c{};
  c[kChannelSeatDisplacement].si_per_volt = 0.05;  // 200 mm over 4 V
  for (int i : {kChannelSeatAcceleration, kChannelDriverAcceleration}) {
    c[i].sensor_zero_V = 0.0;
    c[i].si_per_volt = 10.0;
    c[i].valid_min_V = -10.0;
    c[i].valid_max_V = 10.0;
    c[i].has_error_value = false;
  }
  return c;
}

void Validate(const CalibrationConfig& config) {
  for (int i = 0; i < kNumSensorChannels; ++i) {
    const ChannelCalibration& c = config.channels[i];
    const std::string f = "channels[" + std::to_string(i) + "].";
    RequireFinite(f + "adc_volts_per_count", c.adc_volts_per_count);
    if (c.adc_volts_per_count == 0.0)
      throw ConfigError(f + "adc_volts_per_count", "= 0 (must be non-zero)");
    RequireFinite(f + "adc_offset_V", c.adc_offset_V);
    RequireFinite(f + "sensor_zero_V", c.sensor_zero_V);
    RequireFinite(f + "si_per_volt", c.si_per_volt);
    if (c.si_per_volt == 0.0) throw ConfigError(f + "si_per_volt", "= 0 (must be non-zero)");
    RequireFinite(f + "valid_min_V", c.valid_min_V);
    RequireFinite(f + "valid_max_V", c.valid_max_V);
    if (!(c.valid_min_V < c.valid_max_V))
      throw ConfigError(f + "valid_max_V",
                        "= " + FormatValue(c.valid_max_V) +
                            " (must exceed valid_min_V = " + FormatValue(c.valid_min_V) + ")");
    if (c.has_error_value) {
      RequireFinite(f + "error_value_V", c.error_value_V);
      RequireNonNegative(f + "error_tolerance_V", c.error_tolerance_V);
    }
  }
  const OutputCalibration& o = config.output;
  RequirePositive("output.dac_volts_per_count", o.dac_volts_per_count);
  RequireFinite("output.offset_V", o.offset_V);
  if (o.polarity != 1.0 && o.polarity != -1.0)
    throw ConfigError("output.polarity", "= " + FormatValue(o.polarity) + " (must be +1 or -1)");
  if (!(o.dac_min_counts < o.dac_max_counts))
    throw ConfigError("output.dac_max_counts", "= " + std::to_string(o.dac_max_counts) +
                                                   " (must exceed dac_min_counts = " +
                                                   std::to_string(o.dac_min_counts) + ")");
  const double zero = std::round(o.offset_V / o.dac_volts_per_count);
  if (zero < o.dac_min_counts || zero > o.dac_max_counts)
    throw ConfigError("output.offset_V", "= " + FormatValue(o.offset_V) +
                                             " (the zero command lies outside the DAC range)");
}

Calibration::Calibration(const CalibrationConfig& config) : cfg_(config) { Validate(cfg_); }

double Calibration::ToVolts(int c, std::int32_t counts) const noexcept {
  const ChannelCalibration& ch = cfg_.channels[c];
  return ch.adc_volts_per_count * counts + ch.adc_offset_V;
}

double Calibration::ToSi(int c, std::int32_t counts) const noexcept {
  const ChannelCalibration& ch = cfg_.channels[c];
  const double v = ToVolts(c, counts);
  if (!(v >= ch.valid_min_V && v <= ch.valid_max_V)) return std::nan("");
  if (ch.has_error_value && std::fabs(v - ch.error_value_V) <= ch.error_tolerance_V)
    return std::nan("");
  return (v - ch.sensor_zero_V) * ch.si_per_volt;
}

namespace {
std::int32_t SaturatingRound(double x) noexcept {
  constexpr double lo = std::numeric_limits<std::int32_t>::min();
  constexpr double hi = std::numeric_limits<std::int32_t>::max();
  if (std::isnan(x)) return 0;
  const double r = std::round(x);
  if (r <= lo) return std::numeric_limits<std::int32_t>::min();
  if (r >= hi) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(r);
}
}  // namespace

std::int32_t Calibration::VoltsToCounts(int c, double volts) const noexcept {
  const ChannelCalibration& ch = cfg_.channels[c];
  return SaturatingRound((volts - ch.adc_offset_V) / ch.adc_volts_per_count);
}

std::int32_t Calibration::ToCounts(int c, double value) const noexcept {
  const ChannelCalibration& ch = cfg_.channels[c];
  return VoltsToCounts(c, value / ch.si_per_volt + ch.sensor_zero_V);
}

void Calibration::Apply(SensorSample& s) const noexcept {
  s.status &= ~static_cast<std::uint32_t>(kStatusAllChannelsValid);
  for (int c = 0; c < kNumSensorChannels; ++c) {
    const double v = ToSi(c, s.raw_counts[c]);
    s.set_value(c, v);
    if (!std::isnan(v)) s.status |= kStatusChannelValid0 << c;
  }
}

std::int32_t Calibration::CommandToCounts(double command_V) const noexcept {
  const OutputCalibration& o = cfg_.output;
  const double u = std::isfinite(command_V) ? command_V : 0.0;
  const double counts = std::round((o.polarity * u + o.offset_V) / o.dac_volts_per_count);
  if (counts <= o.dac_min_counts) return o.dac_min_counts;
  if (counts >= o.dac_max_counts) return o.dac_max_counts;
  return static_cast<std::int32_t>(counts);
}

double Calibration::CountsToCommand(std::int32_t counts) const noexcept {
  const OutputCalibration& o = cfg_.output;
  return (counts * o.dac_volts_per_count - o.offset_V) * o.polarity;
}

}  // namespace activeseat
