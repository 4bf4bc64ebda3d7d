// The replay backend and the log reader: logs written here independently of the reader (CSV text
// in the io.py layout, HDF5 through the C API the way h5py writes it) are played back through
// the RT loop on the fake clock and must come out exactly, in order; bad files and missing
// columns are named.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "common/config_error.hpp"
#include "controller_files/controller_file.hpp"
#include "device/log_reader.hpp"
#include "device/replay_backend.hpp"
#include "device/rt_loop.hpp"
#include "runtime/adaptive_weighted_controller.hpp"

namespace activeseat {
namespace {

AdaptiveWeightedConfig ShippedController() {
  return LoadControllerFile(std::string(ACTIVESEAT_DATA_DIR) + "/controllers/default.toml")
      .controller;
}

// A calibration whose conversions are exact in binary floating point: 1/4096 V per count; the
// laser channels 1/32 m per V around 3 V, the accelerometers 8 m/s² per V around 0 V.
CalibrationConfig ExactCalibration() {
  CalibrationConfig c;
  for (int i = 0; i < kNumSensorChannels; ++i) {
    c.channels[i].adc_volts_per_count = 1.0 / 4096.0;
    c.channels[i].si_per_volt = i < 2 ? 1.0 / 32.0 : 8.0;
  }
  return c;
}

// Hand-chosen ADC counts of row k, channel c, inside every valid window and supervisor limit.
std::int32_t Counts(long k, int c) {
  switch (c) {
    case kChannelPlatformDisplacement:  // 3 V ± 400 counts: ±3 mm
      return 12288 + static_cast<std::int32_t>(std::lround(400 * std::sin(0.05 * k)));
    case kChannelSeatDisplacement:
      return 12288 + static_cast<std::int32_t>(std::lround(300 * std::sin(0.03 * k + 1.0)));
    case kChannelSeatAcceleration:
      return static_cast<std::int32_t>(std::lround(2000 * std::cos(0.04 * k)));
    default:
      return static_cast<std::int32_t>(std::lround(1500 * std::cos(0.07 * k + 0.5)));
  }
}

// The SI value those counts stand for, computed by hand from the calibration above (exact).
double Value(long k, int c) {
  const double n = Counts(k, c);
  return c < 2 ? (n - 12288.0) / 131072.0 : n / 512.0;
}

const char* kColumns[] = {"platform_displacement", "seat_displacement", "seat_acceleration",
                          "driver_acceleration"};

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "activeseat_replay_" + std::to_string(getpid()) + "_" + name;
}

// io.py CSV layout: "# key = <JSON>" lines, a header, rows (%.17g: exact).
std::string WriteCsv(const std::string& name, long rows, double T, bool with_driver = true,
                     const std::string& extra_meta = "") {
  const std::string path = TempPath(name);
  std::ofstream f(path);
  f << "# format_version = 1\n# schema = \"plant\"\n# sample_rate_hz = " << 1.0 / T << "\n"
    << extra_meta;
  f << "time,deformation";
  for (int c = 0; c < (with_driver ? 4 : 3); ++c) f << "," << kColumns[c];
  f << ",command\n";
  char buf[64];
  for (long k = 0; k < rows; ++k) {
    std::snprintf(buf, sizeof buf, "%.17g", k * T);
    f << buf;
    std::snprintf(buf, sizeof buf, ",%.17g", Value(k, 1) - Value(k, 0));
    f << buf;
    for (int c = 0; c < (with_driver ? 4 : 3); ++c) {
      std::snprintf(buf, sizeof buf, ",%.17g", Value(k, c));
      f << buf;
    }
    f << ",0\n";
  }
  return path;
}

void WriteStringAttribute(hid_t obj, const char* name, const std::string& text) {
  hid_t type = H5Tcopy(H5T_C_S1);  // variable-length UTF-8, as h5py stores a str
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* p = text.c_str();
  H5Awrite(attr, type, &p);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

void WriteDataset(hid_t group, const char* name, const std::vector<double>& v, bool float32,
                  const char* unit) {
  const hsize_t n = v.size();
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);  // gzip + shuffle, as io.save_log asks h5py
  const hsize_t chunk = std::min<hsize_t>(64, n);
  H5Pset_chunk(dcpl, 1, &chunk);
  H5Pset_shuffle(dcpl);
  H5Pset_deflate(dcpl, 4);
  hid_t ds = H5Dcreate2(group, name, float32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, space, H5P_DEFAULT,
                        dcpl, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  if (unit) WriteStringAttribute(ds, "unit", unit);
  H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(space);
}

// io.py HDF5 layout: root attribute "metadata" (JSON), /signals/<column> with a unit attribute.
// The sensor columns are float32 (io.save_log's signal_dtype option), time float64.
std::string WriteHdf5(const std::string& name, long rows, double T, std::uint32_t seq0,
                      const char* seat_unit = "m", bool with_metadata = true) {
  const std::string path = TempPath(name);
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (with_metadata)
    WriteStringAttribute(
        f, "metadata",
        "{\"format_version\": 1, \"schema\": \"plant\", \"sample_rate_hz\": " +
            std::to_string(1.0 / T) +
            ", \"columns\": [\"time\", \"deformation\", \"platform_displacement\", "
            "\"seat_displacement\", \"seat_acceleration\", \"driver_acceleration\", "
            "\"sequence\"]}");
  hid_t g = H5Gcreate2(f, "signals", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<double> t(rows), x(rows), seq(rows);
  for (long k = 0; k < rows; ++k) {
    t[k] = k * T;
    x[k] = Value(k, 1) - Value(k, 0);
    seq[k] = seq0 + k;
  }
  WriteDataset(g, "time", t, false, "s");
  WriteDataset(g, "deformation", x, true, "m");
  for (int c = 0; c < 4; ++c) {
    std::vector<double> v(rows);
    for (long k = 0; k < rows; ++k) v[k] = Value(k, c);
    WriteDataset(g, kColumns[c], v, true, c == 1 ? seat_unit : (c < 2 ? "m" : "m/s²"));
  }
  WriteDataset(g, "sequence", seq, false, nullptr);
  H5Gclose(g);
  H5Fclose(f);
  return path;
}

struct Replay {
  explicit Replay(const ReplayBackendConfig& rc)
      : cal(rc.calibration), backend(rc), controller(ShippedController()), ring(20000) {
    SupervisorConfig sc;
    sc.ramp_s = 0.01;
    loop = std::make_unique<RtLoop>(clock, backend, controller, cal, sc, &ring, RtLoopConfig{});
  }
  std::vector<LogRecord> Run(long cycles, long arm_cycle = 5) {
    for (long i = 0; i < cycles; ++i) {
      if (static_cast<long>(loop->stats().cycles) == arm_cycle)
        loop->Request(SupervisorRequest::kArm);
      loop->RunCycle();
    }
    std::vector<LogRecord> v;
    LogRecord r;
    while (ring.pop(r)) v.push_back(r);
    return v;
  }
  FakeClock clock{5000000000};
  Calibration cal;
  ReplayBackend backend;
  AdaptiveWeightedController controller;
  LogRing<LogRecord> ring;
  std::unique_ptr<RtLoop> loop;
};

void ExpectRow(const LogRecord& r, long k, std::uint32_t seq, const char* what) {
  ASSERT_EQ(r.read_status, ReadStatus::kOk) << what << " cycle " << k;
  ASSERT_EQ(r.sample.seq, seq) << what << " cycle " << k;
  for (int c = 0; c < kNumSensorChannels; ++c) {
    ASSERT_EQ(r.sample.raw_counts[c], Counts(k, c)) << what << " row " << k << " channel " << c;
    ASSERT_EQ(r.sample.value(c), Value(k, c)) << what << " row " << k << " channel " << c;
  }
}

TEST(DeviceReplay, CsvLogComesOutOfTheLoopExactlyInOrderThenTheEndFaultsAsStale) {
  constexpr long kRows = 3000;
  ReplayBackendConfig rc;
  rc.file = WriteCsv("exact.csv", kRows, 0.002);
  rc.calibration = ExactCalibration();
  Replay rp(rc);
  ASSERT_TRUE(rp.backend.Configure().ok());
  ASSERT_TRUE(rp.backend.Activate().ok());
  EXPECT_DOUBLE_EQ(rp.backend.sample_time_s(), 0.002);
  EXPECT_EQ(rp.backend.samples_per_lap(), static_cast<std::size_t>(kRows));
  const std::vector<LogRecord> log = rp.Run(kRows);
  ASSERT_EQ(log.size(), static_cast<std::size_t>(kRows));
  long enabled = 0;
  for (long k = 0; k < kRows; ++k) {
    ExpectRow(log[k], k, static_cast<std::uint32_t>(k), "csv");  // counted sequence numbers
    ASSERT_EQ(log[k].sample.t_device_ns, 2000000 * k);
    ASSERT_EQ(log[k].faults, 0u) << k;
    enabled += log[k].command.drive_enable ? 1 : 0;
  }
  EXPECT_EQ(log.back().state, SupervisorState::kRunning);  // the loop ran on replayed sensors
  EXPECT_GT(enabled, kRows - 20);
  // Writes are accepted and counted, never more than the loop sent.
  EXPECT_EQ(static_cast<long>(rp.backend.writes()), enabled);
  EXPECT_EQ(static_cast<long>(rp.backend.safe_writes()), kRows - enabled);
  EXPECT_TRUE(rp.backend.finished());
  // Past the end: no new sample; the supervisor (max_missed_samples = 0) faults in that cycle.
  const std::vector<LogRecord> after = rp.Run(3);
  ASSERT_EQ(after.size(), 3u);
  EXPECT_EQ(after[0].read_status, ReadStatus::kNoNewSample);
  EXPECT_TRUE(after[0].faults & kFaultStale);
  EXPECT_EQ(after[0].state, SupervisorState::kFault);
  EXPECT_FALSE(after[0].command.drive_enable);
  EXPECT_EQ(after[0].command.command_V, 0.0);
  EXPECT_EQ(after[0].sample.seq, static_cast<std::uint32_t>(kRows - 1));  // untouched
  EXPECT_EQ(after[2].state, SupervisorState::kFault);                     // latched
  EXPECT_TRUE(rp.backend.Deactivate().ok());
  EXPECT_TRUE(rp.backend.Shutdown().ok());
  std::remove(rc.file.c_str());
}

TEST(DeviceReplay, Hdf5LogWithSequenceColumnLoopsWithIncreasingSequenceAndTime) {
  constexpr long kRows = 700;
  constexpr std::uint32_t kSeq0 = 123456;
  ReplayBackendConfig rc;
  rc.file = WriteHdf5("loop.h5", kRows, 0.002, kSeq0);
  rc.calibration = ExactCalibration();
  rc.loop = true;
  rc.sample_time_s = 0.002;
  Replay rp(rc);
  ASSERT_TRUE(rp.backend.Configure().ok());
  ASSERT_TRUE(rp.backend.Activate().ok());
  // 2.5 laps, not armed (the seam row 699 → row 0 is a jump of the signals; only the replayed
  // samples are checked here).
  const std::vector<LogRecord> log = rp.Run(kRows * 5 / 2, /*arm_cycle=*/1 << 30);
  ASSERT_EQ(log.size(), static_cast<std::size_t>(kRows * 5 / 2));
  for (long i = 0; i < static_cast<long>(log.size()); ++i) {
    const long lap = i / kRows, k = i % kRows;
    ExpectRow(log[i], k, kSeq0 + static_cast<std::uint32_t>(i), "h5");
    ASSERT_EQ(log[i].sample.t_device_ns, 2000000 * i);
    ASSERT_EQ(lap, i / kRows);
  }
  EXPECT_EQ(rp.backend.laps(), 2u);
  EXPECT_FALSE(rp.backend.finished());
  EXPECT_EQ(rp.backend.writes(), 0u);  // never armed: only safe writes
  std::remove(rc.file.c_str());
}

TEST(DeviceReplay, StartOffsetSkipsToTheFirstSampleAtOrAfterIt) {
  ReplayBackendConfig rc;
  rc.file = WriteCsv("offset.csv", 500, 0.002);
  rc.calibration = ExactCalibration();
  rc.start_offset_s = 0.5;  // row 250
  Replay rp(rc);
  ASSERT_TRUE(rp.backend.Configure().ok());
  EXPECT_EQ(rp.backend.samples_per_lap(), 250u);
  SensorSample s;
  ASSERT_EQ(rp.backend.read(s, 0), ReadStatus::kOk);
  EXPECT_EQ(s.seq, 0u);
  EXPECT_EQ(s.t_device_ns, 0);
  for (int c = 0; c < kNumSensorChannels; ++c) EXPECT_EQ(s.raw_counts[c], Counts(250, c));
  std::remove(rc.file.c_str());
}

TEST(DeviceReplay, SeatFromDeformationNanValuesAndUnusedChannelsReadInvalid) {
  // No seat_displacement column: x_s = x_b + deformation. A NaN platform value and an unused
  // accelerometer channel read as invalid (NaN after calibration, valid bit cleared).
  const std::string path = TempPath("derived.csv");
  {
    std::ofstream f(path);
    f << "# format_version = 1\n# schema = \"plant\"\n"
      << "time,platform_displacement,deformation,seat_acceleration,driver_acceleration\n"
      << "0,0.001,0.0005,1.0,2.0\n0.002,,0.00025,1.5,2.5\n0.004,0.00125,-0.0005,2,3\n";
  }
  ReplayBackendConfig rc;
  rc.file = path;
  rc.calibration = ExactCalibration();
  rc.columns[kChannelSeatAcceleration] = "";
  ReplayBackend b(rc);
  ASSERT_TRUE(b.Configure().ok()) << rc.file;
  Calibration cal(rc.calibration);
  SensorSample s;
  std::vector<SensorSample> v;
  while (b.read(s, 0) == ReadStatus::kOk) {
    cal.Apply(s);
    v.push_back(s);
  }
  ASSERT_EQ(v.size(), 3u);
  const double half_lsb = 0.5 / 131072.0;  // ADC quantisation of the laser channels [m]
  EXPECT_NEAR(v[0].seat_displacement_m, 0.0015, half_lsb);
  EXPECT_NEAR(v[2].seat_displacement_m, 0.00075, half_lsb);
  EXPECT_NEAR(v[2].platform_displacement_m, 0.00125, half_lsb);
  EXPECT_TRUE(std::isnan(v[1].platform_displacement_m));
  EXPECT_FALSE(v[1].status & (kStatusChannelValid0 << kChannelPlatformDisplacement));
  EXPECT_TRUE(std::isnan(v[1].seat_displacement_m));  // x_b + x with x_b NaN
  for (const SensorSample& x : v) {
    EXPECT_TRUE(std::isnan(x.seat_acceleration_m_per_s2));
    EXPECT_FALSE(x.status & (kStatusChannelValid0 << kChannelSeatAcceleration));
  }
  EXPECT_DOUBLE_EQ(v[2].driver_acceleration_m_per_s2, 3.0);
  std::remove(path.c_str());
}

TEST(DeviceReplay, RepeatedSequenceNumbersReplayAsCyclesWithoutANewSample) {
  // As activeseatd logs a cycle whose read brought nothing new: the previous sequence number and
  // values again. The replay must miss that sample too, on every lap.
  const std::string path = TempPath("repeat.csv");
  {
    std::ofstream f(path);
    f << "time,platform_displacement,seat_displacement,seat_acceleration,driver_acceleration,"
         "sequence\n";
    const int seq[] = {10, 11, 11, 12, 14};
    for (int k = 0; k < 5; ++k) f << k * 0.002 << "," << k * 0.001 << ",0,0,0," << seq[k] << "\n";
  }
  ReplayBackendConfig rc;
  rc.file = path;
  rc.loop = true;
  ReplayBackend b(rc);
  ASSERT_TRUE(b.Configure().ok());
  const ReadStatus want[] = {ReadStatus::kOk, ReadStatus::kOk, ReadStatus::kNoNewSample,
                             ReadStatus::kOk, ReadStatus::kOk};
  const std::uint32_t want_seq[] = {10, 11, 11, 12, 14, 15, 16, 16, 17, 19};  // lap advance 5
  Calibration cal(rc.calibration);
  SensorSample s;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(b.read(s, 0), want[i % 5]) << i;
    EXPECT_EQ(s.seq, want_seq[i]) << i;
    cal.Apply(s);
    const int row = want[i % 5] == ReadStatus::kOk ? i % 5 : i % 5 - 1;  // untouched on a miss
    EXPECT_NEAR(s.platform_displacement_m, row * 0.001, 2e-5) << i;
  }
  EXPECT_EQ(b.rows(), 10u);
  EXPECT_EQ(b.samples(), 8u);
  EXPECT_EQ(b.laps(), 2u);
  std::remove(path.c_str());
}

TEST(DeviceReplay, CycleAllocatesNothing) {
  ReplayBackendConfig rc;
  rc.file = WriteCsv("alloc.csv", 400, 0.002);
  rc.calibration = ExactCalibration();
  rc.loop = true;
  Replay rp(rc);
  ASSERT_TRUE(rp.backend.Configure().ok());
  ASSERT_TRUE(rp.backend.Activate().ok());
  rp.loop->Request(SupervisorRequest::kArm);
  rp.loop->Run(10);
  test_support::AllocationCounter count;
  rp.loop->Run(1000);  // across two lap seams
  EXPECT_EQ(count.count(), 0);
  std::remove(rc.file.c_str());
}

// The ConfigError of Load for the file at `path`: its field is the path; returns the message.
std::string LoadError(const ReplayBackendConfig& rc) {
  ReplayBackend b(rc);
  try {
    b.Load();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), rc.file);
    // Configure reports the same message and leaves the backend unconfigured.
    ReplayBackend b2(rc);
    const BackendResult r = b2.Configure();
    EXPECT_EQ(r.status, BackendStatus::kError);
    EXPECT_EQ(r.message, e.what());
    EXPECT_EQ(b2.state(), LifecycleState::kUnconfigured);
    SensorSample s;
    EXPECT_EQ(b2.read(s, 0), ReadStatus::kNotReady);
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for " << rc.file;
  return "";
}

bool Has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

TEST(DeviceReplay, MissingColumnsAndBadFilesAreNamed) {
  ReplayBackendConfig rc;
  rc.calibration = ExactCalibration();
  // Missing sensor column (CSV and HDF5).
  rc.file = WriteCsv("nodriver.csv", 10, 0.002, /*with_driver=*/false);
  std::string m = LoadError(rc);
  EXPECT_TRUE(Has(m, rc.file) && Has(m, "missing column 'driver_acceleration'")) << m;
  std::remove(rc.file.c_str());
  // Missing file.
  rc.file = TempPath("absent.csv");
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "not found")) << m;
  // Unknown suffix.
  rc.file = TempPath("log.txt");
  { std::ofstream(rc.file) << "time\n0\n"; }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "unknown log format '.txt'")) << m;
  std::remove(rc.file.c_str());
  // Non-numeric value: names the line and the column.
  rc.file = TempPath("text.csv");
  {
    std::ofstream(rc.file) << "# schema = \"plant\"\ntime,platform_displacement\n0,0\n0.002,abc\n";
  }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "line 4") && Has(m, "column 'platform_displacement'")) << m;
  std::remove(rc.file.c_str());
  // Ragged row.
  rc.file = TempPath("ragged.csv");
  { std::ofstream(rc.file) << "time,platform_displacement\n0,0\n0.002\n"; }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "line 3") && Has(m, "1 fields")) << m;
  std::remove(rc.file.c_str());
  // Bad metadata JSON.
  rc.file = TempPath("meta.csv");
  { std::ofstream(rc.file) << "# schema = plant\ntime\n0\n"; }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "line 1") && Has(m, "not JSON")) << m;
  std::remove(rc.file.c_str());
  // Gap in the time base.
  rc.file = TempPath("gap.csv");
  {
    std::ofstream f(rc.file);
    f << "time,platform_displacement,seat_displacement,seat_acceleration,driver_acceleration\n";
    for (double t : {0.0, 0.002, 0.004, 0.008, 0.010}) f << t << ",0,0,0,0\n";
  }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "column 'time' is not uniformly sampled") && Has(m, "row 3")) << m;
  // Period mismatch with the configured sample time.
  rc.sample_time_s = 0.001;
  std::remove(rc.file.c_str());
  rc.file = WriteCsv("period.csv", 10, 0.002);
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "column 'time' has the period 0.002")) << m;
  rc.sample_time_s = NAN;
  // Start offset beyond the end.
  rc.start_offset_s = 1.0;
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "start_offset_s = 1")) << m;
  rc.start_offset_s = 0.0;
  std::remove(rc.file.c_str());
  // Sequence column that goes backwards, or is not an integer.
  rc.file = TempPath("seq.csv");
  {
    std::ofstream f(rc.file);
    f << "time,platform_displacement,seat_displacement,seat_acceleration,driver_acceleration,"
         "sequence\n0,0,0,0,0,5\n0.002,0,0,0,0,6\n0.004,0,0,0,0,5\n";
  }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "column 'sequence' decreases at row 2")) << m;
  {
    std::ofstream f(rc.file);
    f << "time,platform_displacement,seat_displacement,seat_acceleration,driver_acceleration,"
         "sequence\n0,0,0,0,0,5\n0.002,0,0,0,0,6.5\n";
  }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "column 'sequence' row 1 = 6.5")) << m;
  std::remove(rc.file.c_str());
  // HDF5: wrong unit attribute; no metadata attribute; not an HDF5 file.
  rc.file = WriteHdf5("unit.h5", 10, 0.002, 0, "mm");
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "column 'seat_displacement' has unit 'mm'")) << m;
  std::remove(rc.file.c_str());
  rc.file = WriteHdf5("nometa.h5", 10, 0.002, 0, "m", /*with_metadata=*/false);
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "no 'metadata'")) << m;
  std::remove(rc.file.c_str());
  rc.file = TempPath("fake.h5");
  { std::ofstream(rc.file) << "time\n0\n"; }
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "not an HDF5 file")) << m;
  std::remove(rc.file.c_str());
  // The missing column of an HDF5 log.
  rc.file = WriteHdf5("ok.h5", 10, 0.002, 0);
  rc.columns[kChannelDriverAcceleration] = "driver_accel";
  m = LoadError(rc);
  EXPECT_TRUE(Has(m, "missing column 'driver_accel'") && Has(m, "seat_acceleration")) << m;
  std::remove(rc.file.c_str());
}

