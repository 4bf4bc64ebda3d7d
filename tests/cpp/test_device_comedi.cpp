// The comedi backend without hardware: its channel map and converters against hand-computed
// values, the range checks against the rig calibration, the config parser, and (when comedilib is
// built in) configure on a missing /dev/comedi0 — the CI situation — with an error naming the
// field. The loopback test on a lab PC with the comedi_test driver is in docs/rig.md.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "common/config_error.hpp"
#include "device/daq_channel_map.hpp"
#ifdef ACTIVESEAT_HAVE_COMEDI
#include <comedilib.h>

#include "device/comedi_backend.hpp"
#endif

namespace activeseat {
namespace {

// A ±10 V, 16-bit card (NI M-series style): maxdata 65535, range 0 = [-10, 10] V.
DaqChannelInfo Card16() {
  DaqChannelInfo i;
  i.maxdata = 65535;
  i.range = {-10.0, 10.0};
  i.to_volts = LinearToVolts(i.range, i.maxdata);
  i.from_volts = LinearFromVolts(i.range, i.maxdata);
  return i;
}

std::array<DaqChannelInfo, kNumSensorChannels> Inputs16() {
  return {Card16(), Card16(), Card16(), Card16()};
}

TEST(DeviceComedi, LinearConvertersMatchHandComputedValues) {
  // comedi_to_phys: v = min + (max − min)·raw/maxdata.
  const DaqPolynomial to = LinearToVolts({-10.0, 10.0}, 65535);
  EXPECT_DOUBLE_EQ(to.Evaluate(0), -10.0);
  EXPECT_DOUBLE_EQ(to.Evaluate(65535), 10.0);
  EXPECT_NEAR(to.Evaluate(32768), 0.00015259021896696368, 1e-15);  // 655360/65535 − 10
  EXPECT_NEAR(LinearToVolts({-5.0, 5.0}, 4095).Evaluate(1000), -2.557997557997558, 1e-14);
  EXPECT_NEAR(LinearToVolts({0.0, 5.0}, 4095).Evaluate(4095), 5.0, 1e-14);
  // comedi_from_phys: raw = (v − min)·maxdata/(max − min).
  const DaqPolynomial from = LinearFromVolts({-10.0, 10.0}, 65535);
  EXPECT_NEAR(from.Evaluate(5.0), 49151.25, 1e-9);
  EXPECT_NEAR(from.Evaluate(0.0), 32767.5, 1e-9);
  EXPECT_NEAR(from.Evaluate(-10.0), 0.0, 1e-9);
  // A calibration polynomial y = Σ c_i (x − x0)^i: 1 + 2·2 + 3·2² = 17.
  DaqPolynomial p;
  p.order = 2;
  p.expansion_origin = 10.0;
  p.coefficients = {1.0, 2.0, 3.0, 99.0};  // c_3 beyond the order is ignored
  EXPECT_DOUBLE_EQ(p.Evaluate(12.0), 17.0);
  p.order = 3;
  EXPECT_DOUBLE_EQ(p.Evaluate(12.0), 17.0 + 99.0 * 8.0);
}

TEST(DeviceComedi, ChannelMapTurnsRawSamplesIntoTheCalibrationsCounts) {
  ComediBackendConfig cfg;  // default calibration: 20/65536 V per count, no offset
  cfg.inputs[kChannelSeatAcceleration].used = false;
  DaqChannelMap map(cfg, Inputs16(), Card16());
  const Calibration& cal = map.calibration();
  // raw 49151 → 4.9999237048905165 V → 16383.75 counts → 16384.
  EXPECT_NEAR(map.InputVolts(kChannelPlatformDisplacement, 49151), 4.9999237048905165, 1e-12);
  EXPECT_EQ(map.InputCounts(kChannelPlatformDisplacement, 49151), 16384);
  // raw 40000 → 2.2072175173571367 V → 7232.61 counts → 7233.
  EXPECT_EQ(map.InputCounts(kChannelSeatDisplacement, 40000), 7233);
  // Saturated converter (raw 0 or maxdata) and an unused channel: invalid, NaN after calibration.
  for (std::uint32_t raw : {0u, 65535u}) {
    EXPECT_TRUE(std::isnan(map.InputVolts(kChannelPlatformDisplacement, raw)));
    EXPECT_TRUE(std::isnan(cal.ToSi(kChannelPlatformDisplacement,
                                    map.InputCounts(kChannelPlatformDisplacement, raw))));
  }
  EXPECT_TRUE(std::isnan(
      cal.ToSi(kChannelSeatAcceleration, map.InputCounts(kChannelSeatAcceleration, 40000))));
  // Output: DAC code → volts (code·20/65536) → raw (volts + 10)·65535/20, rounded.
  EXPECT_DOUBLE_EQ(map.OutputVolts(16384), 5.0);
  EXPECT_EQ(map.OutputRaw(5.0), 49151u);                     // 49151.25
  EXPECT_EQ(map.OutputRaw(-0.5), 31129u);                    // 31129.125
  EXPECT_EQ(map.OutputRaw(map.OutputVolts(32767)), 65534u);  // 9.99969 V → 65534.00002
  EXPECT_EQ(map.OutputRaw(map.OutputVolts(-32768)), 0u);
  EXPECT_EQ(map.OutputRaw(50.0), 65535u);  // clamped
  EXPECT_EQ(map.OutputRaw(-50.0), 0u);
  EXPECT_EQ(map.OutputRaw(NAN), map.SafeOutputRaw());
  EXPECT_EQ(map.SafeOutputRaw(), 32768u);  // 0 V: 32767.5 rounds up
}

TEST(DeviceComedi, CardCalibrationPolynomialsAreUsed) {
  ComediBackendConfig cfg;
  std::array<DaqChannelInfo, kNumSensorChannels> in = Inputs16();
  DaqPolynomial p;  // v = 0.001 + 3e-4·(raw − 32768) + 1e-10·(raw − 32768)²
  p.order = 2;
  p.expansion_origin = 32768.0;
  p.coefficients = {0.001, 3e-4, 1e-10, 0.0};
  in[kChannelSeatDisplacement].to_volts = p;
  DaqChannelInfo out = Card16();
  DaqPolynomial q;  // raw = 32000 + 3000·v
  q.coefficients = {32000.0, 3000.0, 0.0, 0.0};
  out.from_volts = q;
  cfg.calibration.output.offset_V = 0.5;  // drive offset compensation: safe code at 0.5 V
  DaqChannelMap map(cfg, in, out);
  EXPECT_NEAR(map.InputVolts(kChannelSeatDisplacement, 40000), 2.1758301824, 1e-12);
  EXPECT_EQ(map.InputCounts(kChannelSeatDisplacement, 40000), 7130);  // 7129.76
  EXPECT_EQ(map.OutputRaw(2.0), 38000u);
  // CommandToCounts(0) = round(0.5·65536/20) = 1638 → 1638·20/65536 V → 32000 + 1499.63 → 33500.
  EXPECT_EQ(map.SafeOutputRaw(), 33500u);
}

TEST(DeviceComedi, RangesMustFitTheCalibration) {
  ComediBackendConfig cfg;
  std::array<DaqChannelInfo, kNumSensorChannels> in = Inputs16();
  in[kChannelSeatDisplacement].range = {-1.0, 1.0};  // a ±1 V range for a 1–5 V laser sensor
  try {
    DaqChannelMap map(cfg, in, Card16());
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "inputs.seat_displacement.range") << e.what();
    EXPECT_NE(std::string(e.what()).find("[0.9, 5.25] V"), std::string::npos) << e.what();
  }
  cfg.inputs[kChannelSeatDisplacement].used = false;  // an unused channel is not checked
  EXPECT_NO_THROW(DaqChannelMap(cfg, in, Card16()));
  DaqChannelInfo out = Card16();
  out.range = {0.0, 10.0};  // unipolar AO for a ±10 V DAC span
  try {
    DaqChannelMap map(cfg, Inputs16(), out);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "output.range") << e.what();
  }
}

