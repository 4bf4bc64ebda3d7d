#include "ident/solver_log.hpp"

#include <mutex>
#include <thread>

#if __has_include(<glog/logging.h>)
#include <glog/logging.h>
#define ACTIVESEAT_HAVE_GLOG 1
#endif

namespace activeseat::ident_detail {

#ifdef ACTIVESEAT_HAVE_GLOG

namespace {

void QuietGlogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (google::IsGoogleLoggingInitialized()) return;
    google::InitGoogleLogging("activeseat");
    for (int s = google::GLOG_INFO; s < google::NUM_SEVERITIES; ++s)
      google::SetLogDestination(s, "");  // "" = no log file
    google::SetStderrLogging(google::GLOG_FATAL);
  });
}

const char* SeverityName(google::LogSeverity s) {
  switch (s) {
    case google::GLOG_INFO:
      return "INFO";
    case google::GLOG_WARNING:
      return "WARNING";
    case google::GLOG_ERROR:
      return "ERROR";
    default:
      return "FATAL";
  }
}

}  // namespace

struct SolverLogCapture::Impl : google::LogSink {
  std::thread::id owner = std::this_thread::get_id();
  mutable std::mutex mutex;
  std::vector<std::string> lines;

  void send(google::LogSeverity severity, const char*, const char*, int,
            const google::LogMessageTime&, const char* message, size_t len) override {
    if (std::this_thread::get_id() != owner) return;
    std::lock_guard<std::mutex> lock(mutex);
    if (lines.size() < 1000)
      lines.push_back(std::string(SeverityName(severity)) + ": " + std::string(message, len));
  }
};

SolverLogCapture::SolverLogCapture() : impl_(std::make_unique<Impl>()) {
  QuietGlogOnce();
  google::AddLogSink(impl_.get());
}

SolverLogCapture::~SolverLogCapture() { google::RemoveLogSink(impl_.get()); }

std::vector<std::string> SolverLogCapture::Lines() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->lines;
}

#else

struct SolverLogCapture::Impl {};
SolverLogCapture::SolverLogCapture() : impl_(std::make_unique<Impl>()) {}
SolverLogCapture::~SolverLogCapture() = default;
std::vector<std::string> SolverLogCapture::Lines() const { return {}; }

#endif

}  // namespace activeseat::ident_detail
