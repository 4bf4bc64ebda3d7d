// The telemetry writer (device/telemetry_writer.hpp): files read back (HDF5 with the C API, CSV
// with a parser written here) equal the records pushed; ring overflows are counted into the
// metadata; a loop that faults loses no record before (or at) the fault.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "controller_files/controller_file.hpp"
#include "device/rt_loop.hpp"
#include "device/sim_backend.hpp"
#include "device/telemetry_writer.hpp"
#include "plant/sine_excitation.hpp"
#include "runtime/adaptive_weighted_controller.hpp"

namespace activeseat {
namespace {

using json = nlohmann::json;

std::string TempPath(const std::string& name) {
  return "/tmp/activeseat_test_" + std::to_string(::getpid()) + "_" + name;
}

// A record whose every field is a distinct function of i (so a swapped column would show).
LogRecord MakeRecord(std::uint64_t i) {
  LogRecord r;
  r.cycle = i;
  r.t_scheduled_ns = 1000000000LL + static_cast<std::int64_t>(i) * 2000000;
  r.t_wake_ns = r.t_scheduled_ns + 1234 + static_cast<std::int64_t>(i % 7);
  r.latency_ns = 1234 + static_cast<std::int64_t>(i % 7);
  r.prev_exec_ns = 5000 + static_cast<std::int64_t>(i % 11);
  r.missed_cycles = static_cast<std::int32_t>(i % 3 == 0);
  r.missed_total = i / 3 + 1;  // Σ over j <= i of (j % 3 == 0)
  r.read_status = i % 5 == 0 ? ReadStatus::kNoNewSample : ReadStatus::kOk;
  r.write_status = WriteStatus::kOk;
  r.sample.seq = static_cast<std::uint32_t>(i + 100);
  r.sample.status = 0xF;
  r.sample.t_host_ns = r.t_wake_ns + 10;
  r.sample.t_device_ns = static_cast<std::int64_t>(i) * 2000000;
  r.sample.platform_displacement_m = 0.001 * std::sin(0.01 * static_cast<double>(i));
  r.sample.seat_displacement_m = 0.002 * std::cos(0.01 * static_cast<double>(i));
  r.sample.seat_acceleration_m_per_s2 = 0.5 + 1e-3 * static_cast<double>(i);
  r.sample.driver_acceleration_m_per_s2 = -0.25 + 2e-3 * static_cast<double>(i);
  r.controller_command_V = 0.1 * static_cast<double>(i % 13);
  r.controller_rho = 0.5 + 1e-4 * static_cast<double>(i);
  r.command.command_V = 0.05 * static_cast<double>(i % 13);
  r.command.dac_counts = static_cast<std::int32_t>(i % 13) * 164;
  r.command.drive_enable = i % 2 == 1;
  r.state = static_cast<SupervisorState>(i % 5);
  r.faults = i % 17 == 0 ? kFaultStroke : 0u;
  r.latched_faults = static_cast<std::uint32_t>(i % 4);
  r.ramp_gain = static_cast<double>(i % 100) / 100.0;
  r.controller_signals.deformation_rate_m_per_s = 1e-5 * static_cast<double>(i);
  r.controller_signals.acceleration_m_per_s2 = -1e-5 * static_cast<double>(i);
  r.controller_signals.x3_m_per_s2 = 3e-6 * static_cast<double>(i);
  r.controller_signals.x4_m = 4e-6 * static_cast<double>(i);
  r.controller_signals.command_unsaturated_V = 7e-3 * static_cast<double>(i);
  r.controller_signals.enable_gain = 1.0;
  return r;
}

// The expected file value of `column` for record i, written out independently of the writer's
// column table.
std::map<std::string, double> Expected(const LogRecord& r, double T) {
  return {
      {"time", static_cast<double>(r.cycle + r.missed_total) * T},  // the slot, gaps kept
      {"deformation", r.sample.seat_displacement_m - r.sample.platform_displacement_m},
      {"platform_displacement", r.sample.platform_displacement_m},
      {"seat_displacement", r.sample.seat_displacement_m},
      {"seat_acceleration", r.sample.seat_acceleration_m_per_s2},
      {"driver_acceleration", r.sample.driver_acceleration_m_per_s2},
      {"command", r.command.command_V},
      {"cycle", static_cast<double>(r.cycle)},
      {"sequence", static_cast<double>(r.sample.seq)},
      {"t_scheduled_ns", static_cast<double>(r.t_scheduled_ns)},
      {"t_wake_ns", static_cast<double>(r.t_wake_ns)},
      {"t_host_ns", static_cast<double>(r.sample.t_host_ns)},
      {"t_device_ns", static_cast<double>(r.sample.t_device_ns)},
      {"latency_ns", static_cast<double>(r.latency_ns)},
      {"exec_ns", static_cast<double>(r.prev_exec_ns)},
      {"missed_cycles", static_cast<double>(r.missed_cycles)},
      {"read_status", static_cast<double>(static_cast<int>(r.read_status))},
      {"write_status", static_cast<double>(static_cast<int>(r.write_status))},
      {"sample_status", static_cast<double>(r.sample.status)},
      {"last_command_seq", static_cast<double>(r.sample.last_command_seq)},
      {"drive_enable", r.command.drive_enable ? 1.0 : 0.0},
      {"dac_counts", static_cast<double>(r.command.dac_counts)},
      {"supervisor_state", static_cast<double>(static_cast<int>(r.state))},
      {"faults", static_cast<double>(r.faults)},
      {"latched_faults", static_cast<double>(r.latched_faults)},
      {"ramp_gain", r.ramp_gain},
      {"controller_command", r.controller_command_V},
      {"controller_status", static_cast<double>(static_cast<int>(r.controller_status))},
      {"rho", r.controller_rho},
      {"controller_deformation_rate", r.controller_signals.deformation_rate_m_per_s},
      {"controller_acceleration", r.controller_signals.acceleration_m_per_s2},
      {"controller_x3", r.controller_signals.x3_m_per_s2},
      {"controller_x4", r.controller_signals.x4_m},
      {"controller_command_unsaturated", r.controller_signals.command_unsaturated_V},
      {"controller_enable_gain", r.controller_signals.enable_gain},
  };
}

std::string ReadStringAttr(hid_t obj, const char* name) {
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  if (a < 0) return "";
  const hid_t t = H5Aget_type(a);
  std::string s(H5Tget_size(t), '\0');
  H5Aread(a, t, s.data());
  H5Tclose(t);
  H5Aclose(a);
  return s.substr(0, s.find('\0'));
}

struct Hdf5Contents {
  json meta;
  std::map<std::string, std::vector<double>> columns;
  std::map<std::string, std::string> units;
};

Hdf5Contents ReadHdf5(const std::string& path) {
  Hdf5Contents c;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path;
  if (f < 0) return c;
  c.meta = json::parse(ReadStringAttr(f, "metadata"));
  for (const auto& name : c.meta["columns"]) {
    const std::string n = name.get<std::string>();
    const hid_t d = H5Dopen2(f, ("/signals/" + n).c_str(), H5P_DEFAULT);
    EXPECT_GE(d, 0) << n;
    const hid_t s = H5Dget_space(d);
    hsize_t dims[1] = {0};
    H5Sget_simple_extent_dims(s, dims, nullptr);
    std::vector<double> v(dims[0]);
    if (dims[0] > 0) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    c.columns[n] = v;
    c.units[n] = ReadStringAttr(d, "unit");
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return c;
}

// The io.py CSV layout: "# key = <JSON>" lines, a header row, rows.
Hdf5Contents ReadCsv(const std::string& path) {
  Hdf5Contents c;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::vector<std::string> names;
  json meta = json::object();
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      const auto eq = line.find(" = ");
      meta[line.substr(2, eq - 2)] = json::parse(line.substr(eq + 3));
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    if (names.empty()) {
      while (std::getline(ss, cell, ',')) names.push_back(cell);
      continue;
    }
    std::size_t i = 0;
    while (std::getline(ss, cell, ','))
      c.columns[names.at(i++)].push_back(std::strtod(cell.c_str(), nullptr));
    EXPECT_EQ(i, names.size());
  }
  c.meta = meta;
  return c;
}

void ExpectEqualsRecords(const Hdf5Contents& c, const std::vector<LogRecord>& recs, double T) {
  ASSERT_EQ(c.columns.size(), TelemetryColumns().size());
  ASSERT_EQ(c.columns.size(), Expected(LogRecord{}, T).size());
  for (const auto& [name, values] : c.columns) ASSERT_EQ(values.size(), recs.size()) << name;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    for (const auto& [name, e] : Expected(recs[i], T)) {
      auto it = c.columns.find(name);
      ASSERT_NE(it, c.columns.end()) << "column " << name << " missing";
      // Exact: float64 datasets, and %.17g in CSV, round-trip every double.
      ASSERT_EQ(it->second[i], e) << name << " row " << i;
    }
  }
}

TEST(DeviceTelemetry, Hdf5FileEqualsTheRecordsPushed) {
  const std::string path = TempPath("a.h5");
  LogRing<LogRecord> ring(10000);
  TelemetryWriter w(ring, 0.002, 10000, 0.05);
  w.Start();
  w.Open(path, LogFormat::kHdf5, R"({"config": "backend = \"sim\"", "version": "x"})");
  w.AddEvent("armed by test");
  std::vector<LogRecord> recs;
  for (std::uint64_t i = 0; i < 9000; ++i) {  // > 2 chunks of 4096 rows
    recs.push_back(MakeRecord(i));
    ASSERT_TRUE(ring.push(recs.back()));
    if (i % 1000 == 0) usleep(3000);  // let the writer thread interleave
  }
  const TelemetryFileStatus st = w.Close();
  w.Stop();
  EXPECT_FALSE(st.active);
  EXPECT_EQ(st.records, recs.size());
  EXPECT_EQ(st.overflows, 0u);
  const Hdf5Contents c = ReadHdf5(path);
  ExpectEqualsRecords(c, recs, 0.002);
  EXPECT_EQ(c.meta["schema"], "plant");
  EXPECT_EQ(c.meta["format_version"], 1);
  EXPECT_EQ(c.meta["sample_rate_hz"], 500.0);
  EXPECT_EQ(c.meta["config"], "backend = \"sim\"");
  EXPECT_EQ(c.meta["version"], "x");
  EXPECT_EQ(c.meta["records"], recs.size());
  EXPECT_EQ(c.meta["log_overflows"], 0);
  EXPECT_EQ(c.meta["complete"], true);
  ASSERT_EQ(c.meta["events"].size(), 1u);
  EXPECT_NE(c.meta["events"][0].get<std::string>().find("armed by test"), std::string::npos);
  EXPECT_EQ(c.units.at("time"), "s");
  EXPECT_EQ(c.units.at("seat_acceleration"), "m/s²");
  EXPECT_EQ(c.units.at("command"), "V");
  EXPECT_EQ(c.meta["units"]["deformation"], "m");
  std::remove(path.c_str());
}

