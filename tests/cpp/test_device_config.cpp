// The daemon configuration (device/daemon_config.hpp): every invalid key and value is refused with
// a ConfigError naming the dotted key and the value; defaults come from the documented sources.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "controller_files/controller_file.hpp"
#include "device/backend_factory.hpp"
#include "device/daemon_config.hpp"

namespace activeseat {
namespace {

const std::string kData = ACTIVESEAT_DATA_DIR;

const std::string kBase =
    "backend = \"sim\"\n"
    "controller_file = \"controllers/default.toml\"\n";

DaemonConfig Parse(const std::string& text) { return ParseDaemonConfig(text, "rig.toml", kData); }

// The message of the ConfigError `text` raises ("" if none).
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const IoError& e) {  // a file the config names cannot be read
    return e.what();
  }
  return "";
}

TEST(DeviceConfig, MinimalFileGetsTheDocumentedDefaults) {
  const DaemonConfig c = Parse(kBase);
  const ControllerFile ctrl = LoadControllerFile(kData + "/controllers/default.toml");
  EXPECT_EQ(c.backend, BackendKind::kSim);
  EXPECT_EQ(c.controller_path, kData + "/controllers/default.toml");
  // u_max defaults from the controller file's limit, not from SupervisorConfig's default.
  EXPECT_EQ(c.supervisor.u_max_V, ctrl.controller.u_max_V);
  EXPECT_EQ(c.rt.period_s, 0.002);
  EXPECT_EQ(c.supervisor.sample_time_s, c.rt.period_s);
  EXPECT_EQ(c.sim.sample_time_s, c.rt.period_s);
  EXPECT_DOUBLE_EQ(c.rt.paced_read_timeout_s, 1.5 * c.rt.period_s);
  EXPECT_EQ(c.loop.paced_read_timeout_s, c.rt.paced_read_timeout_s);
  EXPECT_EQ(c.log.dir, kData + "/.");
  EXPECT_EQ(c.control.socket, "/run/activeseat/activeseatd.sock");
  EXPECT_TRUE(c.control.allow_owner);
  EXPECT_TRUE(c.control.allow_root);
  EXPECT_EQ(c.log.format, LogFormat::kHdf5);
  EXPECT_EQ(c.text, kBase);
  EXPECT_FALSE(DrivesRealHardware(c));
}

TEST(DeviceConfig, EveryTableIsRead) {
  const DaemonConfig c =
      Parse(kBase +
            "[rt]\nperiod_s = 0.002\npriority = 0\ncpu = 1\nallow_non_rt = true\n"
            "paced_read_timeout_s = 0.01\njitter_bin_ns = 5000\n"
            "log_ring_capacity = 1024\n"
            "[sim]\ndelay_s = 0.004\nsubsteps = 4\nsine_hz = 3\n"
            "sine_amplitude_m = 0.002\n"
            "[udp]\nbox_address = \"10.0.0.2\"\nbox_port = 4000\nseq_window = 250\n"
            "[calibration.seat_displacement]\nsi_per_volt = -0.05\n"
            "[calibration.output]\npolarity = -1\noffset_V = 0.25\n"
            "[supervisor]\nu_max_V = 5\nstroke_soft_limit_m = 0.02\n"
            "slew_rate_V_per_s = inf\nrequired = [true, true, true, true]\n"
            "[log]\ndir = \"/tmp\"\nformat = \"csv\"\nautostart = true\n"
            "flush_interval_s = 0.5\n"
            "[control]\nsocket = \"/tmp/x.sock\"\nallowed_uids = [1000, 1001]\n"
            "allowed_gids = [20]\nallow_owner = false\nallow_root = false\n");
  EXPECT_EQ(c.rt.priority, 0);
  EXPECT_EQ(c.rt.cpu, 1);
  EXPECT_TRUE(c.rt.allow_non_rt);
  EXPECT_EQ(c.loop.paced_read_timeout_s, 0.01);
  EXPECT_EQ(c.loop.jitter_bin_ns, 5000);
  EXPECT_EQ(c.rt.log_ring_capacity, 1024);
  EXPECT_EQ(c.sim.delay_s, 0.004);
  EXPECT_EQ(c.sim.substeps, 4);
  EXPECT_EQ(c.sim_sine_hz, 3.0);
  EXPECT_EQ(c.sim_sine_amplitude_m, 0.002);
  EXPECT_EQ(c.udp.box_address, "10.0.0.2");
  EXPECT_EQ(c.udp.box_port, 4000);
  EXPECT_EQ(c.udp.seq_window, 250);
  EXPECT_EQ(c.calibration.channels[kChannelSeatDisplacement].si_per_volt, -0.05);
  EXPECT_EQ(c.sim.calibration.channels[kChannelSeatDisplacement].si_per_volt, -0.05);
  EXPECT_EQ(c.calibration.output.polarity, -1.0);
  // The udp safe code is the zero command's DAC code: −round(0.25 V / LSB) with polarity −1 does
  // not apply to the offset, so round(0.25/(20/65536)) = 819.
  EXPECT_EQ(c.udp.safe_dac_counts, 819);
  EXPECT_EQ(c.supervisor.u_max_V, 5.0);
  EXPECT_EQ(c.supervisor.stroke_soft_limit_m, 0.02);
  EXPECT_TRUE(std::isinf(c.supervisor.slew_rate_V_per_s));
  EXPECT_TRUE(c.supervisor.required[kChannelSeatAcceleration]);
  EXPECT_EQ(c.log.dir, "/tmp");
  EXPECT_EQ(c.log.format, LogFormat::kCsv);
  EXPECT_TRUE(c.log.autostart);
  EXPECT_EQ(c.control.socket, "/tmp/x.sock");
  EXPECT_EQ(c.control.allowed_uids, (std::vector<std::int64_t>{1000, 1001}));
  EXPECT_EQ(c.control.allowed_gids, (std::vector<std::int64_t>{20}));
  EXPECT_FALSE(c.control.allow_owner);
  EXPECT_FALSE(c.control.allow_root);
}

