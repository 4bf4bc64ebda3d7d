#include "device/virtual_rig.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <random>

#include "common/config_error.hpp"
#include "device/clock.hpp"
#include "device/udp_frame.hpp"
#include "plant/sine_excitation.hpp"

namespace activeseat {

void Validate(const VirtualRigConfig& c) {
  in_addr a{};
  if (inet_pton(AF_INET, c.address.c_str(), &a) != 1)
    throw ConfigError("address", "= \"" + c.address + "\" (not an IPv4 address)");
  if (c.port < 0 || c.port > 65535)
    throw ConfigError("port", "= " + std::to_string(c.port) + " (must be in [0, 65535])");
  RequirePositive("rate_hz", c.rate_hz);
  if (c.watchdog_frames < 1)
    throw ConfigError("watchdog_frames",
                      "= " + std::to_string(c.watchdog_frames) + " (must be >= 1)");
  if (!(c.duration_s > 0.0))
    throw ConfigError("duration_s", "= " + FormatValue(c.duration_s) + " (must be > 0)");
  if (c.drop_every < 0)
    throw ConfigError("drop_every", "= " + std::to_string(c.drop_every) + " (must be >= 0)");
  if (c.swap_every < 0)
    throw ConfigError("swap_every", "= " + std::to_string(c.swap_every) + " (must be >= 0)");
  RequirePositive("sine_hz", c.sine_hz);
  RequireNonNegative("sine_amplitude_m", c.sine_amplitude_m);
  if (std::fabs(1.0 / c.rate_hz - c.sim.sample_time_s) > 1e-12)
    throw ConfigError("sim.sample_time_s",
                      "= " + FormatValue(c.sim.sample_time_s) +
                          " (must equal 1/rate_hz = " + FormatValue(1.0 / c.rate_hz) + ")");
}

std::unique_ptr<Excitation> VirtualRigExcitation(const VirtualRigConfig& c) {
  SineParams sp;
  sp.frequency_hz = c.sine_hz;
  sp.displacement_amplitude_m = c.sine_amplitude_m > 0.0 ? c.sine_amplitude_m : 1e-12;
  sp.duration_s = std::isfinite(c.duration_s) ? c.duration_s + 1.0 : 1e9;
  sp.fade_in_s = std::min(1.0, 0.5 * sp.duration_s);
  return std::make_unique<SineExcitation>(sp);
}

VirtualRig::VirtualRig(const VirtualRigConfig& config, std::FILE* events)
    : cfg_(config), events_(events) {
  Validate(cfg_);
  auto mix = std::make_unique<PlatformMix>(VirtualRigExcitation(cfg_));
  mix_ = mix.get();
  excitation_ = std::move(mix);
  sim_ = std::make_unique<SimBackend>(cfg_.sim, *excitation_);
  if (!sim_->Configure().ok() || !sim_->Activate().ok())
    throw ConfigError("sim", "the simulated plant could not be configured");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw ConfigError("port", std::string("socket: ") + std::strerror(errno));
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(cfg_.port));
  inet_pton(AF_INET, cfg_.address.c_str(), &sa.sin_addr);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw ConfigError("port", "= " + std::to_string(cfg_.port) + " (bind: " + err + ")");
  }
  socklen_t len = sizeof sa;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len);
  port_ = ntohs(sa.sin_port);
  session_ = cfg_.session;
  if (session_ == 0) {
    std::random_device rd;
    while (session_ == 0) session_ = static_cast<std::uint32_t>(rd());
  }
  std::fprintf(
      events_,
      "virtual-rig: listening on %s:%d (clock %s, %g Hz, watchdog %d frames, session %u)\n",
      cfg_.address.c_str(), port_, cfg_.clock == RigClockMode::kBox ? "box" : "host", cfg_.rate_hz,
      cfg_.watchdog_frames, session_);
  std::fflush(events_);
}

VirtualRig::~VirtualRig() {
  if (fd_ >= 0) ::close(fd_);
}