TEST(DeviceComedi, ValidateNamesTheField) {
  auto field = [](const ComediBackendConfig& c) -> std::string {
    try {
      Validate(c);
    } catch (const ConfigError& e) {
      return e.field();
    }
    return "";
  };
  ComediBackendConfig c;
  EXPECT_EQ(field(c), "");
  c.device = "";
  EXPECT_EQ(field(c), "device");
  c = {};
  c.inputs[kChannelSeatDisplacement].channel = -1;
  EXPECT_EQ(field(c), "inputs.seat_displacement.channel");
  c = {};
  c.inputs[kChannelDriverAcceleration].range = -2;
  EXPECT_EQ(field(c), "inputs.driver_acceleration.range");
  c = {};
  c.output.subdevice = -5;
  EXPECT_EQ(field(c), "output.subdevice");
  c = {};
  c.drive_enable.used = true;
  c.drive_enable.channel = -1;
  EXPECT_EQ(field(c), "drive_enable.channel");
  c = {};
  c.calibration.output.polarity = 0.5;
  EXPECT_EQ(field(c), "calibration.output.polarity");
}

TEST(DeviceComedi, ParseReadsEveryKeyAndNamesEveryBadOne) {
  auto parse = [](const std::string& text) {
    return ParseComediBackendConfig(toml::parse(text), "backend.comedi");
  };
  const ComediBackendConfig c = parse(R"(
device = "/dev/comedi1"
use_card_calibration = false
[inputs.platform_displacement]
subdevice = 0
channel = 4
range = 1
reference = "diff"
[inputs.seat_acceleration]
used = false
[output]
subdevice = 1
channel = 1
reference = "ground"
[drive_enable]
subdevice = 2
channel = 3
active_high = false
[estop]
channel = 5
)");
  EXPECT_EQ(c.device, "/dev/comedi1");
  EXPECT_FALSE(c.use_card_calibration);
  EXPECT_EQ(c.inputs[kChannelPlatformDisplacement].subdevice, 0);
  EXPECT_EQ(c.inputs[kChannelPlatformDisplacement].channel, 4);
  EXPECT_EQ(c.inputs[kChannelPlatformDisplacement].range, 1);
  EXPECT_EQ(c.inputs[kChannelPlatformDisplacement].reference, AnalogReference::kDifferential);
  EXPECT_EQ(c.inputs[kChannelSeatDisplacement].channel, 1);  // default: AI channel = index
  EXPECT_TRUE(c.inputs[kChannelSeatDisplacement].used);
  EXPECT_FALSE(c.inputs[kChannelSeatAcceleration].used);
  EXPECT_EQ(c.output.subdevice, 1);
  EXPECT_EQ(c.output.channel, 1);
  EXPECT_TRUE(c.drive_enable.used);
  EXPECT_EQ(c.drive_enable.subdevice, 2);
  EXPECT_EQ(c.drive_enable.channel, 3);
  EXPECT_FALSE(c.drive_enable.active_high);
  EXPECT_TRUE(c.estop.used);
  EXPECT_EQ(c.estop.subdevice, -1);
  EXPECT_EQ(c.estop.channel, 5);
  const ComediBackendConfig d = parse("");
  EXPECT_EQ(d.device, "/dev/comedi0");
  EXPECT_FALSE(d.drive_enable.used);

  const std::pair<const char*, const char*> bad[] = {
      {"devices = \"x\"", "backend.comedi.devices"},
      {"device = 0", "backend.comedi.device"},
      {"device = \"\"", "backend.comedi.device"},
      {"use_card_calibration = \"yes\"", "backend.comedi.use_card_calibration"},
      {"inputs = 3", "backend.comedi.inputs"},
      {"[inputs.seat]\nchannel = 1", "backend.comedi.inputs.seat"},
      {"[inputs.seat_displacement]\nchan = 1", "backend.comedi.inputs.seat_displacement.chan"},
      {"[inputs.seat_displacement]\nchannel = -1",
       "backend.comedi.inputs.seat_displacement.channel"},
      {"[inputs.seat_displacement]\nchannel = 1.5",
       "backend.comedi.inputs.seat_displacement.channel"},
      {"[inputs.seat_displacement]\nrange = -1", "backend.comedi.inputs.seat_displacement.range"},
      {"[inputs.seat_displacement]\nsubdevice = -2",
       "backend.comedi.inputs.seat_displacement.subdevice"},
      {"[inputs.seat_displacement]\nreference = \"single\"",
       "backend.comedi.inputs.seat_displacement.reference"},
      {"[inputs.seat_displacement]\nused = 1", "backend.comedi.inputs.seat_displacement.used"},
      {"[output]\nused = false", "backend.comedi.output.used"},
      {"[output]\nrange = \"a\"", "backend.comedi.output.range"},
      {"[drive_enable]\nactive_high = 1", "backend.comedi.drive_enable.active_high"},
      {"[drive_enable]\nline = 1", "backend.comedi.drive_enable.line"},
      {"[estop]\nchannel = -3", "backend.comedi.estop.channel"},
  };
  for (const auto& [text, f] : bad) {
    try {
      parse(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), f) << text << " → " << e.what();
    }
  }
}