TEST(DeviceConfig, RealHardwareIsComediOrUdpToANonLoopbackAddress) {
  const std::string udp = "backend = \"udp\"\ncontroller_file = \"controllers/default.toml\"\n";
  EXPECT_FALSE(DrivesRealHardware(Parse(udp + "[udp]\nbox_port = 4000\n")));
  EXPECT_FALSE(
      DrivesRealHardware(Parse(udp + "[udp]\nbox_address = \"127.0.0.5\"\nbox_port = 1\n")));
  EXPECT_TRUE(
      DrivesRealHardware(Parse(udp + "[udp]\nbox_address = \"192.0.2.1\"\nbox_port = 1\n")));
}

struct BadCase {
  std::string toml;   // appended to kBase unless it replaces it (starts with "!")
  std::string key;    // must appear in the message
  std::string value;  // must appear in the message
};

TEST(DeviceConfig, EveryInvalidKeyAndValueIsNamed) {
  const std::vector<BadCase> cases = {
      // Root.
      {"!controller_file = \"controllers/default.toml\"\n", "backend", "missing"},
      {"!backend = \"can\"\ncontroller_file = \"controllers/default.toml\"\n", "backend", "can"},
      {"!backend = 3\ncontroller_file = \"controllers/default.toml\"\n", "backend", "3"},
      {"!backend = \"sim\"\n", "controller_file", "missing"},
      {"!backend = \"sim\"\ncontroller_file = \"nope.toml\"\n", "controller_file", "nope.toml"},
      {"!backend = \"sim\"\ncontroller_file = \"params/paper_nominal.toml\"\n", "controller_file",
       "paper_nominal.toml"},
      {"format_version = 2\n", "format_version", "2"},
      {"colour = \"red\"\n", "colour", "red"},
      {"!backend = \"comedi\"\ncontroller_file = \"controllers/default.toml\"\n", "comedi",
       "missing"},
      {"!backend = \"replay\"\ncontroller_file = \"controllers/default.toml\"\n", "replay",
       "missing"},
      // [replay] and [comedi]: their own parsers, under the table's name.
      {"[replay]\nloop = true\n", "replay.file", "missing"},
      {"[replay]\nfile = \"x.h5\"\nloop = 1\n", "replay.loop", "1"},
      {"[replay]\nfile = \"x.h5\"\nspeed = 2\n", "replay.speed", "2"},
      {"[replay]\nfile = \"x.h5\"\nstart_offset_s = -1\n", "replay.start_offset_s", "-1"},
      {"[comedi]\ndevice = \"\"\n", "comedi.device", "\"\""},
      {"[comedi]\nboard = 1\n", "comedi.board", "1"},
      {"!backend = \"udp\"\ncontroller_file = \"controllers/default.toml\"\n", "udp", "missing"},
      {"this is not toml\n", "toml", "line"},
      {"rt = 5\n", "rt", "5"},
      // [rt]
      {"[rt]\nperiod_s = 0.001\n", "controller_file", "0.001"},  // controller is at 2 ms
      {"[rt]\nperiod_s = -1\n", "rt.period_s", "-1"},
      {"[rt]\nperiod_s = \"fast\"\n", "rt.period_s", "fast"},
      {"[rt]\npriority = 100\n", "rt.priority", "100"},
      {"[rt]\npriority = 1.5\n", "rt.priority", "1.5"},
      {"[rt]\ncpu = -2\n", "rt.cpu", "-2"},
      {"[rt]\nallow_non_rt = 1\n", "rt.allow_non_rt", "1"},
      {"[rt]\npaced_read_timeout_s = 0\n", "rt.paced_read_timeout_s", "0"},
      {"[rt]\njitter_bin_ns = 0\n", "rt.jitter_bin_ns", "0"},
      {"[rt]\nlog_ring_capacity = 8\n", "rt.log_ring_capacity", "8"},
      {"[rt]\nperiod = 0.002\n", "rt.period", "0.002"},
      // [sim]
      {"[sim]\nsubsteps = 0\n", "sim.substeps", "0"},
      {"[sim]\ndelay_s = -0.001\n", "sim.delay_s", "-0.001"},
      {"[sim]\nsine_hz = 0\n", "sim.sine_hz", "0"},
      {"[sim]\nsine_amplitude_m = -1\n", "sim.sine_amplitude_m", "-1"},
      {"[sim]\nparams_file = \"missing.toml\"\n", "sim.params_file", "missing.toml"},
      {"[sim]\nplant = 1\n", "sim.plant", "1"},
      // [udp]
      {"[udp]\nbox_address = \"localhost\"\nbox_port = 1\n", "udp.box_address", "localhost"},
      {"[udp]\nbox_port = 70000\n", "udp.box_port", "70000"},
      {"[udp]\nbox_port = 1\nlocal_port = -1\n", "udp.local_port", "-1"},
      {"[udp]\nbox_port = 1\nlocal_address = \"x\"\n", "udp.local_address", "x"},
      {"[udp]\nbox_port = 1\nport = 4\n", "udp.port", "4"},
      {"[udp]\nbox_port = 1\nseq_window = 0\n", "udp.seq_window", "0"},
      {"[udp]\nbox_port = 1\nseq_window = 2000000000\n", "udp.seq_window", "2000000000"},
      // [calibration]
      {"[calibration.seat_displacement]\nsi_per_volt = 0\n",
       "calibration.seat_displacement.si_per_volt", "0"},
      {"[calibration.platform_displacement]\nvalid_min_V = 6\n",
       "calibration.platform_displacement.valid_max_V", "5.25"},
      {"[calibration.driver_acceleration]\nadc_volts_per_count = nan\n",
       "calibration.driver_acceleration.adc_volts_per_count", "nan"},
      {"[calibration.seat_acceleration]\ngain = 2\n", "calibration.seat_acceleration.gain", "2"},
      {"[calibration.output]\npolarity = 0.5\n", "calibration.output.polarity", "0.5"},
      {"[calibration.output]\ndac_min_counts = 40000\n", "calibration.output.dac_max_counts",
       "32767"},
      {"[calibration.output]\ndac_volts_per_count = 0\n", "calibration.output.dac_volts_per_count",
       "0"},
      {"[calibration.wheel]\nx = 1\n", "calibration.wheel", "a table"},
      // [supervisor]
      {"[supervisor]\nstroke_soft_limit_m = -0.01\n", "supervisor.stroke_soft_limit_m", "-0.01"},
      {"[supervisor]\nstroke_soft_limit_m = 0.05\n", "supervisor.stroke_hard_limit_m", "0.042"},
      {"[supervisor]\nu_max_V = 0\n", "supervisor.u_max_V", "0"},
      // Physical bounds of the rig (issue 18): the DAC's ±10 V, a stroke of at most 0.5 m.
      {"[supervisor]\nu_max_V = 9260\n", "supervisor.u_max_V", "9260"},
      {"[supervisor]\nstroke_soft_limit_m = 29\nstroke_hard_limit_m = 30\n",
       "supervisor.stroke_soft_limit_m", "29"},
      {"[calibration.output]\ndac_volts_per_count = 1e-4\n", "controller.u_max_V", "9.26"},
      {"[supervisor]\nslew_rate_V_per_s = -5\n", "supervisor.slew_rate_V_per_s", "-5"},
      {"[supervisor]\nramp_s = -1\n", "supervisor.ramp_s", "-1"},
      {"[supervisor]\nmax_missed_samples = -1\n", "supervisor.max_missed_samples", "-1"},
      {"[supervisor]\nmax_consecutive_overruns = -1\n", "supervisor.max_consecutive_overruns",
       "-1"},
      {"[supervisor]\nmax_overruns_per_window = -3\n", "supervisor.max_overruns_per_window", "-3"},
      {"[supervisor]\noverrun_window_cycles = 0\n", "supervisor.overrun_window_cycles", "0"},
      {"[supervisor]\nmin_value = [0, 0, 0]\n", "supervisor.min_value", "an array"},
      {"[supervisor]\nmin_value = [0, 0, 0, \"a\"]\n", "supervisor.min_value[3]", "a"},
      {"[supervisor]\nmax_value = [0.05, -1, 50, 50]\n", "supervisor.max_value[1]", "-1"},
      {"[supervisor]\nmax_rate_per_s = [0, 1, 1, 1]\n", "supervisor.max_rate_per_s[0]", "0"},
      {"[supervisor]\nrequired = [true, true, 1, true]\n", "supervisor.required[2]", "1"},
      {"[supervisor]\nsample_time_s = 0.002\n", "supervisor.sample_time_s", "0.002"},
      // [log]
      {"[log]\nformat = \"parquet\"\n", "log.format", "parquet"},
      {"[log]\ndir = \"\"\n", "log.dir", "\"\""},
      {"[log]\nflush_interval_s = 0\n", "log.flush_interval_s", "0"},
      {"[log]\nautostart = \"yes\"\n", "log.autostart", "yes"},
      {"[log]\nrotate = true\n", "log.rotate", "true"},
      // [control]
      {"[control]\nsocket = \"\"\n", "control.socket", "\"\""},
      {"[control]\nsocket = \"/" + std::string(120, 'a') + "\"\n", "control.socket", "107"},
      {"[control]\nallowed_uids = [-1]\n", "control.allowed_uids[0]", "-1"},
      {"[control]\nallowed_uids = 1000\n", "control.allowed_uids", "1000"},
      {"[control]\nallowed_gids = [\"wheel\"]\n", "control.allowed_gids[0]", "wheel"},
      {"[control]\nallow_owner = 0\n", "control.allow_owner", "0"},
      {"[control]\nmode = 432\n", "control.mode", "432"},
  };
  for (const BadCase& c : cases) {
    const std::string text = c.toml[0] == '!' ? c.toml.substr(1) : kBase + c.toml;
    const std::string msg = ErrorOf(text);
    SCOPED_TRACE(text);
    ASSERT_FALSE(msg.empty()) << "accepted";
    EXPECT_EQ(msg.rfind("rig.toml: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(c.key), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.value), std::string::npos) << msg;
  }
}

// A controller file with an absurd gain, feed-forward or limit is refused for the rig with the
// key named (issue 18), although it is a valid controller file for the simulator.
TEST(DeviceConfig, ARigControllerMeetsPhysicalBounds) {
  const ControllerFile shipped = LoadControllerFile(kData + "/controllers/default.toml");
  const std::string dir = ::testing::TempDir();
  struct Edit {
    std::function<void(AdaptiveWeightedConfig&)> apply;
    std::string key, value;
  };
  const std::vector<Edit> edits = {
      {[](AdaptiveWeightedConfig& c) { c.K[0] = 1e300; }, "controller.K[0]", "1e+300"},
      {[](AdaptiveWeightedConfig& c) { c.K[3] = -2e5; }, "controller.K[3]", "-200000"},
      {[](AdaptiveWeightedConfig& c) { c.friction_compensation_V = 1e300; },
       "controller.friction_compensation_V", "1e+300"},
  };
  int i = 0;
  for (const Edit& e : edits) {
    ControllerFile f = shipped;
    e.apply(f.controller);
    const std::string path = dir + "/absurd_" + std::to_string(i++) + ".toml";
    SaveControllerFile(f, path);
    const std::string msg = ErrorOf("backend = \"sim\"\ncontroller_file = \"" + path + "\"\n");
    SCOPED_TRACE(e.key);
    EXPECT_NE(msg.find("controller_file: " + e.key), std::string::npos) << msg;
    EXPECT_NE(msg.find(e.value), std::string::npos) << msg;
  }
  EXPECT_EQ(ErrorOf(kBase), "");  // the shipped file is within every bound
}

// A 500 Hz log in the io.py CSV layout with the four sensor channels, written as plain text.
std::string WriteReplayLog(const std::string& name, double dt_s) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream out(path);
  out << "# schema = \"plant\"\n# format_version = 1\n"
      << "time,platform_displacement,seat_displacement,seat_acceleration,driver_acceleration\n";
  for (int i = 0; i < 50; ++i)
    out << i * dt_s << "," << 1e-4 * i << "," << 2e-4 * i << ",0.5,-0.5\n";
  return path;
}

TEST(DeviceConfig, ReplayBackendIsBuiltFromItsTable) {
  const std::string log = WriteReplayLog("replay_500hz.csv", 0.002);
  const DaemonConfig c = Parse(
      "backend = \"replay\"\ncontroller_file = "
      "\"controllers/default.toml\"\n[replay]\nfile = \"" +
      log + "\"\nloop = true\n");
  EXPECT_EQ(c.backend, BackendKind::kReplay);
  EXPECT_EQ(c.replay.file, log);
  EXPECT_TRUE(c.replay.loop);
  EXPECT_EQ(c.replay.sample_time_s, c.rt.period_s);  // the loop's period unless given
  EXPECT_FALSE(DrivesRealHardware(c));
  BackendBundle b = MakeBackend(c);
  ASSERT_NE(b.backend, nullptr);
  EXPECT_EQ(b.backend->name(), "replay");
  EXPECT_EQ(b.backend->Configure().status, BackendStatus::kOk);
  b.backend->Shutdown();
}

TEST(DeviceConfig, ReplayLogOfAnotherRateOrMissingIsRefusedAtStart) {
  const std::string log = WriteReplayLog("replay_1khz.csv", 0.001);
  const std::string head =
      "backend = \"replay\"\ncontroller_file = \"controllers/default.toml\"\n[replay]\nfile = ";
  try {
    MakeBackend(Parse(head + "\"" + log + "\"\n"));
    FAIL() << "a 1 kHz log was accepted by a 500 Hz loop";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(log), std::string::npos) << e.what();
  }
  try {
    MakeBackend(Parse(head + "\"no_such_log.csv\"\n"));
    FAIL() << "a missing log was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_log.csv"), std::string::npos) << e.what();
  }
}

