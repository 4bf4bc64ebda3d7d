// The rig daemon activeseatd: the RT loop on its own thread, the telemetry writer, the control
// socket and the shutdown sequence (docs/rig.md, "The daemon").
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "device/backend_factory.hpp"
#include "device/clock.hpp"
#include "device/control_server.hpp"
#include "device/controller_slot.hpp"
#include "device/daemon_config.hpp"
#include "device/file_policy.hpp"
#include "device/rt_loop.hpp"
#include "device/rt_setup.hpp"
#include "device/telemetry_writer.hpp"

namespace activeseat {

/// Settings of one daemon run that are not in the config file (the command line).
struct DaemonOptions {
  std::int64_t cycles = -1;      ///< stop after this many cycles (< 0: run until told to stop)
  bool allow_non_rt = false;     ///< --allow-non-rt (or'ed with rt.allow_non_rt)
  bool prepare_realtime = true;  ///< mlockall and the SCHED_FIFO probe (tests in-process: false)
  std::FILE* events = stderr;    ///< the event log (one line per event)
};

/// Exit codes of Daemon::Run (and of activeseatd).
enum DaemonExit : int {
  kDaemonOk = 0,            ///< clean shutdown (signal, shutdown command or --cycles reached)
  kDaemonFailure = 1,       ///< the backend or the control socket could not be brought up
  kDaemonConfigError = 2,   ///< invalid configuration (activeseatd: ConfigError at load)
  kDaemonRefusedNonRt = 3,  ///< real hardware without SCHED_FIFO/mlockall and no --allow-non-rt
  kDaemonLogFailed = 4,     ///< ran and shut down, but a telemetry log write failed (incomplete)
};

/// One daemon. The constructor builds every object (ConfigError on invalid settings); Run brings
/// the backend up, starts the writer, the socket server and the RT thread, waits for SIGTERM or
/// SIGINT (on `signal_fd`, a signalfd; -1 = none), a `shutdown` command, RequestShutdown or the
/// cycle count, and then runs the shutdown sequence: disarm (the loop forces the disarm every
/// cycle until the supervisor is idle or faulted: the ramp down, bounded by ramp_s + 1 s; also at
/// the end of --cycles), stop the loop and the control server, the backend's deactivate (safe
/// output) and shutdown, close the telemetry file (complete on disk), remove the socket. The
/// control commands (Handle) implement the contract of docs/rig.md.
class Daemon final : public ControlHandler {
 public:
  Daemon(const DaemonConfig& config, const DaemonOptions& options);
  ~Daemon() override;

  /// Returns a DaemonExit code.
  int Run(int signal_fd);
  /// Starts the shutdown sequence (any thread; async-signal-safe).
  void RequestShutdown() noexcept;

  nlohmann::json Handle(const std::string& cmd, const nlohmann::json& request,
                        const PeerCredentials& peer) override;
  /// status, stats, disarm and shutdown: answered on the server thread at once (and on a
  /// reserved connection), whatever other clients do.
  bool Urgent(const std::string& cmd) const override;

  const DaemonConfig& config() const noexcept { return cfg_; }

 private:
  void Event(const std::string& text, const PeerCredentials* peer = nullptr);
  nlohmann::json Status();
  nlohmann::json Stats();
  nlohmann::json PostRequest(SupervisorRequest r, const char* what, const PeerCredentials& peer);
  nlohmann::json LoadController(const nlohmann::json& req, const PeerCredentials& peer);
  nlohmann::json StartLog(const nlohmann::json& req, const PeerCredentials* peer);
  nlohmann::json StopLog(const PeerCredentials* peer);
  nlohmann::json StartExcitation(const nlohmann::json& req, const PeerCredentials& peer);
  nlohmann::json StopExcitation(const PeerCredentials& peer);
  double PlantTime() const noexcept;
  std::string LogMetadata() const;
  void Shutdown();

  DaemonConfig cfg_;
  DaemonOptions opt_;
  std::chrono::steady_clock::time_point started_;
  MonotonicClock clock_;
  Calibration calibration_;
  BackendBundle backend_;
  std::unique_ptr<ControllerSlot> controller_;
  LogRing<LogRecord> ring_;
  std::unique_ptr<RtLoop> loop_;
  TelemetryWriter writer_;
  ControlServer server_;
  RtThread rt_thread_;
  int wake_fd_ = -1;  // eventfd: shutdown requested or the loop finished
  std::atomic<bool> loop_done_{false};
  std::atomic<bool> shutdown_requested_{false};
  mutable std::mutex mu_;  // controller path/name/text
  std::mutex request_mu_;  // one supervisor request in flight (the loop's mailbox holds one)
  std::string controller_path_;
  std::string controller_name_;
  std::string controller_text_;
  std::string controller_uncertified_;  // why the running controller is uncertified ("" if not)
  int controller_level_ = 0;            // its CertifiedLevel
  // The excitation of a udp box (the box runs it; the daemon keeps its name and end time).
  std::string box_excitation_;
  /// End of the box's excitation in loop time [s] (PlantTime: the box is paced by its frames, so
  /// loop cycles count the box's time also when it runs faster or slower than the wall clock).
  double box_excitation_end_s_ = 0.0;
  std::string ActiveExcitation();
  void LinkEvents(bool summary = false);
  std::mutex link_mu_;
  UdpBackendStats link_seen_;  // under link_mu_
  std::int32_t BoxExcitationRequest(bool start, const std::string& spec, double duration_s);
};

/// Why the daemon treats `file` as uncertified, or "" if its certificate covers its law with at
/// least level 1: CertificateMismatch (no digest, or one that differs from the law and spec), or
/// certificate.highest_level = 0.
std::string UncertifiedReason(const ControllerFile& file);

/// Names of the FaultBit bits set in `faults` (e.g. "estop", "stroke").
std::vector<std::string> FaultNames(std::uint32_t faults);

}  // namespace activeseat
