// activeseat-virtual-rig: a simulated seat rig behind the UDP frame protocol (cpp/device/
// udp_frame.hpp, docs/rig.md), for tests and demos of the device layer.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "common/config_error.hpp"
#include "device/virtual_rig.hpp"
#include "plant/plant_params.hpp"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop.store(true); }

const char* kUsage =
    "usage: activeseat-virtual-rig [options]\n"
    "  --address A          IPv4 address to listen on (127.0.0.1)\n"
    "  --port P             UDP port (0 = any; the port is printed on stderr)\n"
    "  --clock box|host     box: own 500 Hz clock; host: one period per command (box)\n"
    "  --rate-hz F          sample rate (500)\n"
    "  --watchdog-frames N  missed frames before the safe output (3)\n"
    "  --duration-s T       stop after T s of rig time (run until SIGTERM/SIGINT)\n"
    "  --drop-every K       drop sample frames with seq a multiple of K (off)\n"
    "  --swap-every K       send sample seq+1 before seq for seq a multiple of K (off)\n"
    "  --session N          session id in the sample frames (default: random at start)\n"
    "  --sine-hz F          platform sine frequency (2)\n"
    "  --sine-amp-m X       platform sine amplitude [m] (0.005)\n"
    "  --delay-ms D         actuation delay (the plant's tau_bar)\n"
    "  --params FILE        plant parameter TOML file (paper_nominal defaults)\n"
    "Events (listening port, drive enable, watchdog) are printed on stderr, one per line.\n";

}  // namespace

int main(int argc, char** argv) {
  using activeseat::ConfigError;
  activeseat::VirtualRigConfig cfg;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
      }
      if (i + 1 >= argc) throw ConfigError(a, "needs a value");
      const std::string v = argv[++i];
      auto num = [&](const std::string& name) {
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0')
          throw ConfigError(name, "= \"" + v + "\" (not a number)");
        return d;
      };
      auto integer = [&](const std::string& name) {
        const double d = num(name);
        if (d != static_cast<int>(d)) throw ConfigError(name, "= \"" + v + "\" (not an integer)");
        return static_cast<int>(d);
      };
      if (a == "--address")
        cfg.address = v;
      else if (a == "--port")
        cfg.port = integer(a);
      else if (a == "--clock") {
        if (v == "box")
          cfg.clock = activeseat::RigClockMode::kBox;
        else if (v == "host")
          cfg.clock = activeseat::RigClockMode::kHost;
        else
          throw ConfigError(a, "= \"" + v + "\" (must be box or host)");
      } else if (a == "--rate-hz") {
        cfg.rate_hz = num(a);
        cfg.sim.sample_time_s = 1.0 / cfg.rate_hz;
      } else if (a == "--watchdog-frames")
        cfg.watchdog_frames = integer(a);
      else if (a == "--duration-s")
        cfg.duration_s = num(a);
      else if (a == "--drop-every")
        cfg.drop_every = integer(a);
      else if (a == "--swap-every")
        cfg.swap_every = integer(a);
      else if (a == "--session")
        cfg.session = static_cast<std::uint32_t>(integer(a));
      else if (a == "--sine-hz")
        cfg.sine_hz = num(a);
      else if (a == "--sine-amp-m")
        cfg.sine_amplitude_m = num(a);
      else if (a == "--delay-ms")
        cfg.sim.delay_s = num(a) * 1e-3;
      else if (a == "--params")
        cfg.sim.plant = activeseat::LoadPlantParams(v);
      else
        throw ConfigError(a, "unknown option (see --help)");
    }
    std::signal(SIGTERM, OnSignal);
    std::signal(SIGINT, OnSignal);
    activeseat::VirtualRig rig(cfg, stderr);
    return rig.Run(g_stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "virtual-rig: error: %s\n", e.what());
    return 2;
  }
}
