// The control-socket requests of the daemon (docs/rig.md, "Control socket"): dispatch, status and
// statistics, supervisor requests, load_controller, logs and excitations. The loop, its threads
// and shutdown are in daemon.cpp.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "common/version.hpp"
#include "device/daemon.hpp"

namespace activeseat {

using json = nlohmann::json;

namespace {

constexpr double kRequestTimeoutS = 2.0;

// 2026-12-13T19:00:00.123Z → 20261213T190000.123Z
std::string CompactUtc() {
  std::string s = UtcNowIso();
  std::string out;
  for (char c : s.substr(0, 23))
    if (c != '-' && c != ':') out += c;
  return out + "Z";
}

std::atomic<std::uint64_t> log_counter{0};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

json UdpCounters(const UdpBackendStats& u, std::uint32_t session) {
  return {{"frames_received", u.frames_received}, {"delivered", u.delivered},
          {"bad_frames", u.bad_frames},           {"late", u.late},
          {"superseded", u.superseded},           {"seq_jumps", u.seq_jumps},
          {"foreign_session", u.foreign_session}, {"resyncs", u.resyncs},
          {"commands_sent", u.commands_sent},     {"send_errors", u.send_errors},
          {"receive_errors", u.receive_errors},   {"session", session}};
}

}  // namespace

bool Daemon::Urgent(const std::string& cmd) const {
  return cmd == "status" || cmd == "stats" || cmd == "disarm" || cmd == "shutdown";
}

json Daemon::Handle(const std::string& cmd, const json& req, const PeerCredentials& peer) {
  if (cmd == "status") return Status();
  if (cmd == "stats") return Stats();
  if (shutdown_requested_.load() && (cmd == "load_controller" || cmd == "start_log" ||
                                     cmd == "start_excitation" || cmd == "stop_excitation"))
    throw ControlError("rejected", cmd + ": the daemon is shutting down");
  if (cmd == "arm") {
    std::string why, path;
    {
      std::lock_guard<std::mutex> lk(mu_);
      why = controller_uncertified_;
      path = controller_path_;
    }
    if (!why.empty() && !cfg_.control.allow_uncertified) {
      Event("arm refused: controller " + path + " is uncertified: " + why, &peer);
      throw ControlError("rejected", "arm refused: the controller " + path +
                                         " is uncertified: " + why +
                                         "; load a certified controller, or set "
                                         "[control].allow_uncertified = true to run it anyway");
    }
    if (!why.empty())
      Event("arming the uncertified controller " + path +
                " ([control].allow_uncertified = true): " + why,
            &peer);
    return PostRequest(SupervisorRequest::kArm, "arm", peer);
  }
  if (cmd == "disarm") return PostRequest(SupervisorRequest::kDisarm, "disarm", peer);
  if (cmd == "reset") return PostRequest(SupervisorRequest::kReset, "reset", peer);
  if (cmd == "load_controller") return LoadController(req, peer);
  if (cmd == "start_log") return StartLog(req, &peer);
  if (cmd == "stop_log") return StopLog(&peer);
  if (cmd == "start_excitation") return StartExcitation(req, peer);
  if (cmd == "stop_excitation") return StopExcitation(peer);
  if (cmd == "shutdown") {
    Event("shutdown requested", &peer);
    RequestShutdown();
    return json::object();
  }
  throw ControlError("unknown_command", "cmd = \"" + cmd + "\" (unknown command)");
}

double Daemon::PlantTime() const noexcept {
  return static_cast<double>(loop_->published_cycles()) * cfg_.rt.period_s;
}

std::string Daemon::ActiveExcitation() {
  if (backend_.platform) return backend_.platform->active_name(PlantTime());
  std::lock_guard<std::mutex> lk(mu_);
  if (!box_excitation_.empty() && PlantTime() < box_excitation_end_s_) return box_excitation_;
  return "";
}

// Sends an excitation request to the udp box and waits for its reply: the reply's status, or -1
// if the box did not answer within 1 s (a box without excitation frames, i.e. not the virtual
// rig).
std::int32_t Daemon::BoxExcitationRequest(bool start, const std::string& spec, double duration_s) {
  const std::uint32_t seq = backend_.udp->SendExcitation(start, spec, duration_s);
  if (seq == 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (std::chrono::steady_clock::now() < deadline) {
    std::uint32_t echo = 0;
    std::int32_t status = 0;
    if (backend_.udp->excitation_reply(&echo, &status) && echo == seq) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return -1;
}

json Daemon::StartExcitation(const json& req, const PeerCredentials& peer) {
  if (!req.contains("excitation") || !req["excitation"].is_string())
    throw ControlError("bad_request", "\"excitation\" is missing or not a string");
  double duration = NAN;
  if (req.contains("duration_s")) {
    if (!req["duration_s"].is_number())
      throw ControlError("bad_request", "\"duration_s\" is not a number");
    duration = req["duration_s"].get<double>();
  }
  const std::string spec = req["excitation"].get<std::string>();
  if (!backend_.platform && !backend_.udp)
    throw ControlError("rejected", std::string("start_excitation: the ") +
                                       BackendKindName(cfg_.backend) +
                                       " backend cannot move the platform");
  const std::string running = ActiveExcitation();
  if (!running.empty())
    throw ControlError("rejected", "excitation \"" + running + "\" is running; stop it first");
  std::unique_ptr<Excitation> e;
  try {
    e = MakeExcitationFromSpec(spec, duration);
  } catch (const ConfigError& err) {
    throw ControlError("invalid_argument", err.what());
  }
  const double cut = std::isnan(duration) ? INFINITY : duration;
  if (backend_.platform) {
    // Switched in 25 cycles ahead of the plant's clock: at a sample boundary the RT thread has
    // not integrated past yet.
    const double t0 = PlantTime() + 25 * cfg_.rt.period_s;
    backend_.platform->Start(std::move(e), spec, t0, cut, 0.5);
  } else {
    if (spec.size() + 1 > kExcitationSpecBytes)
      throw ControlError("invalid_argument", "excitation = \"" + spec + "\" (longer than " +
                                                 std::to_string(kExcitationSpecBytes - 1) +
                                                 " bytes)");
    const std::int32_t st = BoxExcitationRequest(true, spec, duration);
    if (st < 0)
      throw ControlError("rejected",
                         "start_excitation: the udp box did not answer the excitation request "
                         "(only activeseat-virtual-rig implements it)");
    if (st == 1)
      throw ControlError("invalid_argument", "excitation = \"" + spec + "\" (refused by the box)");
    if (st != 0) throw ControlError("rejected", "start_excitation: the box runs an excitation");
    std::lock_guard<std::mutex> lk(mu_);
    box_excitation_ = spec;
    box_excitation_end_s_ = PlantTime() + std::min(cut + 0.5, e->duration_s());
  }
  Event("start_excitation " + spec, &peer);
  return {{"name", spec}};
}

json Daemon::StopExcitation(const PeerCredentials& peer) {
  if (!backend_.platform && !backend_.udp)
    throw ControlError("rejected", std::string("stop_excitation: the ") +
                                       BackendKindName(cfg_.backend) +
                                       " backend cannot move the platform");
  const std::string running = ActiveExcitation();
  if (running.empty()) return json::object();
  if (backend_.platform) {
    backend_.platform->Stop(PlantTime() + 25 * cfg_.rt.period_s);
  } else {
    if (BoxExcitationRequest(false, running, NAN) != 0)
      throw ControlError("internal", "stop_excitation: the udp box did not answer");
    std::lock_guard<std::mutex> lk(mu_);
    box_excitation_end_s_ = std::min(box_excitation_end_s_, PlantTime() + 0.55);
  }
  Event("stop_excitation " + running + " (0.5 s fade-out)", &peer);
  return json::object();
}

json Daemon::Status() {
  const SupervisorState s = loop_->published_state();
  json st;
  st["state"] = SupervisorStateName(s);
  st["faults"] = FaultNames(loop_->published_latched_faults());
  st["cycle"] = loop_->published_cycles();
  st["backend"] = BackendKindName(cfg_.backend);
  {
    std::lock_guard<std::mutex> lk(mu_);
    st["controller"] = {
        {"path", controller_path_},
        {"name", controller_name_},
        {"certified_level", controller_level_},
        {"uncertified_reason",
         controller_uncertified_.empty() ? json(nullptr) : json(controller_uncertified_)}};
  }
  const TelemetryFileStatus f = writer_.file_status();
  const std::string log_error = writer_.log_error();
  st["logging"] = {{"active", f.active},
                   {"path", f.path.empty() ? json(nullptr) : json(f.path)},
                   {"records", f.records},
                   {"overflows", f.overflows},
                   {"dropped", f.dropped},
                   {"ok", log_error.empty()},  // sticky: false after any failed log write
                   {"error", log_error.empty() ? json(nullptr) : json(log_error)}};
  const std::string exc = ActiveExcitation();
  st["excitation"] = {{"active", !exc.empty()}, {"name", exc.empty() ? json(nullptr) : json(exc)}};
  if (backend_.udp)
    st["udp"] = UdpCounters(backend_.udp->published_stats(), backend_.udp->session());
  st["uptime_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  st["version"] = Version();
  st["pid"] = static_cast<long>(::getpid());
  return st;
}

json Daemon::Stats() {
  const TelemetryStats s = writer_.stats();
  json j;
  j["cycles"] = s.cycles;
  j["overrun_events"] = s.overrun_events;
  j["missed_cycles"] = s.missed_cycles;
  j["no_new_sample"] = s.no_new_sample;
  j["read_errors"] = s.read_errors;
  j["write_errors"] = s.write_errors;
  j["log_overflows"] = s.log_overflows;
  j["max_latency_ns"] = s.max_latency_ns;
  j["max_exec_ns"] = s.max_exec_ns;
  j["jitter_histogram"] = {
      {"bin_ns", s.jitter_bin_ns},
      {"counts", std::vector<std::uint64_t>(s.jitter_histogram.begin(), s.jitter_histogram.end())}};
  j["latency_ns"] = {
      {"p50", s.latency_p50_ns}, {"p99", s.latency_p99_ns}, {"max", s.max_latency_ns}};
  if (backend_.udp)
    j["udp"] = UdpCounters(backend_.udp->published_stats(), backend_.udp->session());
  return j;
}

json Daemon::PostRequest(SupervisorRequest r, const char* what, const PeerCredentials& peer) {
  if (loop_done_.load() || shutdown_requested_.load())
    throw ControlError("rejected", std::string(what) + ": the daemon is shutting down");
  std::lock_guard<std::mutex> lk(request_mu_);
  const std::uint64_t before = loop_->requests_taken();
  loop_->Request(r);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(kRequestTimeoutS);
  while (loop_->requests_taken() == before) {
    if (std::chrono::steady_clock::now() > deadline)
      throw ControlError("internal", std::string(what) + ": the RT loop did not take the request");
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const SupervisorState s = loop_->published_state();
  if (loop_->last_request_refused()) {
    std::string why =
        std::string(what) + " refused by the supervisor in state " + SupervisorStateName(s);
    const auto faults = FaultNames(loop_->published_latched_faults());
    if (!faults.empty()) {
      why += " (latched faults:";
      for (const auto& f : faults) why += " " + f;
      why += ")";
    }
    throw ControlError("rejected", why);
  }
  Event(std::string(what) + " -> " + SupervisorStateName(s), &peer);
  return {{"state", SupervisorStateName(s)}};
}

json Daemon::LoadController(const json& req, const PeerCredentials& peer) {
  if (!req.contains("path") || !req["path"].is_string())
    throw ControlError("bad_request", "\"path\" is missing or not a string");
  const std::string path = req["path"].get<std::string>();
  const SupervisorState s = loop_->published_state();
  if (s != SupervisorState::kIdle)
    throw ControlError("rejected",
                       std::string("load_controller is allowed only while idle (state ") +
                           SupervisorStateName(s) + ")");
  std::unique_ptr<AdaptiveWeightedController> next;
  std::string text, uncertified;
  int level = 0;
  auto RefuseLoad = [&](const std::exception& e) {
    Event(std::string("load_controller failed, the old controller keeps running: ") + e.what(),
          &peer);
    throw ControlError("invalid_argument", e.what());
  };
  try {
    const std::string allowed = AllowedControllerPath(cfg_.control.controller_dir, path);
    text = ReadControllerText(allowed, cfg_.control.controller_dir);
    const ControllerFile file = ParseControllerFile(text, path);
    const double T = file.controller.sample_time_s;
    if (std::fabs(T - cfg_.rt.period_s) > 1e-9 * cfg_.rt.period_s)
      throw ConfigError(path + ": controller.sample_time_s",
                        "= " + FormatValue(T) + " (must equal the loop period rt.period_s = " +
                            FormatValue(cfg_.rt.period_s) + ")");
    Prefixed(path + ": ", [&] { CheckRigController(file.controller, cfg_.calibration.output); });
    next = std::make_unique<AdaptiveWeightedController>(file.controller);
    uncertified = UncertifiedReason(file);
    level = uncertified.empty() ? file.certificate.highest_level : 0;  // CertifiedLevel
  } catch (const IoError& e) {                                         // the file cannot be read
    RefuseLoad(e);
  } catch (const ConfigError& e) {  // its content is refused
    RefuseLoad(e);
  }
  const std::string name = next->name();
  if (!controller_->Install(std::move(next), kRequestTimeoutS)) {
    Event("load_controller failed: the RT loop did not take the controller", &peer);
    throw ControlError("internal", "the RT loop did not take the new controller; the old one runs");
  }
  {
    std::lock_guard<std::mutex> lk(mu_);
    controller_path_ = AllowedControllerPath(cfg_.control.controller_dir, path);
    controller_name_ = name;
    controller_text_ = text;
    controller_uncertified_ = uncertified;
    controller_level_ = level;
  }
  Event("load_controller " + path + " (" + name + ")" +
            (uncertified.empty() ? "" : ", uncertified: " + uncertified),
        &peer);
  return {{"path", path},
          {"name", name},
          {"certified_level", level},
          {"uncertified_reason", uncertified.empty() ? json(nullptr) : json(uncertified)}};
}

std::string Daemon::LogMetadata() const {
  json m;
  {
    std::lock_guard<std::mutex> lk(mu_);
    m["controller_path"] = controller_path_;
    m["controller_name"] = controller_name_;
    m["controller_file"] = controller_text_;
  }
  m["config"] = cfg_.text;
  m["config_path"] = cfg_.origin;
  m["backend"] = BackendKindName(cfg_.backend);
  m["version"] = Version();
  m["start_utc"] = UtcNowIso();
  m["period_s"] = cfg_.rt.period_s;
  m["daemon_pid"] = static_cast<long>(::getpid());
  m["provenance"] = "activeseatd";
  return m.dump();
}

json Daemon::StartLog(const json& req, const PeerCredentials* peer) {
  LogFormat format = cfg_.log.format;
  bool has_format = false;
  if (req.contains("format")) {
    if (!req["format"].is_string()) throw ControlError("bad_request", "\"format\" is not a string");
    const std::string f = req["format"].get<std::string>();
    if (f == "hdf5")
      format = LogFormat::kHdf5;
    else if (f == "csv")
      format = LogFormat::kCsv;
    else
      throw ControlError("invalid_argument",
                         "format = \"" + f + "\" (must be \"hdf5\" or \"csv\")");
    has_format = true;
  }
  // "name" (or its older spelling "path"): a file name inside [log].dir.
  std::string key = req.contains("name") ? "name" : "path";
  std::string name;
  if (req.contains(key)) {
    if (!req[key].is_string()) throw ControlError("bad_request", "\"" + key + "\" is not a string");
    name = req[key].get<std::string>();
    if (!has_format && EndsWith(name, ".csv")) format = LogFormat::kCsv;
    name = CheckLogName(key, name, format);
  } else {
    // Unique: milliseconds and a counter (the writer refuses an existing path anyway).
    name = "activeseat-" + CompactUtc() + "-" + std::to_string(log_counter.fetch_add(1) + 1) +
           (format == LogFormat::kCsv ? ".csv" : ".h5");
  }
  const std::string path = cfg_.log.dir + "/" + name;
  if (writer_.file_status().active)
    throw ControlError("rejected", "a log is already open: " + writer_.file_status().path);
  try {
    writer_.Open(path, format, LogMetadata());
  } catch (const IoError& e) {
    throw ControlError("invalid_argument", e.what());
  } catch (const ConfigError& e) {
    throw ControlError("invalid_argument", e.what());
  }
  Event(std::string("start_log ") + path + " (" + LogFormatName(format) + ")", peer);
  return {{"path", path}, {"name", name}};
}

json Daemon::StopLog(const PeerCredentials* peer) {
  if (!writer_.file_status().active) throw ControlError("rejected", "no log is open");
  LinkEvents(/*summary=*/true);
  Event("stop_log", peer);  // recorded in the file's events
  const TelemetryFileStatus st = writer_.Close();
  if (!st.ok)
    throw ControlError("io_error", st.error + " (" + std::to_string(st.records) +
                                       " records written, " + std::to_string(st.dropped) +
                                       " dropped)");
  return {{"path", st.path}, {"records", st.records}, {"overflows", st.overflows}};
}

}  // namespace activeseat