TEST(DeviceTelemetry, CsvFileEqualsTheRecordsPushed) {
  const std::string path = TempPath("a.csv");
  LogRing<LogRecord> ring(4096);
  TelemetryWriter w(ring, 0.001, 10000, 0.05);
  w.Start();
  w.Open(path, LogFormat::kCsv, "{}");
  std::vector<LogRecord> recs;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    recs.push_back(MakeRecord(i));
    ASSERT_TRUE(ring.push(recs.back()));
  }
  // While logging only the part file exists; the CSV appears complete at Close.
  EXPECT_NE(access((path + ".part").c_str(), F_OK), -1);
  const TelemetryFileStatus st = w.Close();
  EXPECT_EQ(st.records, recs.size());
  EXPECT_EQ(access((path + ".part").c_str(), F_OK), -1);
  const Hdf5Contents c = ReadCsv(path);
  ExpectEqualsRecords(c, recs, 0.001);
  EXPECT_EQ(c.meta["schema"], "plant");
  EXPECT_EQ(c.meta["sample_rate_hz"], 1000.0);
  EXPECT_EQ(c.meta["records"], recs.size());
  w.Stop();
  std::remove(path.c_str());
}

TEST(DeviceTelemetry, RingOverflowsAreCountedIntoTheFileAndTheStats) {
  const std::string path = TempPath("overflow.h5");
  LogRing<LogRecord> ring(16);
  TelemetryWriter w(ring, 0.002, 10000, 1.0);  // no thread: nothing drains while pushing
  w.Open(path, LogFormat::kHdf5, "{}");
  std::vector<LogRecord> stored;
  for (std::uint64_t i = 0; i < 40; ++i) {
    const LogRecord r = MakeRecord(i);
    if (ring.push(r)) stored.push_back(r);
  }
  ASSERT_EQ(stored.size(), 16u);
  EXPECT_EQ(w.file_status().overflows, 24u);
  const TelemetryFileStatus st = w.Close();
  EXPECT_EQ(st.records, 16u);
  EXPECT_EQ(st.overflows, 24u);
  EXPECT_EQ(w.stats().log_overflows, 24u);
  EXPECT_EQ(w.stats().cycles, 16u);
  const Hdf5Contents c = ReadHdf5(path);
  EXPECT_EQ(c.meta["log_overflows"], 24);
  EXPECT_EQ(c.meta["records"], 16);
  ExpectEqualsRecords(c, stored, 0.002);
  std::remove(path.c_str());
}

