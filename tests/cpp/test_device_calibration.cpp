// Device core: calibration against the sensor's physical transfer (4–20 mA over 250 Ω), the
// backend lifecycle order, and the clocks.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/config_error.hpp"
#include "device/calibration.hpp"
#include "device/clock.hpp"
#include "device_test_backend.hpp"

namespace activeseat {
namespace {

constexpr double kLsb = 20.0 / 65536.0;  // ±10 V, 16 bit

// Counts of a ±10 V 16-bit ADC for a loop current through the 250 Ω shunt.
std::int32_t CountsForMilliamps(double mA) {
  return static_cast<std::int32_t>(std::lround(mA * 1e-3 * 250.0 / kLsb));
}

TEST(DeviceCalibration, LaserSensorMatchesTheCurrentLoopTransfer) {
  // ILD-type sensor: 4 mA = start, 20 mA = end of a 100 mm range; the default calibration puts
  // value 0 at mid-range (12 mA). So x = (I − 12 mA)/16 mA · 100 mm.
  const Calibration cal;
  for (double mA : {4.0, 6.5, 12.0, 16.0, 19.9}) {
    const double x = cal.ToSi(kChannelPlatformDisplacement, CountsForMilliamps(mA));
    const double expected = (mA - 12.0) / 16.0 * 0.100;
    EXPECT_NEAR(x, expected, 0.025 * kLsb) << mA << " mA";  // one ADC LSB of value
  }
  // The seat sensor has a 200 mm range over the same 16 mA.
  EXPECT_NEAR(cal.ToSi(kChannelSeatDisplacement, CountsForMilliamps(16.0)), 0.050, 0.05 * kLsb);
}

TEST(DeviceCalibration, ErrorValueBrokenWireAndOverrangeAreInvalid) {
  const Calibration cal;
  // 3.75 mA is the ILD1402 error value; 0 mA a broken wire; 3.5 mA and 21.5 mA outside the
  // NAMUR-style 3.6–21 mA window.
  for (double mA : {3.75, 0.0, 3.5, 21.5})
    EXPECT_TRUE(std::isnan(cal.ToSi(kChannelSeatDisplacement, CountsForMilliamps(mA)))) << mA;
  // Just inside the window, away from the error band: valid.
  EXPECT_FALSE(std::isnan(cal.ToSi(kChannelSeatDisplacement, CountsForMilliamps(3.65))));
  EXPECT_FALSE(std::isnan(cal.ToSi(kChannelSeatDisplacement, CountsForMilliamps(20.9))));
}

TEST(DeviceCalibration, ApplySetsValidBitsAndKeepsDeviceBits) {
  const Calibration cal;
  SensorSample s;
  s.status = kStatusEstop | kStatusDriveEnabled | kStatusAllChannelsValid;
  s.raw_counts = {CountsForMilliamps(12.0), CountsForMilliamps(3.75), cal.VoltsToCounts(2, 1.0),
                  cal.VoltsToCounts(3, -0.5)};
  cal.Apply(s);
  EXPECT_NEAR(s.platform_displacement_m, 0.0, 0.025 * kLsb);
  EXPECT_TRUE(std::isnan(s.seat_displacement_m));
  EXPECT_NEAR(s.seat_acceleration_m_per_s2, 10.0, 10 * kLsb);  // 10 m/s² per V
  EXPECT_NEAR(s.driver_acceleration_m_per_s2, -5.0, 10 * kLsb);
  EXPECT_EQ(s.status & kStatusAllChannelsValid, 0b1101u);
  EXPECT_TRUE(s.status & kStatusEstop);
  EXPECT_TRUE(s.status & kStatusDriveEnabled);
}

TEST(DeviceCalibration, ToCountsInvertsToSiWithinHalfAnLsb) {
  const Calibration cal;
  for (int c = 0; c < kNumSensorChannels; ++c) {
    const double scale = std::fabs(cal.config().channels[c].si_per_volt);
    for (int i = -40; i <= 40; ++i) {
      const double v = (c < 2 ? 0.001 : 0.5) * i;
      EXPECT_NEAR(cal.ToSi(c, cal.ToCounts(c, v)), v, 0.5 * kLsb * scale * (1 + 1e-9))
          << c << " " << v;
    }
  }
}

TEST(DeviceCalibration, OutputCountsSaturateAndFollowPolarity) {
  CalibrationConfig cfg;
  Calibration cal(cfg);
  EXPECT_EQ(cal.CommandToCounts(5.0), 16384);  // 5 V / (20 V / 65536)
  EXPECT_EQ(cal.CommandToCounts(-10.0), -32768);
  EXPECT_EQ(cal.CommandToCounts(12.0), 32767);  // clamped to the DAC range
  EXPECT_EQ(cal.CommandToCounts(NAN), 0);       // the zero command
  EXPECT_DOUBLE_EQ(cal.CountsToCommand(16384), 5.0);
  cfg.output.polarity = -1.0;
  cfg.output.offset_V = 0.05;  // drive analog offset compensation
  Calibration neg(cfg);
  EXPECT_EQ(neg.CommandToCounts(5.0), std::lround((-5.0 + 0.05) / kLsb));
  EXPECT_NEAR(neg.CountsToCommand(neg.CommandToCounts(2.0)), 2.0, kLsb);
  EXPECT_EQ(neg.CommandToCounts(0.0), std::lround(0.05 / kLsb));
}

void ExpectField(const CalibrationConfig& cfg, const std::string& field) {
  try {
    Validate(cfg);
    FAIL() << "expected ConfigError for " << field;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(DeviceCalibration, InvalidFieldsAreNamed) {
  CalibrationConfig c;
  c.channels[2].si_per_volt = 0.0;
  ExpectField(c, "channels[2].si_per_volt");
  c = {};
  c.channels[1].valid_max_V = c.channels[1].valid_min_V;
  ExpectField(c, "channels[1].valid_max_V");
  c = {};
  c.channels[0].adc_volts_per_count = NAN;
  ExpectField(c, "channels[0].adc_volts_per_count");
  c = {};
  c.channels[3].has_error_value = true;
  c.channels[3].error_tolerance_V = -1.0;
  ExpectField(c, "channels[3].error_tolerance_V");
  c = {};
  c.output.polarity = 0.5;
  ExpectField(c, "output.polarity");
  c = {};
  c.output.dac_max_counts = c.output.dac_min_counts;
  ExpectField(c, "output.dac_max_counts");
  c = {};
  c.output.offset_V = 11.0;  // zero command beyond the DAC range
  ExpectField(c, "output.offset_V");
  EXPECT_THROW(Calibration{c}, ConfigError);
  EXPECT_NO_THROW(Validate(CalibrationConfig{}));
}

TEST(DeviceBackend, LifecycleOrderAndSafeWriteInDeactivate) {
  const Calibration cal;
  test_support::ScriptedBackend b(cal, nullptr, 0.002);
  SensorSample s;
  Command c;
  c.drive_enable = true;
  EXPECT_EQ(b.read(s, 0), ReadStatus::kNotReady);
  EXPECT_EQ(b.write_safe(), WriteStatus::kNotReady);
  EXPECT_EQ(b.Activate().status, BackendStatus::kWrongState);
  EXPECT_EQ(b.Deactivate().status, BackendStatus::kWrongState);
  ASSERT_TRUE(b.Configure().ok());
  EXPECT_EQ(b.state(), LifecycleState::kInactive);
  EXPECT_EQ(b.Configure().status, BackendStatus::kWrongState);
  EXPECT_EQ(b.read(s, 0), ReadStatus::kOk);        // inactive: sensors may be read
  EXPECT_EQ(b.write(c), WriteStatus::kNotActive);  // ... but the drive is not commanded
  EXPECT_EQ(b.writes, 0);
  ASSERT_TRUE(b.Activate().ok());
  EXPECT_EQ(b.write(c), WriteStatus::kOk);
  EXPECT_FALSE(b.last_was_safe);
  const long safe_before = b.safe_writes;
  ASSERT_TRUE(b.Deactivate().ok());
  EXPECT_TRUE(b.safe_written_in_deactivate);  // written before OnDeactivate ran
  EXPECT_EQ(b.safe_writes, safe_before + 1);
  EXPECT_EQ(b.write(c), WriteStatus::kNotActive);
  ASSERT_TRUE(b.Activate().ok());
  EXPECT_EQ(b.write(c), WriteStatus::kOk);
  ASSERT_TRUE(b.Shutdown().ok());  // from active: deactivates (safe write) first
  EXPECT_TRUE(b.last_was_safe);
  EXPECT_EQ(b.state(), LifecycleState::kFinalized);
  EXPECT_EQ(b.write(c), WriteStatus::kNotActive);
  EXPECT_TRUE(b.Shutdown().ok());  // idempotent
}

TEST(DeviceClock, FakeClockMovesOnlyForwardAndOnlyWhenAsked) {
  FakeClock c(1000);
  EXPECT_EQ(c.now_ns(), 1000);
  c.sleep_until(500);  // in the past: no change
  EXPECT_EQ(c.now_ns(), 1000);
  c.sleep_until(5000);
  EXPECT_EQ(c.now_ns(), 5000);
  c.advance(-10);
  EXPECT_EQ(c.now_ns(), 5000);
  c.advance(7);
  EXPECT_EQ(c.now_ns(), 5007);
}

TEST(DeviceClock, MonotonicClockSleepsAtLeastUntilTheDeadline) {
  MonotonicClock c;
  const std::int64_t t0 = c.now_ns();
  const std::int64_t target = t0 + 2000000;  // 2 ms
  c.sleep_until(target);
  EXPECT_GE(c.now_ns(), target);  // absolute sleep never returns early (no upper bound asserted)
  c.sleep_until(t0);              // a past deadline returns
  EXPECT_GE(c.now_ns(), target);
}

}  // namespace
}  // namespace activeseat