#ifdef ACTIVESEAT_HAVE_COMEDI
// comedilib's own converters (comedi_to_phys / comedi_from_phys on a range table entry,
// comedi_to_physical / comedi_from_physical on a calibration polynomial) need no device: they are
// a second implementation to check the channel map's against.
TEST(DeviceComedi, ConvertersAgreeWithComedilib) {
  comedi_set_global_oor_behavior(COMEDI_OOR_NAN);
  struct Case {
    double min, max;
    lsampl_t maxdata;
  };
  for (const Case& k : {Case{-10.0, 10.0, 65535}, Case{-5.0, 5.0, 4095}, Case{0.0, 5.0, 65535},
                        Case{-0.2, 0.2, 65535}}) {
    comedi_range r{k.min, k.max, UNIT_volt};
    const DaqPolynomial to = LinearToVolts({k.min, k.max}, k.maxdata);
    const DaqPolynomial from = LinearFromVolts({k.min, k.max}, k.maxdata);
    for (lsampl_t raw = 1; raw < k.maxdata; raw += 37)
      ASSERT_NEAR(to.Evaluate(raw), comedi_to_phys(raw, &r, k.maxdata), 1e-12 * (k.max - k.min))
          << raw;
    EXPECT_TRUE(std::isnan(comedi_to_phys(0, &r, k.maxdata)));  // what InputVolts mirrors
    EXPECT_TRUE(std::isnan(comedi_to_phys(k.maxdata, &r, k.maxdata)));
    for (double v = k.min - 0.37; v < k.max + 0.4; v += (k.max - k.min) / 997.3) {
      double raw = std::round(from.Evaluate(v));
      raw = std::clamp(raw, 0.0, static_cast<double>(k.maxdata));
      ASSERT_EQ(static_cast<lsampl_t>(raw), comedi_from_phys(v, &r, k.maxdata)) << v;
    }
  }
  // The channel map's output path on a ±10 V, 16-bit AO against comedi_from_phys.
  ComediBackendConfig cfg;
  DaqChannelMap map(cfg, Inputs16(), Card16());
  comedi_range r10{-10.0, 10.0, UNIT_volt};
  for (std::int32_t code = -32768; code <= 32767; code += 101)
    ASSERT_EQ(map.OutputRaw(map.OutputVolts(code)),
              comedi_from_phys(map.OutputVolts(code), &r10, 65535))
        << code;
  // A calibration polynomial (order 2, as comedi_soft_calibrate writes them).
  comedi_polynomial_t p{};
  p.order = 2;
  p.expansion_origin = 32767.5;
  p.coefficients[0] = 0.0012;
  p.coefficients[1] = 3.0518e-4;
  p.coefficients[2] = -2.1e-12;
  DaqPolynomial q;
  q.order = 2;
  q.expansion_origin = p.expansion_origin;
  q.coefficients = {p.coefficients[0], p.coefficients[1], p.coefficients[2], 0.0};
  for (lsampl_t raw = 0; raw <= 65535; raw += 113)
    ASSERT_NEAR(q.Evaluate(raw), comedi_to_physical(raw, &p), 1e-12) << raw;
}