bool VirtualRig::Receive(bool* got, std::uint32_t* flags, std::int32_t* counts) {
  std::uint8_t buf[256];
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n =
        ::recvfrom(fd_, buf, sizeof buf, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    if (static_cast<std::size_t>(n) == kExcitationFrameSize) {
      HandleExcitation(buf, &from);
      continue;
    }
    CommandFrame f;
    if (DecodeCommand(buf, static_cast<std::size_t>(n), &f) != FrameStatus::kOk) {
      ++stats_.bad_frames;
      continue;
    }
    if (have_cmd_ && static_cast<std::int32_t>(f.seq - last_cmd_seq_) <= 0) {
      ++stats_.late_commands;
      continue;
    }
    ++stats_.commands;
    have_cmd_ = true;
    last_cmd_seq_ = f.seq;
    *got = true;
    *flags = f.flags;
    *counts = f.dac_counts;
    if (!have_peer_ || std::memcmp(peer_, &from, sizeof from) != 0) {
      std::memcpy(peer_, &from, sizeof from);
      if (!have_peer_) {
        char a[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, &from.sin_addr, a, sizeof a);
        std::fprintf(events_, "virtual-rig: peer %s:%d\n", a, ntohs(from.sin_port));
        std::fflush(events_);
      }
      have_peer_ = true;
    }
  }
}

void VirtualRig::HandleExcitation(const std::uint8_t* buf, const void* from) {
  ExcitationFrame f;
  if (DecodeExcitation(buf, kExcitationFrameSize, &f) != FrameStatus::kOk) {
    ++stats_.bad_frames;
    return;
  }
  const double T = 1.0 / cfg_.rate_hz;
  const double t_next = static_cast<double>(stats_.ticks + 2) * T;  // ahead of the plant
  const std::string spec(f.spec.data());
  ExcitationReplyFrame r;
  r.echo_seq = f.seq;
  if (f.flags & kExcitationStop) {
    const std::string running = mix_->active_name(t_next);
    mix_->Stop(t_next);
    if (!running.empty())
      std::fprintf(events_, "virtual-rig: excitation %s stopped at tick %llu (0.5 s fade-out)\n",
                   running.c_str(), static_cast<unsigned long long>(stats_.ticks));
  } else if (!mix_->active_name(t_next).empty()) {
    r.status = 2;
  } else {
    const double duration = f.duration_ns > 0 ? static_cast<double>(f.duration_ns) * 1e-9 : NAN;
    try {
      mix_->Start(MakeExcitationFromSpec(spec, duration), spec, t_next,
                  std::isnan(duration) ? INFINITY : duration, 0.5);
      // The start instant is t_next (rig time; sample `ticks + 2` of the platform).
      std::fprintf(events_, "virtual-rig: excitation %s starts at t = %.6f s (tick %llu)\n",
                   spec.c_str(), t_next, static_cast<unsigned long long>(stats_.ticks + 2));
    } catch (const ConfigError& e) {
      r.status = 1;
      std::fprintf(events_, "virtual-rig: excitation refused: %s\n", e.what());
    }
  }
  std::fflush(events_);
  std::array<std::uint8_t, kExcitationReplySize> out;
  EncodeExcitationReply(r, out);
  ::sendto(fd_, out.data(), out.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
           static_cast<const sockaddr*>(from), sizeof(sockaddr_in));
}

void VirtualRig::Apply(bool got, std::uint32_t flags, std::int32_t counts) {
  const std::uint64_t tick = stats_.ticks;
  if (got) {
    missed_ = 0;
    last_cmd_tick_ = tick;
    const bool want = flags & kCommandDriveEnable;
    if (bitten_) {
      if ((flags & kCommandResetWatchdog) && !want) {
        bitten_ = false;
        std::fprintf(events_, "virtual-rig: watchdog re-armed at tick %llu\n",
                     static_cast<unsigned long long>(tick));
        std::fflush(events_);
      }
      return;  // output stays safe until a later enable
    }
    Command c;
    c.drive_enable = want;
    c.dac_counts = counts;
    sim_->write(c);
    if (want != enabled_) {
      std::fprintf(events_, "virtual-rig: drive %s at tick %llu\n", want ? "enabled" : "disabled",
                   static_cast<unsigned long long>(tick));
      std::fflush(events_);
    }
    enabled_ = want;
    return;
  }
  if (!have_cmd_ || bitten_) return;  // the watchdog runs once the host has spoken
  if (++missed_ >= cfg_.watchdog_frames) {
    bitten_ = true;
    sim_->write_safe();
    enabled_ = false;
    ++stats_.watchdog_trips;
    std::fprintf(events_,
                 "virtual-rig: watchdog bitten at tick %llu after %d missed frames (last command "
                 "at tick %llu): output safe, held %g V, drive %s\n",
                 static_cast<unsigned long long>(tick), missed_,
                 static_cast<unsigned long long>(last_cmd_tick_), sim_->held_command_V(),
                 enabled_ ? "enabled" : "disabled");
    std::fflush(events_);
  }
}

