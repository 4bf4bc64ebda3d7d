// A child process for the device tests (activeseatd, activeseat-virtual-rig, /bin/sh) with its
// stderr read line by line. Test support only.
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <string>
#include <vector>

namespace activeseat::test_support {

/// Runs `exe` with `args` (argv[0] = exe); stderr goes to a pipe this object reads. The child is
/// killed (SIGKILL) and reaped by the destructor unless Wait() reaped it.
class ChildProcess {
 public:
  ChildProcess(const std::string& exe, const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<std::string> copy = args;
      std::string e = exe;
      std::vector<char*> argv{e.data()};
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(e.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) ::close(fd_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// Every line read so far.
  const std::vector<std::string>& lines() const { return lines_; }

  /// The first line not yet returned that contains `what` (searching on from the last match);
  /// "" on EOF or 60 s without a new line.
  std::string WaitFor(const std::string& what) {
    for (std::size_t i = scanned_; i < lines_.size(); ++i)
      if (lines_[i].find(what) != std::string::npos) {
        scanned_ = i + 1;
        return lines_[i];
      }
    scanned_ = lines_.size();
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 60000) <= 0) return "";
      char buf[4096];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) return "";
      partial_.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      std::string found;
      while ((nl = partial_.find('\n')) != std::string::npos) {
        lines_.push_back(partial_.substr(0, nl));
        partial_.erase(0, nl + 1);
        if (found.empty() && lines_.back().find(what) != std::string::npos) {
          found = lines_.back();
          scanned_ = lines_.size();
        }
      }
      if (!found.empty()) return found;
      scanned_ = lines_.size();
    }
  }
  /// Reads everything until EOF; all lines.
  std::string All() {
    WaitFor("\x01never\x01");
    std::string s;
    for (const auto& l : lines_) s += l + "\n";
    return s;
  }
  /// Waits for the exit: the exit status, or 128 + the signal that killed it.
  int Wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  bool reaped_ = false;
  std::size_t scanned_ = 0;
  std::string partial_;
  std::vector<std::string> lines_;
};

}  // namespace activeseat::test_support