TEST(DeviceTelemetry, StatsAreComputedFromEveryRecord) {
  LogRing<LogRecord> ring(256);
  TelemetryWriter w(ring, 0.002, 1000, 1.0);
  // Latencies 1..100 µs (one each): p50 is in the 50th 1-µs bin, p99 in the 99th.
  std::uint64_t overruns = 0, missed = 0, no_new = 0;
  for (int i = 1; i <= 100; ++i) {
    LogRecord r = MakeRecord(static_cast<std::uint64_t>(i));
    r.latency_ns = i * 1000 - 1;
    r.prev_exec_ns = i;
    ring.push(r);
    overruns += r.missed_cycles > 0;
    missed += static_cast<std::uint64_t>(r.missed_cycles);
    no_new += r.read_status == ReadStatus::kNoNewSample;
  }
  w.Start();
  w.Stop();
  const TelemetryStats s = w.stats();
  EXPECT_EQ(s.cycles, 100u);
  EXPECT_EQ(s.overrun_events, overruns);
  EXPECT_EQ(s.missed_cycles, missed);
  EXPECT_EQ(s.no_new_sample, no_new);
  EXPECT_EQ(s.max_latency_ns, 99999);
  EXPECT_EQ(s.max_exec_ns, 100);
  EXPECT_EQ(s.latency_p50_ns, 50000);
  EXPECT_EQ(s.latency_p99_ns, 99000);
  EXPECT_EQ(s.jitter_bin_ns, 1000);
  for (int b = 0; b < 63; ++b) EXPECT_EQ(s.jitter_histogram[b], 1u) << b;
  EXPECT_EQ(s.jitter_histogram[63], 100u - 63u);
}

