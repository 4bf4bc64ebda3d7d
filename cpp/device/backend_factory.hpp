// Construction of the daemon's IoBackend from its parsed configuration (one factory for every
// backend kind; each backend table has its own parse function in daemon_config.cpp).
#pragma once

#include <memory>

#include "device/daemon_config.hpp"
#include "device/excitation_spec.hpp"
#include "device/io_backend.hpp"
#include "device/udp_backend.hpp"
#include "plant/excitation.hpp"

namespace activeseat {

/// A backend and what it needs to outlive it (the sim backend's platform motion).
struct BackendBundle {
  std::unique_ptr<Excitation> excitation;  ///< null unless the backend simulates the platform
  /// The switchable platform motion (the same object as `excitation`) of a backend on which
  /// start_excitation works; null otherwise.
  PlatformMix* platform = nullptr;
  /// The udp backend (the same object as `backend`), whose box may accept excitation frames;
  /// null for other kinds.
  UdpBackend* udp = nullptr;
  std::unique_ptr<IoBackend> backend;
};

/// The unconfigured backend of `config.backend`. Throws ConfigError for a kind this build lacks.
BackendBundle MakeBackend(const DaemonConfig& config);

}  // namespace activeseat