void ExpectMissingDevice(const std::string& path) {
  ComediBackendConfig cfg;
  cfg.device = path;
  ComediBackend b(cfg);
  const BackendResult r = b.Configure();
  EXPECT_EQ(r.status, BackendStatus::kError);
  EXPECT_EQ(r.message.rfind("device = \"" + path + "\": cannot open", 0), 0u) << r.message;
  EXPECT_EQ(b.state(), LifecycleState::kUnconfigured);
  EXPECT_EQ(b.channel_map(), nullptr);
  SensorSample s;
  EXPECT_EQ(b.read(s, 0), ReadStatus::kNotReady);
  EXPECT_EQ(b.write(Command{}), WriteStatus::kNotActive);
  EXPECT_EQ(b.write_safe(), WriteStatus::kNotReady);
  EXPECT_EQ(b.Activate().status, BackendStatus::kWrongState);
  EXPECT_TRUE(b.Shutdown().ok());
  EXPECT_EQ(b.state(), LifecycleState::kFinalized);
}

TEST(DeviceComedi, ConfigureOnAMissingDeviceNamesTheField) {
  ExpectMissingDevice("/nonexistent/comedi7");
  struct stat st {};
  if (stat("/dev/comedi0", &st) == 0) GTEST_SKIP() << "/dev/comedi0 exists on this machine";
  ExpectMissingDevice("/dev/comedi0");  // the CI situation: no comedi driver loaded
}

