#include "device/daq_channel_map.hpp"

#include <cmath>
#include <limits>

#include "common/config_error.hpp"
#include "device/backend_table_reader.hpp"

namespace activeseat {

namespace {

constexpr const char* kChannelNames[kNumSensorChannels] = {
    "platform_displacement", "seat_displacement", "seat_acceleration", "driver_acceleration"};

void ValidateAnalog(const std::string& f, const DaqAnalogChannel& c) {
  if (c.subdevice < -1)
    throw ConfigError(f + "subdevice",
                      "= " + std::to_string(c.subdevice) + " (must be >= 0, or -1 = auto)");
  if (c.channel < 0)
    throw ConfigError(f + "channel", "= " + std::to_string(c.channel) + " (must be >= 0)");
  if (c.range < 0)
    throw ConfigError(f + "range", "= " + std::to_string(c.range) + " (must be >= 0)");
  const int r = static_cast<int>(c.reference);
  if (r < 0 || r > 3)
    throw ConfigError(f + "reference", "= " + std::to_string(r) + " (must be 0..3)");
}

void ValidateDigital(const std::string& f, const DaqDigitalLine& d) {
  if (!d.used) return;
  if (d.subdevice < -1)
    throw ConfigError(f + "subdevice",
                      "= " + std::to_string(d.subdevice) + " (must be >= 0, or -1 = auto)");
  if (d.channel < 0)
    throw ConfigError(f + "channel", "= " + std::to_string(d.channel) + " (must be >= 0)");
}

void ParseAnalog(const toml::table& t, const std::string& name, bool input, DaqAnalogChannel* c) {
  BackendTableReader r(t, name);
  if (input)
    r.CheckKnown({"used", "subdevice", "channel", "range", "reference"});
  else
    r.CheckKnown({"subdevice", "channel", "range", "reference"});
  if (input) r.Bool("used", &c->used);
  r.Integer("subdevice", &c->subdevice, -1, 1 << 20);
  r.Integer("channel", &c->channel, 0, 1 << 20);
  r.Integer("range", &c->range, 0, 1 << 20);
  std::string ref;
  r.String("reference", &ref);
  if (ref.empty() && !r.Has("reference")) return;
  if (ref == "ground")
    c->reference = AnalogReference::kGround;
  else if (ref == "common")
    c->reference = AnalogReference::kCommon;
  else if (ref == "diff")
    c->reference = AnalogReference::kDifferential;
  else if (ref == "other")
    c->reference = AnalogReference::kOther;
  else
    throw ConfigError(r.Name("reference"),
                      "= \"" + ref + "\" (allowed: \"ground\", \"common\", \"diff\", \"other\")");
}

void ParseDigital(const toml::table& t, const std::string& name, DaqDigitalLine* d) {
  BackendTableReader r(t, name);
  r.CheckKnown({"subdevice", "channel", "active_high"});
  d->used = true;
  r.Integer("subdevice", &d->subdevice, -1, 1 << 20);
  r.Integer("channel", &d->channel, 0, 1 << 20);
  r.Bool("active_high", &d->active_high);
}

bool Contains(const DaqRange& r, double lo, double hi) {
  const double lo_r = std::min(r.min_V, r.max_V), hi_r = std::max(r.min_V, r.max_V);
  return lo >= lo_r && hi <= hi_r;
}

std::string RangeText(const DaqRange& r) {
  return "[" + FormatValue(r.min_V) + ", " + FormatValue(r.max_V) + "] V";
}

}  // namespace

std::array<DaqAnalogChannel, kNumSensorChannels> ComediBackendConfig::DefaultInputs() {
  std::array<DaqAnalogChannel, kNumSensorChannels> in{};
  for (int c = 0; c < kNumSensorChannels; ++c) in[c].channel = c;
  return in;
}

const char* SensorChannelName(int c) noexcept {
  return c >= 0 && c < kNumSensorChannels ? kChannelNames[c] : "unknown";
}

void Validate(const ComediBackendConfig& config) {
  if (config.device.empty()) throw ConfigError("device", "is empty (must name a comedi device)");
  for (int c = 0; c < kNumSensorChannels; ++c)
    ValidateAnalog(std::string("inputs.") + kChannelNames[c] + ".", config.inputs[c]);
  ValidateAnalog("output.", config.output);
  ValidateDigital("drive_enable.", config.drive_enable);
  ValidateDigital("estop.", config.estop);
  Prefixed("calibration.", [&] { Validate(config.calibration); });
}

ComediBackendConfig ParseComediBackendConfig(const toml::table& table, std::string_view prefix) {
  ComediBackendConfig c;
  BackendTableReader r(table, prefix);
  r.CheckKnown({"device", "use_card_calibration", "inputs", "output", "drive_enable", "estop"});
  r.String("device", &c.device);
  if (c.device.empty() && r.Has("device"))
    throw ConfigError(r.Name("device"), "= \"\" (must name a comedi device)");
  r.Bool("use_card_calibration", &c.use_card_calibration);
  if (const toml::table* in = r.Table("inputs")) {
    BackendTableReader ri(*in, r.Name("inputs"));
    ri.CheckKnown({kChannelNames[0], kChannelNames[1], kChannelNames[2], kChannelNames[3]});
    for (int ch = 0; ch < kNumSensorChannels; ++ch)
      if (const toml::table* t = ri.Table(kChannelNames[ch]))
        ParseAnalog(*t, ri.Name(kChannelNames[ch]), true, &c.inputs[ch]);
  }
  if (const toml::table* t = r.Table("output")) ParseAnalog(*t, r.Name("output"), false, &c.output);
  if (const toml::table* t = r.Table("drive_enable"))
    ParseDigital(*t, r.Name("drive_enable"), &c.drive_enable);
  if (const toml::table* t = r.Table("estop")) ParseDigital(*t, r.Name("estop"), &c.estop);
  try {
    Validate(c);
  } catch (const ConfigError& e) {  // name the key with the table's prefix
    throw ConfigError(r.Name(e.field().c_str()), e.message());
  }
  return c;
}

double DaqPolynomial::Evaluate(double x) const noexcept {
  const double d = x - expansion_origin;
  double y = 0.0;
  for (int i = order; i >= 0; --i) y = y * d + coefficients[static_cast<std::size_t>(i)];
  return y;
}

DaqPolynomial LinearToVolts(const DaqRange& range, std::uint32_t maxdata) noexcept {
  DaqPolynomial p;
  p.order = 1;
  p.coefficients = {range.min_V, (range.max_V - range.min_V) / maxdata, 0.0, 0.0};
  return p;
}

DaqPolynomial LinearFromVolts(const DaqRange& range, std::uint32_t maxdata) noexcept {
  DaqPolynomial p;
  p.order = 1;
  p.expansion_origin = range.min_V;
  p.coefficients = {0.0, maxdata / (range.max_V - range.min_V), 0.0, 0.0};
  return p;
}

std::int32_t InvalidReadingCounts(const Calibration& cal, int c) noexcept {
  const ChannelCalibration& ch = cal.config().channels[c];
  const double span = ch.valid_max_V - ch.valid_min_V;
  for (double v : {ch.valid_max_V + span + 1.0, ch.valid_min_V - span - 1.0}) {
    const std::int32_t n = cal.VoltsToCounts(c, v);
    if (std::isnan(cal.ToSi(c, n))) return n;
  }
  for (std::int32_t n :
       {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()})
    if (std::isnan(cal.ToSi(c, n))) return n;
  return std::numeric_limits<std::int32_t>::min();  // unreachable for a validated calibration
}

DaqChannelMap::DaqChannelMap(const ComediBackendConfig& config,
                             const std::array<DaqChannelInfo, kNumSensorChannels>& inputs,
                             const DaqChannelInfo& output)
    : cfg_(config), cal_(config.calibration), in_(inputs), out_(output) {
  Validate(cfg_);
  for (int c = 0; c < kNumSensorChannels; ++c) {
    invalid_[c] = InvalidReadingCounts(cal_, c);
    if (!cfg_.inputs[c].used) continue;
    const std::string f = std::string("inputs.") + kChannelNames[c] + ".";
    if (in_[c].maxdata < 1) throw ConfigError(f + "channel", "has maxdata 0");
    const ChannelCalibration& ch = cal_.config().channels[c];
    if (!Contains(in_[c].range, ch.valid_min_V, ch.valid_max_V))
      throw ConfigError(f + "range", "= " + std::to_string(cfg_.inputs[c].range) + " spans " +
                                         RangeText(in_[c].range) +
                                         ", which does not contain the valid window [" +
                                         FormatValue(ch.valid_min_V) + ", " +
                                         FormatValue(ch.valid_max_V) + "] V of the calibration");
  }
  if (out_.maxdata < 1) throw ConfigError("output.channel", "has maxdata 0");
  const OutputCalibration& o = cal_.config().output;
  const double lo = o.dac_min_counts * o.dac_volts_per_count;
  const double hi = o.dac_max_counts * o.dac_volts_per_count;
  if (!Contains(out_.range, lo, hi))
    throw ConfigError("output.range",
                      "= " + std::to_string(cfg_.output.range) + " spans " + RangeText(out_.range) +
                          ", which does not contain the DAC span [" + FormatValue(lo) + ", " +
                          FormatValue(hi) + "] V of the output calibration");
  safe_raw_ = OutputRaw(OutputVolts(cal_.CommandToCounts(0.0)));
}

double DaqChannelMap::InputVolts(int c, std::uint32_t raw) const noexcept {
  if (!cfg_.inputs[c].used || raw == 0 || raw >= in_[c].maxdata) return std::nan("");
  return in_[c].to_volts.Evaluate(static_cast<double>(raw));
}

std::int32_t DaqChannelMap::InputCounts(int c, std::uint32_t raw) const noexcept {
  const double v = InputVolts(c, raw);
  return std::isnan(v) ? invalid_[c] : cal_.VoltsToCounts(c, v);
}

double DaqChannelMap::OutputVolts(std::int32_t dac_counts) const noexcept {
  return dac_counts * cal_.config().output.dac_volts_per_count;
}

std::uint32_t DaqChannelMap::OutputRaw(double volts) const noexcept {
  if (!std::isfinite(volts)) return safe_raw_;
  const double raw = std::round(out_.from_volts.Evaluate(volts));
  if (!(raw > 0.0)) return 0;
  if (raw >= out_.maxdata) return out_.maxdata;
  return static_cast<std::uint32_t>(raw);
}

}  // namespace activeseat