TEST(DeviceReplay, ReadsTheShippedH5pyLogs) {
  // Files written by h5py (io.save_log, gzip + shuffle): a second writer. Their time base is
  // k/1000 s (1 kHz), their columns the metadata's "columns" list (checked against the text).
  const std::string path = std::string(ACTIVESEAT_DATA_DIR) + "/rig_logs/plant_sweep_small_1khz.h5";
  const LogData log = ReadLog(path);
  ASSERT_GT(log.rows(), 1000u);
  EXPECT_DOUBLE_EQ(log.sample_rate_hz, 1000.0);
  const std::vector<double>& t = log.column("time");
  for (std::size_t k = 0; k < t.size(); ++k) ASSERT_NEAR(t[k], k * 1e-3, 1e-9) << k;
  std::string list;
  for (const std::string& c : log.columns) list += "\"" + c + "\",";
  list = "[" + list.substr(0, list.size() - 1) + "]";  // nlohmann's compact dump
  EXPECT_TRUE(Has(log.metadata_json, list)) << list << " in " << log.metadata_json;
  for (const std::string& c : log.columns) EXPECT_NE(LogColumnUnit(c), nullptr) << c;
  // The CSV sibling layout: the shipped 500 Hz plant log.
  const LogData csv =
      ReadLog(std::string(ACTIVESEAT_DATA_DIR) + "/rig_logs/plant_random_500hz.csv");
  const std::vector<double>& tc = csv.column("time");
  ASSERT_GT(tc.size(), 100u);
  for (std::size_t k = 0; k < tc.size(); ++k) ASSERT_NEAR(tc[k], k * 2e-3, 1e-9) << k;
}