void VirtualRig::SendFrame(const SensorSample& s) {
  SampleFrame f;
  f.seq = s.seq;
  f.session = session_;
  f.t_ns = s.t_device_ns;
  f.last_command_seq = last_cmd_seq_;
  f.status = (enabled_ ? kStatusDriveEnabled : 0u) | (bitten_ ? kStatusWatchdogBitten : 0u);
  for (int i = 0; i < 4; ++i) f.raw[i] = s.raw_counts[i];
  std::array<std::uint8_t, kSampleFrameSize> buf;
  EncodeSample(f, buf);
  ::sendto(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
           reinterpret_cast<const sockaddr*>(peer_), sizeof(sockaddr_in));
  ++stats_.samples_sent;
}

void VirtualRig::SendSample(const SensorSample& s) {
  if (!have_peer_) return;
  if (cfg_.drop_every > 0 && s.seq > 0 && s.seq % cfg_.drop_every == 0) {
    ++stats_.dropped;
    return;
  }
  if (held_swap_) {  // send seq + 1, then the held seq
    SendFrame(s);
    SendFrame(swap_sample_);
    held_swap_ = false;
    ++stats_.swapped;
    return;
  }
  if (cfg_.swap_every > 0 && s.seq > 0 && s.seq % cfg_.swap_every == 0) {
    swap_sample_ = s;
    held_swap_ = true;
    return;
  }
  SendFrame(s);
}

int VirtualRig::Run(const std::atomic<bool>& stop) {
  const std::int64_t period = static_cast<std::int64_t>(std::llround(1e9 / cfg_.rate_hz));
  const double max_ticks = cfg_.duration_s * cfg_.rate_hz;
  MonotonicClock clock;
  // Wait for the host's first frame (the hello), so samples have somewhere to go.
  while (!stop.load() && !have_cmd_) {
    pollfd p{fd_, POLLIN, 0};
    ::poll(&p, 1, 50);
    bool got = false;
    std::uint32_t flags = 0;
    std::int32_t counts = 0;
    Receive(&got, &flags, &counts);
    if (got) Apply(true, flags, counts);
  }
  std::int64_t next = clock.now_ns();
  SensorSample s;
  bool hello_pending = cfg_.clock == RigClockMode::kHost;  // host clock: the hello is command 0
  while (!stop.load() && static_cast<double>(stats_.ticks) < max_ticks) {
    bool got = false;
    std::uint32_t flags = 0;
    std::int32_t counts = 0;
    if (hello_pending) {
      hello_pending = false;
    } else if (cfg_.clock == RigClockMode::kBox) {
      clock.sleep_until(next);
      const std::int64_t late = clock.now_ns() - next;
      if (late >= period) {
        stats_.skipped_slots += static_cast<std::uint64_t>(late / period);
        next += (late / period) * period;
      }
      next += period;
      Receive(&got, &flags, &counts);
    } else {
      const std::int64_t t0 = clock.now_ns();
      while (!got && !stop.load()) {
        const std::int64_t left = t0 + period - clock.now_ns();
        if (left <= 0) break;
        pollfd p{fd_, POLLIN, 0};
        timespec ts{static_cast<time_t>(left / 1000000000LL),
                    static_cast<long>(left % 1000000000LL)};
        ::ppoll(&p, 1, &ts, nullptr);
        Receive(&got, &flags, &counts);
      }
      if (!got) {  // host clock: no tick without a command, but the watchdog counts the period
        Apply(false, 0, 0);
        continue;
      }
    }
    if (stats_.ticks > 0 || cfg_.clock == RigClockMode::kBox) Apply(got, flags, counts);
    if (sim_->read(s, 0) != ReadStatus::kOk) {
      std::fprintf(events_, "virtual-rig: plant diverged at tick %llu\n",
                   static_cast<unsigned long long>(stats_.ticks));
      break;
    }
    ++stats_.ticks;
    SendSample(s);
  }
  std::fprintf(events_,
               "virtual-rig: exit ticks=%llu commands=%llu bad_frames=%llu late_commands=%llu "
               "samples_sent=%llu dropped=%llu swapped=%llu watchdog_trips=%llu "
               "skipped_slots=%llu\n",
               static_cast<unsigned long long>(stats_.ticks),
               static_cast<unsigned long long>(stats_.commands),
               static_cast<unsigned long long>(stats_.bad_frames),
               static_cast<unsigned long long>(stats_.late_commands),
               static_cast<unsigned long long>(stats_.samples_sent),
               static_cast<unsigned long long>(stats_.dropped),
               static_cast<unsigned long long>(stats_.swapped),
               static_cast<unsigned long long>(stats_.watchdog_trips),
               static_cast<unsigned long long>(stats_.skipped_slots));
  std::fflush(events_);
  return 0;
}

}  // namespace activeseat
