// The box side of the UDP protocol with a simulated seat and platform: activeseat-virtual-rig.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "device/calibration.hpp"
#include "device/excitation_spec.hpp"
#include "device/sim_backend.hpp"
#include "plant/excitation.hpp"

namespace activeseat {

/// Who clocks the virtual rig.
enum class RigClockMode {
  /// The box owns the sample clock (design notes §2.1): a tick every period on CLOCK_MONOTONIC
  /// (clock_nanosleep, TIMER_ABSTIME; late ticks skip slots, never burst), each tick applies the
  /// newest command, advances the plant one period and sends one sample.
  kBox,
  /// Lock-step, for fast deterministic tests: each received command advances the plant one
  /// period and is answered by one sample; a period without a command counts as a missed frame.
  kHost,
};

/// Settings of VirtualRig (the executable's command line maps onto them).
struct VirtualRigConfig {
  std::string address = "127.0.0.1";  ///< IPv4 address to listen on
  int port = 0;                       ///< UDP port, 0..65535 (0 = any; the chosen port is printed)
  RigClockMode clock = RigClockMode::kBox;
  double rate_hz = 500.0;  ///< sample rate [Hz], finite and > 0
  /// N_wd: after this many consecutive periods without a valid command the box drops to safe
  /// output (0 V, drive disabled) and latches; >= 1. Re-arm: a command with reset_watchdog and
  /// drive_enable = 0, after which drive_enable = 1 enables again. Default 3 (6 ms at 500 Hz).
  int watchdog_frames = 3;
  double duration_s = INFINITY;  ///< stop after this much rig time [s], > 0 (inf = until stopped)
  /// Fault injection: drop every sample frame whose seq is a positive multiple of drop_every
  /// (0 = off).
  int drop_every = 0;
  /// Fault injection: for seq a positive multiple of swap_every, send sample seq + 1 before seq
  /// (0 = off).
  int swap_every = 0;
  /// Platform motion: x_b = sine_amplitude_m·sin(2π·sine_hz·t) with a 1 s fade-in.
  double sine_hz = 2.0;             ///< [Hz], > 0
  double sine_amplitude_m = 0.005;  ///< [m], >= 0
  SimBackendConfig sim;             ///< the plant, its actuation delay and the converters
  /// The session id in every sample frame (udp_frame.hpp); 0 (default) = a random nonzero one
  /// drawn at start, so a restarted rig is a new session to the host.
  std::uint32_t session = 0;
};

/// Throws ConfigError naming the first invalid field.
void Validate(const VirtualRigConfig& config);

/// The platform motion of a rig with `config`: x_b = X·sin(2π·f·t) (SineExcitation) with a 1 s
/// fade-in (shorter for very short runs), X = sine_amplitude_m (a 1e-12 m sine when 0, i.e. at
/// rest), lasting duration_s + 1 s (1e9 s when unlimited).
std::unique_ptr<Excitation> VirtualRigExcitation(const VirtualRigConfig& config);

/// Counters of a run.
struct VirtualRigStats {
  std::uint64_t ticks = 0;          ///< plant periods simulated
  std::uint64_t commands = 0;       ///< valid command frames received
  std::uint64_t bad_frames = 0;     ///< datagrams discarded (size, CRC, magic, version, type)
  std::uint64_t late_commands = 0;  ///< commands not newer than the last applied one
  std::uint64_t samples_sent = 0;
  std::uint64_t dropped = 0;  ///< sample frames dropped by drop_every
  std::uint64_t swapped = 0;  ///< sample pairs reordered by swap_every
  std::uint64_t watchdog_trips = 0;
  std::uint64_t skipped_slots = 0;  ///< box clock: periods skipped because the rig woke late
};

/// The virtual rig: a UDP socket speaking udp_frame.hpp, a SimBackend for the seat and platform,
/// and the box watchdog. It also answers excitation request frames: the excitation string is
/// added to the platform sine (PlatformMix, switched in two ticks ahead of the plant's clock,
/// faded out over 0.5 s on a stop). Events are printed as single lines on `events` (stderr in the
/// executable), e.g.
///   virtual-rig: listening on 127.0.0.1:40123 (clock box, 500 Hz, watchdog 3 frames,
///     session 2864434397)
///   virtual-rig: drive enabled at tick 512
///   virtual-rig: watchdog bitten at tick 2310 after 3 missed frames (last command at tick 2307):
///     output safe, held 0 V, drive disabled
/// (one line), so tests and operators can follow it.
class VirtualRig {
 public:
  /// Validates, opens and binds the socket (throws ConfigError on bad settings or a socket error).
  VirtualRig(const VirtualRigConfig& config, std::FILE* events);
  ~VirtualRig();
  /// The bound UDP port.
  int port() const noexcept { return port_; }
  /// Runs until `stop` becomes true or duration_s of rig time has passed. Returns 0.
  int Run(const std::atomic<bool>& stop);
  const VirtualRigStats& stats() const noexcept { return stats_; }
  /// The session id this run sends.
  std::uint32_t session() const noexcept { return session_; }

 private:
  bool Receive(bool* got, std::uint32_t* flags, std::int32_t* counts);
  // An excitation request (udp_frame.hpp): start/stop on the platform, answered to `from`.
  void HandleExcitation(const std::uint8_t* buf, const void* from);
  void Apply(bool got, std::uint32_t flags, std::int32_t counts);
  void SendSample(const SensorSample& s);
  void SendFrame(const SensorSample& s);

  VirtualRigConfig cfg_;
  std::FILE* events_;
  std::unique_ptr<Excitation> excitation_;  // a PlatformMix over VirtualRigExcitation
  PlatformMix* mix_ = nullptr;
  std::unique_ptr<SimBackend> sim_;
  int fd_ = -1;
  int port_ = 0;
  bool have_peer_ = false;
  unsigned char peer_[16] = {};  // sockaddr_in
  bool have_cmd_ = false;
  std::uint32_t last_cmd_seq_ = 0;
  std::uint64_t last_cmd_tick_ = 0;
  int missed_ = 0;
  bool bitten_ = false;
  bool enabled_ = false;
  bool held_swap_ = false;
  SensorSample swap_sample_;
  VirtualRigStats stats_;
  std::uint32_t session_ = 0;
};

}  // namespace activeseat