TEST(DeviceReplay, ParseNamesEveryBadKey) {
  auto parse = [](const std::string& text) {
    return ParseReplayBackendConfig(toml::parse(text), "backend.replay");
  };
  const ReplayBackendConfig c = parse(
      "file = \"a.h5\"\nloop = true\nstart_offset_s = 1\nsample_time_s = 0.002\n"
      "sequence_column = \"seq\"\n[columns]\nseat_acceleration = \"\"\n"
      "driver_acceleration = \"acc\"\n");
  EXPECT_EQ(c.file, "a.h5");
  EXPECT_TRUE(c.loop);
  EXPECT_EQ(c.start_offset_s, 1.0);
  EXPECT_EQ(c.sample_time_s, 0.002);
  EXPECT_EQ(c.sequence_column, "seq");
  EXPECT_EQ(c.columns[kChannelPlatformDisplacement], "platform_displacement");
  EXPECT_EQ(c.columns[kChannelSeatAcceleration], "");
  EXPECT_EQ(c.columns[kChannelDriverAcceleration], "acc");
  const std::pair<const char*, const char*> bad[] = {
      {"file = \"a.h5\"\nbogus = 1", "backend.replay.bogus"},
      {"loop = true", "backend.replay.file"},
      {"file = 3", "backend.replay.file"},
      {"file = \"\"", "backend.replay.file"},
      {"file = \"a.h5\"\nloop = 1", "backend.replay.loop"},
      {"file = \"a.h5\"\nstart_offset_s = -1", "backend.replay.start_offset_s"},
      {"file = \"a.h5\"\nstart_offset_s = \"x\"", "backend.replay.start_offset_s"},
      {"file = \"a.h5\"\nsample_time_s = 0", "backend.replay.sample_time_s"},
      {"file = \"a.h5\"\nsequence_column = false", "backend.replay.sequence_column"},
      {"file = \"a.h5\"\ncolumns = 1", "backend.replay.columns"},
      {"file = \"a.h5\"\n[columns]\nseat = \"x\"", "backend.replay.columns.seat"},
      {"file = \"a.h5\"\n[columns]\nseat_displacement = 1",
       "backend.replay.columns.seat_displacement"},
  };
  for (const auto& [text, field] : bad) {
    try {
      parse(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field) << text << " → " << e.what();
    }
  }
  ReplayBackendConfig v;
  v.file = "x.csv";
  v.calibration.channels[1].si_per_volt = 0.0;
  try {
    Validate(v);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "calibration.channels[1].si_per_volt");
  }
}

}  // namespace
}  // namespace activeseat