TEST(DeviceTelemetry, NoRecordIsLostBeforeAFault) {
  // The sim backend under a large platform sine with a tight hard stroke limit: the supervisor
  // faults part-way; every cycle up to the end, the fault cycle included, is in the file.
  const std::string path = TempPath("fault.h5");
  SineParams sp;
  sp.frequency_hz = 1.5;
  sp.displacement_amplitude_m = 0.02;
  sp.duration_s = 20.0;
  sp.fade_in_s = 0.5;
  SineExcitation exc(sp);
  SimBackendConfig sc;
  SimBackend sim(sc, exc);
  ASSERT_TRUE(sim.Configure().ok());
  ASSERT_TRUE(sim.Activate().ok());
  const ControllerFile cf =
      LoadControllerFile(std::string(ACTIVESEAT_DATA_DIR) + "/controllers/default.toml");
  AdaptiveWeightedController ctrl(cf.controller);
  Calibration cal;
  SupervisorConfig sup;
  sup.stroke_soft_limit_m = 0.002;
  sup.stroke_hard_limit_m = 0.004;
  FakeClock clock;
  LogRing<LogRecord> ring(4096);
  RtLoop loop(clock, sim, ctrl, cal, sup, &ring, RtLoopConfig{});
  TelemetryWriter w(ring, 0.002, 10000, 0.1);
  w.Start();
  w.Open(path, LogFormat::kHdf5, "{}");
  constexpr int kCycles = 3000;
  for (int i = 0; i < kCycles; ++i) {
    if (i == 10) loop.Request(SupervisorRequest::kArm);
    loop.RunCycle();
    if (ring.size() > 3000) usleep(1000);  // the writer runs concurrently; never overflow here
  }
  ASSERT_EQ(loop.supervisor().state(), SupervisorState::kFault);
  const std::uint64_t fault_cycle = loop.supervisor().stats().fault_cycle;
  ASSERT_GT(fault_cycle, 10u);
  const TelemetryFileStatus st = w.Close();
  w.Stop();
  EXPECT_EQ(st.overflows, 0u);
  ASSERT_EQ(st.records, static_cast<std::uint64_t>(kCycles));
  const Hdf5Contents c = ReadHdf5(path);
  const auto& cycle = c.columns.at("cycle");
  for (int i = 0; i < kCycles; ++i) ASSERT_EQ(cycle[i], i);
  const auto& faults = c.columns.at("faults");
  const auto& state = c.columns.at("supervisor_state");
  EXPECT_NE(static_cast<std::uint32_t>(faults[fault_cycle]) & kFaultStroke, 0u);
  EXPECT_EQ(state[fault_cycle], static_cast<int>(SupervisorState::kFault));
  EXPECT_NE(state[fault_cycle - 1], static_cast<int>(SupervisorState::kFault));
  // The file's deformation at the fault is beyond the hard limit, and within it just before.
  EXPECT_GT(std::fabs(c.columns.at("deformation")[fault_cycle]), sup.stroke_hard_limit_m);
  EXPECT_LE(std::fabs(c.columns.at("deformation")[fault_cycle - 1]), sup.stroke_hard_limit_m);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace activeseat

namespace activeseat {
namespace {

// Runs `body` in a child process whose files may not grow beyond `fsize_limit` bytes
// (RLIMIT_FSIZE; SIGXFSZ ignored, so writes fail with EFBIG as on a full disk); returns the
// child's exit status (body's return value), or -1 if it did not exit normally.
template <class F>
int InChildWithFileSizeLimit(rlim_t fsize_limit, F body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{fsize_limit, fsize_limit};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(100);
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// In the child: 9000 records into one file; bit flags of what the writer reported.
int WriteOnAFullDisk(const std::string& path, LogFormat format, const std::string& err_path) {
  LogRing<LogRecord> ring(10000);
  TelemetryWriter w(ring, 0.002, 10000, 0.05);
  std::FILE* err = std::fopen(err_path.c_str(), "w");
  w.SetErrorStream(err);
  try {
    w.Open(path, format, "{}");
  } catch (...) {
    return 101;
  }
  for (std::uint64_t i = 0; i < 9000; ++i)
    if (!ring.push(MakeRecord(i))) return 102;
  const TelemetryFileStatus st = w.Close();
  std::fclose(err);
  int bits = 0;
  if (st.ok) bits |= 1;               // the failure must be reported
  if (st.error.empty()) bits |= 2;    // with a message
  if (st.records >= 9000) bits |= 4;  // and the lost rows not counted as written
  if (!w.log_failed()) bits |= 8;     // sticky
  if (st.dropped == 0) bits |= 16;
  return bits;
}

class DeviceTelemetryFullDisk : public ::testing::TestWithParam<LogFormat> {};

TEST_P(DeviceTelemetryFullDisk, AWriteFailureIsReportedNotCountedAsWritten) {
  const LogFormat format = GetParam();
  const std::string path = TempPath(format == LogFormat::kCsv ? "full.csv" : "full.h5");
  const std::string err_path = TempPath("full_err.txt");
  const int rc = InChildWithFileSizeLimit(512 * 1024,
                                          [&] { return WriteOnAFullDisk(path, format, err_path); });
  EXPECT_EQ(rc, 0) << "bits: 1 ok, 2 no error, 4 all rows counted, 8 not sticky, 16 none dropped";
  std::ifstream in(err_path);
  std::string line;
  std::getline(in, line);
  EXPECT_NE(line.find("activeseatd: error: telemetry:"), std::string::npos) << line;
  EXPECT_NE(line.find(path), std::string::npos) << line;
  // The same writes without the limit succeed (the failure is the limit's).
  const std::string ok_path = TempPath(format == LogFormat::kCsv ? "notfull.csv" : "notfull.h5");
  EXPECT_EQ(InChildWithFileSizeLimit(RLIM_INFINITY,
                                     [&] { return WriteOnAFullDisk(ok_path, format, err_path); }),
            1 | 2 | 4 | 8 | 16);
  for (const std::string& p : {path, path + ".part", path + ".tmp", ok_path, err_path})
    std::remove(p.c_str());
}

INSTANTIATE_TEST_SUITE_P(Formats, DeviceTelemetryFullDisk,
                         ::testing::Values(LogFormat::kHdf5, LogFormat::kCsv));

TEST(DeviceTelemetry, AnExistingFileIsNeverOverwritten) {
  for (const LogFormat format : {LogFormat::kHdf5, LogFormat::kCsv}) {
    const std::string path = TempPath(format == LogFormat::kCsv ? "exists.csv" : "exists.h5");
    { std::ofstream(path) << "precious\n"; }
    LogRing<LogRecord> ring(16);
    TelemetryWriter w(ring, 0.002, 10000, 0.05);
    try {
      w.Open(path, format, "{}");
      ADD_FAILURE() << "Open accepted an existing file";
      w.Close();
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_EQ(e.error_number(), EEXIST);
    }
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "precious");
    std::remove(path.c_str());
  }
  // A CSV log whose path appears while it is open: Close keeps the newcomer and links the rows
  // to the next free name instead (issue 18, item 3).
  const std::string path = TempPath("race.csv");
  LogRing<LogRecord> ring(16);
  TelemetryWriter w(ring, 0.002, 10000, 0.05);
  std::FILE* err = std::tmpfile();
  w.SetErrorStream(err);
  w.Open(path, LogFormat::kCsv, "{}");
  ASSERT_TRUE(ring.push(MakeRecord(0)));
  { std::ofstream(path) << "newcomer\n"; }
  const TelemetryFileStatus st = w.Close();
  EXPECT_TRUE(st.ok) << st.error;
  const std::string moved = TempPath("race-1.csv");
  EXPECT_EQ(st.path, moved);
  EXPECT_EQ(st.records, 1u);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "newcomer");
  const Hdf5Contents c = ReadCsv(moved);
  EXPECT_EQ(c.meta["records"], 1);
  EXPECT_EQ(c.meta["complete"], true);
  struct stat sb {};
  EXPECT_NE(::lstat((path + ".part").c_str(), &sb), 0);  // nothing left in the part file
  std::fclose(err);
  for (const std::string& p : {path, path + ".part", moved}) std::remove(p.c_str());
}

TEST(DeviceTelemetry, MetadataLargerThan64KiBIsWrittenAndReadable) {
  const std::string path = TempPath("bigmeta.h5");
  LogRing<LogRecord> ring(1000);
  TelemetryWriter w(ring, 0.002, 10000, 0.05);
  const std::string big(70000, 'c');  // > 64 KiB already at Open
  w.Open(path, LogFormat::kHdf5, json({{"controller_file", big}}).dump());
  std::vector<LogRecord> recs;
  for (std::uint64_t i = 0; i < 100; ++i) {
    recs.push_back(MakeRecord(i));
    ASSERT_TRUE(ring.push(recs.back()));
  }
  constexpr int kEvents = 2000;  // ~200 KiB of events: the first 256 are kept (docs/rig.md)
  for (int i = 0; i < kEvents; ++i)
    w.AddEvent("event " + std::to_string(i) + " " + std::string(80, 'e'));
  const TelemetryFileStatus st = w.Close();
  EXPECT_TRUE(st.ok) << st.error;
  const Hdf5Contents c = ReadHdf5(path);
  ExpectEqualsRecords(c, recs, 0.002);
  EXPECT_EQ(c.meta["controller_file"], big);
  ASSERT_EQ(c.meta["events"].size(), 256u);
  EXPECT_NE(c.meta["events"][255].get<std::string>().find("event 255 "), std::string::npos);
  EXPECT_EQ(c.meta["events_dropped"], kEvents - 256);
  EXPECT_EQ(c.meta["complete"], true);
  // No temporary attribute left behind.
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(H5Aexists(f, "metadata.new"), 0);
  H5Fclose(f);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace activeseat
