// activeseatd: the rig daemon (cpp/device/daemon.hpp, docs/rig.md).
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

#include "common/config_error.hpp"
#include "common/io_error.hpp"
#include "device/daemon.hpp"
#include "device/daemon_config.hpp"
#include "device/telemetry_writer.hpp"

namespace {

const char* kUsage =
    "usage: activeseatd --config FILE [--allow-non-rt] [--cycles N]\n"
    "  --config FILE    daemon configuration (TOML; see docs/rig.md and the templates below)\n"
    "  --allow-non-rt   drive real hardware even without SCHED_FIFO and locked memory\n"
    "  --cycles N       stop after N loop cycles (default: run until SIGTERM/SIGINT/shutdown)\n"
    "Exit status: 0 clean shutdown, 1 backend/socket failure, 2 configuration error,\n"
    "3 refused to drive real hardware without real-time scheduling.\n";

// The folder of the shipped configuration templates: <bin>/../data/rig next to an installed
// daemon (the wheel's activeseat/bin, activeseat/data), else the source tree's data/rig.
std::string TemplateDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "data" / "rig";
    if (std::filesystem::is_regular_file(installed / "sim.toml", ec))
      return installed.lexically_normal().string();
  }
  const std::filesystem::path source = ACTIVESEAT_RIG_TEMPLATE_DIR;
  if (std::filesystem::is_regular_file(source / "sim.toml", ec)) return source.string();
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  activeseat::DaemonOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      const std::string dir = TemplateDir();
      if (dir.empty())
        std::fputs("Configuration templates: not found (data/rig/*.toml of the package).\n",
                   stdout);
      else
        std::printf("Configuration templates: %s/sim.toml (simulated rig), %s/udp.toml (UDP box)\n",
                    dir.c_str(), dir.c_str());
      return 0;
    }
    if (a == "--allow-non-rt") {
      opt.allow_non_rt = true;
      continue;
    }
    if ((a == "--config" || a == "--cycles") && i + 1 < argc) {
      const std::string v = argv[++i];
      if (a == "--config") {
        config_path = v;
      } else {
        char* end = nullptr;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (end == v.c_str() || *end != '\0' || n < 1) {
          std::fprintf(stderr, "activeseatd: error: --cycles = \"%s\" (must be an integer >= 1)\n",
                       v.c_str());
          return 2;
        }
        opt.cycles = n;
      }
      continue;
    }
    std::fprintf(stderr, "activeseatd: error: %s: unknown option or missing value\n%s", a.c_str(),
                 kUsage);
    return 2;
  }
  if (config_path.empty()) {
    std::fprintf(stderr, "activeseatd: error: --config FILE is required\n%s", kUsage);
    return 2;
  }
  // No HDF5 clean-up at exit: after a failed write (full disk) the library's exit handler would
  // retry closing the failed file and crash; the daemon closes its files itself.
  activeseat::DisableHdf5CleanupAtExit();
  // SIGTERM and SIGINT are taken by a signalfd; block them before any thread starts.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  const int sfd = signalfd(-1, &set, SFD_CLOEXEC);
  if (sfd < 0) {
    // SIGTERM/SIGINT are blocked: without the signalfd they would never be read.
    std::fprintf(stderr, "activeseatd: error: signalfd: %s\n", std::strerror(errno));
    return 1;
  }
  try {
    const activeseat::DaemonConfig cfg = activeseat::LoadDaemonConfig(config_path);
    activeseat::Daemon daemon(cfg, opt);
    const int rc = daemon.Run(sfd);
    return rc;
  } catch (const activeseat::ConfigError& e) {
    std::fprintf(stderr, "activeseatd: error: %s\n", e.what());
    return 2;
  } catch (const activeseat::IoError& e) {  // a config or controller file that cannot be read
    std::fprintf(stderr, "activeseatd: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "activeseatd: error: %s\n", e.what());
    return 1;
  }
}