TEST(DeviceConfig, ComediBackendIsRealHardwareAndNamesAMissingDevice) {
  const DaemonConfig c = Parse(
      "backend = \"comedi\"\ncontroller_file = \"controllers/default.toml\"\n"
      "[comedi]\ndevice = \"/nonexistent/comedi7\"\n");
  EXPECT_EQ(c.backend, BackendKind::kComedi);
  EXPECT_EQ(c.comedi.device, "/nonexistent/comedi7");
  EXPECT_TRUE(DrivesRealHardware(c));
#ifdef ACTIVESEAT_HAVE_COMEDI
  BackendBundle b = MakeBackend(c);
  ASSERT_NE(b.backend, nullptr);
  const BackendResult r = b.backend->Configure();
  EXPECT_NE(r.status, BackendStatus::kOk);
  EXPECT_NE(r.message.find("/nonexistent/comedi7"), std::string::npos) << r.message;
#endif
}

TEST(DeviceConfig, TheShippedExamplesLoad) {
  for (const char* name : {"sim.toml", "udp.toml"}) {
    SCOPED_TRACE(name);
    const DaemonConfig c = LoadDaemonConfig(kData + "/rig/" + name);
    EXPECT_EQ(c.origin, kData + "/rig/" + name);
    // Not in a world-writable folder (issue 18 item 10: socket squatting).
    EXPECT_EQ(c.control.socket, kDefaultControlSocket);
  }
}

}  // namespace
}  // namespace activeseat
