#include "device/backend_factory.hpp"

#include <cmath>

#include "common/config_error.hpp"
#ifdef ACTIVESEAT_HAVE_COMEDI
#include "device/comedi_backend.hpp"
#endif
#include "device/replay_backend.hpp"
#include "device/sim_backend.hpp"
#include "device/udp_backend.hpp"
#include "device/virtual_rig.hpp"

namespace activeseat {

BackendBundle MakeBackend(const DaemonConfig& c) {
  BackendBundle b;
  switch (c.backend) {
    case BackendKind::kSim: {
      VirtualRigConfig motion;  // the virtual rig's platform sine, for the same behaviour
      motion.sine_hz = c.sim_sine_hz;
      motion.sine_amplitude_m = c.sim_sine_amplitude_m;
      motion.duration_s = INFINITY;
      auto mix = std::make_unique<PlatformMix>(VirtualRigExcitation(motion));
      b.platform = mix.get();
      b.excitation = std::move(mix);
      b.backend = std::make_unique<SimBackend>(c.sim, *b.excitation);
      break;
    }
    case BackendKind::kUdp: {
      auto udp = std::make_unique<UdpBackend>(c.udp);
      b.udp = udp.get();
      b.backend = std::move(udp);
    } break;
    case BackendKind::kReplay: {
      auto replay = std::make_unique<ReplayBackend>(c.replay);
      replay->Load();  // a bad log is a ConfigError now, not a failed configure later
      b.backend = std::move(replay);
    } break;
    case BackendKind::kComedi:
#ifdef ACTIVESEAT_HAVE_COMEDI
      b.backend = std::make_unique<ComediBackend>(c.comedi);
      break;
#else
      throw ConfigError("backend", "= \"comedi\" (this build has no comedi backend)");
#endif
  }
  return b;
}

}  // namespace activeseat