// Lab only (docs/rig.md): with the comedi_test driver loaded and ACTIVESEAT_COMEDI_LOOPBACK set
// to its device file, AI channel 0 reads back what AO channel 0 was last given. Every command
// written must come back within the two converters' quantisation, and deactivate must leave the
// safe output (0 V). Skipped everywhere else (CI has no comedi modules).
TEST(DeviceComedi, LabLoopbackOnTheComediTestDriver) {
  const char* dev = std::getenv("ACTIVESEAT_COMEDI_LOOPBACK");
  if (!dev || !*dev) GTEST_SKIP() << "set ACTIVESEAT_COMEDI_LOOPBACK=/dev/comediN (comedi_test)";
  ComediBackendConfig cfg;
  cfg.device = dev;
  for (auto& in : cfg.inputs) in.used = false;
  cfg.inputs[kChannelSeatAcceleration] = {true, 0, 0, 0, AnalogReference::kGround};  // ±10 V
  cfg.output = {true, 1, 0, 0, AnalogReference::kGround};
  ComediBackend b(cfg);
  const BackendResult r = b.Configure();
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(b.Activate().ok());
  const Calibration cal(cfg.calibration);
  const double lsb = 20.0 / 65535.0 + 20.0 / 65536.0;  // card LSB + calibration grid
  SensorSample s;
  for (double v : {-7.5, -2.0, 0.0, 0.001, 3.3, 9.0}) {
    Command c;
    c.drive_enable = true;
    c.dac_counts = cal.CommandToCounts(v);
    ASSERT_EQ(b.write(c), WriteStatus::kOk);
    ASSERT_EQ(b.read(s, 0), ReadStatus::kOk);
    EXPECT_NEAR(cal.ToVolts(kChannelSeatAcceleration, s.raw_counts[kChannelSeatAcceleration]), v,
                1.5 * lsb)
        << v;
    EXPECT_TRUE(s.status & kStatusDriveEnabled);
  }
  ASSERT_TRUE(b.Deactivate().ok());
  ASSERT_EQ(b.read(s, 0), ReadStatus::kOk);
  EXPECT_NEAR(cal.ToVolts(kChannelSeatAcceleration, s.raw_counts[kChannelSeatAcceleration]), 0.0,
              1.5 * lsb);
  EXPECT_FALSE(s.status & kStatusDriveEnabled);
  EXPECT_EQ(b.write(Command{}), WriteStatus::kNotActive);
}
#endif

}  // namespace
}  // namespace activeseat
