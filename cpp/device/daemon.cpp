#include "device/daemon.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <sstream>
#include <thread>

#include "common/config_error.hpp"
#include "common/version.hpp"

namespace activeseat {

using json = nlohmann::json;

std::string UncertifiedReason(const ControllerFile& file) {
  const std::string mismatch = CertificateMismatch(file);
  if (!mismatch.empty()) return mismatch;
  if (file.certificate.highest_level < 1)
    return "certificate.highest_level = " + std::to_string(file.certificate.highest_level) +
           " (no level certified)";
  return "";
}

std::vector<std::string> FaultNames(std::uint32_t f) {
  std::vector<std::string> v;
  for (int i = 0; i < 32; ++i) {
    const std::uint32_t bit = 1u << i;
    if (!(f & bit)) continue;
    const char* name = nullptr;
    for (const auto& [b, n] : kFaultBitNames)
      if (b == bit) name = n;
    v.push_back(name ? std::string(name) : "bit" + std::to_string(i));
  }
  return v;
}

Daemon::Daemon(const DaemonConfig& config, const DaemonOptions& options)
    : cfg_(config),
      opt_(options),
      started_(std::chrono::steady_clock::now()),
      calibration_(config.calibration),
      backend_(MakeBackend(config)),
      controller_(std::make_unique<ControllerSlot>(
          std::make_unique<AdaptiveWeightedController>(config.controller.controller))),
      ring_(static_cast<std::size_t>(config.rt.log_ring_capacity)),
      writer_(ring_, config.rt.period_s, config.rt.jitter_bin_ns, config.log.flush_interval_s),
      server_(config.control, *this) {
  if (!opt_.events) opt_.events = stderr;
  loop_ = std::make_unique<RtLoop>(clock_, *backend_.backend, *controller_, calibration_,
                                   cfg_.supervisor, &ring_, cfg_.loop);
  loop_->SetSignalSource(controller_.get());
  controller_path_ = cfg_.controller_path;
  controller_name_ = controller_->name();
  controller_text_ = cfg_.controller_text;
  controller_uncertified_ = UncertifiedReason(cfg_.controller);
  controller_level_ =
      controller_uncertified_.empty() ? cfg_.controller.certificate.highest_level : 0;
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  writer_.SetErrorStream(opt_.events);
  TelemetryFileOptions fo;
  fo.mode = 0640;
  fo.group = static_cast<gid_t>(cfg_.log.group);
  fo.reserve_bytes = static_cast<std::uint64_t>(cfg_.log.reserve_bytes);
  writer_.SetFileOptions(fo);
}

Daemon::~Daemon() {
  loop_->RequestStop();
  rt_thread_.Join();
  if (backend_.backend) backend_.backend->Shutdown();
  server_.Stop();
  writer_.Stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void Daemon::RequestShutdown() noexcept {
  shutdown_requested_.store(true);
  const std::uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void Daemon::Event(const std::string& text, const PeerCredentials* peer) {
  std::string line = text;
  if (peer)
    line += " (uid " + std::to_string(peer->uid) + ", pid " + std::to_string(peer->pid) + ")";
  std::fprintf(opt_.events, "activeseatd: %s\n", line.c_str());
  std::fflush(opt_.events);
  writer_.AddEvent(line);
}

int Daemon::Run(int signal_fd) {
  // Real-time set-up.
  RtCapabilities caps;
  if (opt_.prepare_realtime)
    caps = PrepareRealtime(cfg_.rt.priority);
  else
    caps.message = "real-time set-up skipped";
  const bool rt_ok = caps.memory_locked && (cfg_.rt.priority == 0 || caps.fifo_permitted);
  const bool allow_non_rt = opt_.allow_non_rt || cfg_.rt.allow_non_rt;
  int priority = caps.fifo_permitted ? cfg_.rt.priority : 0;
  Event(std::string("starting: backend ") + BackendKindName(cfg_.backend) + ", controller " +
        controller_path_ + ", " + caps.message);
  if (!controller_uncertified_.empty())
    Event("controller " + controller_path_ + " is uncertified: " + controller_uncertified_ +
          (cfg_.control.allow_uncertified
               ? " (arming it is allowed by [control].allow_uncertified)"
               : " (arm is refused until a certified controller is loaded)"));
  if (!caps.fifo_permitted || !caps.memory_locked) {
    std::fprintf(opt_.events,
                 "activeseatd: warning: not real-time (%s): cycle timing is not guaranteed\n",
                 caps.message.c_str());
    if (DrivesRealHardware(cfg_) && !allow_non_rt) {
      std::fprintf(opt_.events,
                   "activeseatd: error: refusing to drive real hardware (%s) without SCHED_FIFO "
                   "and locked memory; pass --allow-non-rt to override\n",
                   BackendKindName(cfg_.backend));
      return kDaemonRefusedNonRt;
    }
  }
  (void)rt_ok;
  // The socket first: refuse before touching the device if another daemon runs.
  try {
    server_.Start();
  } catch (const ConfigError& e) {
    std::fprintf(opt_.events, "activeseatd: error: %s\n", e.what());
    return kDaemonFailure;
  }
  const std::string squat = SocketDirectoryWarning(server_.path());
  if (!squat.empty()) Event("warning: " + squat);
  IoBackend& be = *backend_.backend;
  BackendResult r = be.Configure();
  if (r.ok()) r = be.Activate();
  if (!r.ok()) {
    std::fprintf(opt_.events, "activeseatd: error: backend %s: %s\n", be.name().c_str(),
                 r.message.c_str());
    be.Shutdown();
    server_.Stop();
    return kDaemonFailure;
  }
  writer_.Start();
  if (cfg_.log.autostart) {
    try {
      StartLog(json::object(), nullptr);
    } catch (const ControlError& e) {
      std::fprintf(opt_.events, "activeseatd: error: log.autostart: %s\n", e.what());
      be.Shutdown();
      writer_.Stop();
      server_.Stop();
      return kDaemonFailure;
    }
  }
  std::string msg;
  const std::int64_t cycles = opt_.cycles;
  RtLoop* loop = loop_.get();
  auto body = [this, loop, cycles] {
    PrefaultStack();
    loop->Run(cycles, /*disarm_at_end=*/true);
    loop_done_.store(true);
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof one);
  };
  if (!rt_thread_.Start(body, priority, cfg_.rt.cpu, &msg)) {
    std::fprintf(opt_.events, "activeseatd: error: %s\n", msg.c_str());
    be.Shutdown();
    writer_.Stop();
    server_.Stop();
    return kDaemonFailure;
  }
  Event("running: " + msg + ", period " + FormatValue(cfg_.rt.period_s) + " s, socket " +
        server_.path());

  // Wait for a signal, a shutdown request or the end of the cycles.
  for (;;) {
    pollfd p[2] = {{wake_fd_, POLLIN, 0}, {signal_fd, POLLIN, 0}};
    const int n = ::poll(p, signal_fd >= 0 ? 2 : 1, 500);
    if (n < 0 && errno != EINTR) break;
    if (signal_fd >= 0 && (p[1].revents & POLLIN)) {
      signalfd_siginfo si{};
      if (::read(signal_fd, &si, sizeof si) == sizeof si) {
        Event(std::string("signal ") + strsignal(static_cast<int>(si.ssi_signo)) + " from pid " +
              std::to_string(si.ssi_pid));
        break;
      }
    }
    if (shutdown_requested_.load() || loop_done_.load()) break;
    LinkEvents();
  }
  shutdown_requested_.store(true);  // commands that change state are refused from now on
  Shutdown();
  if (writer_.log_failed()) {
    std::fprintf(opt_.events, "activeseatd: error: exit status %d: %s\n", kDaemonLogFailed,
                 writer_.log_error().c_str());
    std::fflush(opt_.events);
    return kDaemonLogFailed;
  }
  return kDaemonOk;
}

// Events for what the udp link saw since the last call (a box session change, a sequence jump),
// and a summary line of its counters with `summary`.
void Daemon::LinkEvents(bool summary) {
  if (!backend_.udp) return;
  std::lock_guard<std::mutex> lk(link_mu_);
  const UdpBackendStats u = backend_.udp->published_stats();
  if (u.foreign_session > link_seen_.foreign_session || u.seq_jumps > link_seen_.seq_jumps ||
      u.resyncs > link_seen_.resyncs)
    Event("udp link: " + std::to_string(u.foreign_session - link_seen_.foreign_session) +
          " frames of another box session, " + std::to_string(u.seq_jumps - link_seen_.seq_jumps) +
          " beyond the sequence window, " + std::to_string(u.resyncs - link_seen_.resyncs) +
          " resynchronisations (box session " + std::to_string(backend_.udp->session()) +
          "); the supervisor faults (link) until reset");
  link_seen_ = u;
  if (summary)
    Event("udp link counters: frames_received " + std::to_string(u.frames_received) +
          ", delivered " + std::to_string(u.delivered) + ", bad_frames " +
          std::to_string(u.bad_frames) + ", late " + std::to_string(u.late) + ", superseded " +
          std::to_string(u.superseded) + ", seq_jumps " + std::to_string(u.seq_jumps) +
          ", foreign_session " + std::to_string(u.foreign_session) + ", resyncs " +
          std::to_string(u.resyncs));
}

void Daemon::Shutdown() {
  // Control commands that touch the backend are refused from here on (shutdown_requested_), and
  // the server stops before the backend is shut down, so no command races the backend's close.
  if (!loop_done_.load()) {
    // The loop forces a disarm every cycle (a racing client arm cannot win) and returns once the
    // supervisor is idle or faulted; bounded by ramp_s + 1 s.
    loop_->RequestStopAfterDisarm();
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration<double>(cfg_.supervisor.ramp_s + 1.0);
    while (std::chrono::steady_clock::now() < deadline && !loop_done_.load())
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (!loop_done_.load()) {
      Event("shutdown: the ramp down did not end within ramp_s + 1 s; stopping the loop");
      loop_->RequestStop();
    }
  }
  rt_thread_.Join();
  server_.Stop();
  LinkEvents(/*summary=*/true);                          // into the open log's events too
  const BackendResult r = backend_.backend->Shutdown();  // deactivates first: safe output
  Event("stopped after " + std::to_string(loop_->stats().cycles) + " cycles; backend " +
        backend_.backend->name() + " shut down (" + r.message + "), safe output written");
  const TelemetryFileStatus st = writer_.Close();
  if (!st.path.empty() && st.records > 0)
    std::fprintf(opt_.events, "activeseatd: log %s closed: %llu records, %llu overflows%s\n",
                 st.path.c_str(), static_cast<unsigned long long>(st.records),
                 static_cast<unsigned long long>(st.overflows),
                 st.ok ? "" : (", INCOMPLETE: " + st.error).c_str());
  writer_.Stop();
  std::fprintf(opt_.events, "activeseatd: exit\n");
  std::fflush(opt_.events);
}

// The control-socket commands are in daemon_requests.cpp.

}  // namespace activeseat
