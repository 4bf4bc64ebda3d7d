#include "device/udp_backend.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "common/config_error.hpp"

namespace activeseat {

namespace {

std::int64_t MonotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool ParseIpv4(const std::string& s, in_addr* out) {
  return inet_pton(AF_INET, s.c_str(), out) == 1;
}

}  // namespace

void Validate(const UdpBackendConfig& c) {
  in_addr a{};
  if (!ParseIpv4(c.box_address, &a))
    throw ConfigError("box_address", "= \"" + c.box_address + "\" (not an IPv4 address)");
  if (c.box_port < 1 || c.box_port > 65535)
    throw ConfigError("box_port", "= " + std::to_string(c.box_port) + " (must be in [1, 65535])");
  if (!ParseIpv4(c.local_address, &a))
    throw ConfigError("local_address", "= \"" + c.local_address + "\" (not an IPv4 address)");
  if (c.local_port < 0 || c.local_port > 65535)
    throw ConfigError("local_port",
                      "= " + std::to_string(c.local_port) + " (must be in [0, 65535])");
  if (c.seq_window < 1 || c.seq_window > (1LL << 30))
    throw ConfigError("seq_window",
                      "= " + std::to_string(c.seq_window) + " (must be in [1, 2^30] frames)");
}

UdpBackend::UdpBackend(const UdpBackendConfig& config) : cfg_(config) { Validate(cfg_); }

UdpBackend::~UdpBackend() {
  if (fd_ >= 0) {
    if (state() != LifecycleState::kFinalized) Send(kCommandResetWatchdog, cfg_.safe_dac_counts, 0);
    ::close(fd_);
  }
}

BackendResult UdpBackend::OnConfigure() {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return {BackendStatus::kError, std::string("udp: socket: ") + std::strerror(errno)};
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(static_cast<std::uint16_t>(cfg_.local_port));
  ParseIpv4(cfg_.local_address, &local.sin_addr);
  sockaddr_in box{};
  box.sin_family = AF_INET;
  box.sin_port = htons(static_cast<std::uint16_t>(cfg_.box_port));
  ParseIpv4(cfg_.box_address, &box.sin_addr);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
      ::connect(fd_, reinterpret_cast<sockaddr*>(&box), sizeof box) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return {BackendStatus::kError, "udp: bind/connect: " + err};
  }
  socklen_t len = sizeof local;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
  bound_port_ = ntohs(local.sin_port);
  // The hello: a safe command, so the box learns where to send its samples.
  if (Send(kCommandResetWatchdog, cfg_.safe_dac_counts, 0) != WriteStatus::kOk) {
    ::close(fd_);
    fd_ = -1;
    return {BackendStatus::kError, std::string("udp: send: ") + std::strerror(errno)};
  }
  return {BackendStatus::kOk, "udp: " + cfg_.box_address + ":" + std::to_string(cfg_.box_port) +
                                  " from port " + std::to_string(bound_port_)};
}

BackendResult UdpBackend::OnActivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult UdpBackend::OnDeactivate() { return {BackendStatus::kOk, "ok"}; }
BackendResult UdpBackend::OnShutdown() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return {BackendStatus::kOk, "ok"};
}

WriteStatus UdpBackend::Send(std::uint32_t flags, std::int32_t counts,
                             std::uint32_t echo) noexcept {
  CommandFrame f;
  f.seq = cmd_seq_++;
  f.flags = flags;
  f.t_ns = MonotonicNs();
  f.echo_sample_seq = echo;
  f.dac_counts = counts;
  std::array<std::uint8_t, kCommandFrameSize> buf;
  EncodeCommand(f, buf);
  ssize_t n = ::send(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  // A pending ICMP "port unreachable" from an earlier datagram is reported (and cleared) by
  // this call without sending; it says nothing about this frame, so send it once more.
  if (n < 0 && errno == ECONNREFUSED)
    n = ::send(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n != static_cast<ssize_t>(buf.size())) {
    ++stats_.send_errors;
    return WriteStatus::kError;
  }
  ++stats_.commands_sent;
  return WriteStatus::kOk;
}

WriteStatus UdpBackend::write(const Command& c) noexcept {
  if (!active()) return WriteStatus::kNotActive;
  return Send(c.drive_enable ? kCommandDriveEnable : 0u,
              c.drive_enable ? c.dac_counts : cfg_.safe_dac_counts,
              c.echo_sample_seq - seq_offset_);  // the box's own number
}

WriteStatus UdpBackend::write_safe() noexcept {
  if (!configured() || fd_ < 0) return WriteStatus::kNotReady;
  return Send(kCommandResetWatchdog, cfg_.safe_dac_counts, last_delivered_);
}

bool UdpBackend::Drain(SampleFrame* newest, bool* have) noexcept {
  std::uint8_t buf[256];
  for (;;) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
      if (errno == ECONNREFUSED) {  // ICMP port unreachable: the box is not (yet) there
        ++stats_.receive_errors;
        continue;
      }
      ++stats_.receive_errors;
      return false;
    }
    if (static_cast<std::size_t>(n) == kExcitationReplySize) {
      ExcitationReplyFrame r;
      if (DecodeExcitationReply(buf, kExcitationReplySize, &r) == FrameStatus::kOk) {
        exc_reply_.store(
            (static_cast<std::uint64_t>(r.echo_seq) << 32) | static_cast<std::uint32_t>(r.status),
            std::memory_order_release);
        continue;
      }
    }
    SampleFrame f;
    if (DecodeSample(buf, static_cast<std::size_t>(n), &f) != FrameStatus::kOk) {
      ++stats_.bad_frames;
      continue;
    }
    ++stats_.frames_received;
    const std::int64_t window = cfg_.seq_window;
    // Within the window after the candidate (the last frame that jumped): a confirmed jump.
    const bool follows_candidate = have_candidate_ && f.session == candidate_session_ &&
                                   static_cast<std::int32_t>(f.seq - candidate_seq_) > 0 &&
                                   static_cast<std::int32_t>(f.seq - candidate_seq_) <= window;
    if (!have_session_) {
      have_session_ = true;
      session_ = f.session;
    }
    // A frame of another session, or one more than the window away from the last delivered one:
    // counted, a link fault, and the stream switches to it only once a second frame follows it.
    const bool foreign = f.session != session_;
    const std::int32_t d =
        have_delivered_ ? static_cast<std::int32_t>(f.seq - last_delivered_) : std::int32_t{1};
    const bool jump = !foreign && (d > window || d < -window);
    bool resync = false;
    if (foreign || jump) {
      ++(foreign ? stats_.foreign_session : stats_.seq_jumps);
      link_fault_ = true;
      if (!follows_candidate) {
        have_candidate_ = true;
        candidate_session_ = f.session;
        candidate_seq_ = f.seq;
        continue;
      }
      resync = true;
    } else if (d <= 0) {
      ++stats_.late;
      continue;
    }
    if (resync) {
      ++stats_.resyncs;
      session_ = f.session;
      have_delivered_ = false;
      have_candidate_ = false;
      if (*have) ++stats_.superseded;  // a frame of the old stream in this drain
      *have = false;
      resync_pending_ = true;
    }
    if (*have) {
      ++stats_.superseded;  // one of the two is dropped
      if (static_cast<std::int32_t>(f.seq - newest->seq) <= 0) continue;
    }
    *newest = f;
    *have = true;
  }
}

std::uint32_t UdpBackend::SendExcitation(bool start, const std::string& spec, double duration_s) {
  if (fd_ < 0 || spec.size() + 1 > kExcitationSpecBytes) return 0;
  ExcitationFrame f;
  f.seq = exc_seq_.fetch_add(1) + 1;
  f.flags = start ? kExcitationStart : kExcitationStop;
  f.t_ns = MonotonicNs();
  f.duration_ns = duration_s > 0.0 ? static_cast<std::int64_t>(duration_s * 1e9) : 0;
  for (std::size_t i = 0; i < spec.size(); ++i) f.spec[i] = spec[i];
  std::array<std::uint8_t, kExcitationFrameSize> buf;
  EncodeExcitation(f, buf);
  ssize_t n = ::send(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n < 0 && errno == ECONNREFUSED)
    n = ::send(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  return n == static_cast<ssize_t>(buf.size()) ? f.seq : 0;
}

void UdpBackend::Publish() noexcept {
  const std::uint64_t v[kPublished] = {
      stats_.frames_received, stats_.delivered,   stats_.bad_frames,      stats_.late,
      stats_.superseded,      stats_.seq_jumps,   stats_.foreign_session, stats_.resyncs,
      stats_.commands_sent,   stats_.send_errors, stats_.receive_errors};
  for (int i = 0; i < kPublished; ++i) pub_[i].store(v[i], std::memory_order_relaxed);
}

UdpBackendStats UdpBackend::published_stats() const noexcept {
  std::uint64_t v[kPublished];
  for (int i = 0; i < kPublished; ++i) v[i] = pub_[i].load(std::memory_order_relaxed);
  UdpBackendStats s;
  s.frames_received = v[0];
  s.delivered = v[1];
  s.bad_frames = v[2];
  s.late = v[3];
  s.superseded = v[4];
  s.seq_jumps = v[5];
  s.foreign_session = v[6];
  s.resyncs = v[7];
  s.commands_sent = v[8];
  s.send_errors = v[9];
  s.receive_errors = v[10];
  return s;
}

bool UdpBackend::ResetFault() noexcept {
  const bool had = link_fault_;
  link_fault_ = false;
  have_candidate_ = false;
  return had;
}

bool UdpBackend::excitation_reply(std::uint32_t* echo_seq, std::int32_t* status) const noexcept {
  const std::uint64_t v = exc_reply_.load(std::memory_order_acquire);
  if (v == 0) return false;
  *echo_seq = static_cast<std::uint32_t>(v >> 32);
  *status = static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
  return true;
}

ReadStatus UdpBackend::read(SensorSample& s, std::int64_t timeout_ns) noexcept {
  if (!configured() || fd_ < 0) return ReadStatus::kNotReady;
  const std::int64_t deadline = MonotonicNs() + (timeout_ns > 0 ? timeout_ns : 0);
  SampleFrame f;
  bool have = false;
  for (;;) {
    if (!Drain(&f, &have)) {
      Publish();
      return ReadStatus::kError;
    }
    if (have) break;
    const std::int64_t left = deadline - MonotonicNs();
    if (left <= 0) {
      Publish();
      return ReadStatus::kNoNewSample;
    }
    pollfd p{fd_, POLLIN, 0};
    timespec ts{static_cast<time_t>(left / 1000000000LL), static_cast<long>(left % 1000000000LL)};
    if (::ppoll(&p, 1, &ts, nullptr) < 0 && errno != EINTR) return ReadStatus::kError;
  }
  if (resync_pending_) {  // the loop's numbers continue from the last delivered one
    resync_pending_ = false;
    seq_offset_ = last_out_ + 1 - f.seq;
  }
  have_delivered_ = true;
  last_delivered_ = f.seq;
  last_out_ = f.seq + seq_offset_;
  ++stats_.delivered;
  Publish();
  s.seq = last_out_;
  s.t_device_ns = f.t_ns;
  s.t_host_ns = MonotonicNs();
  s.last_command_seq = f.last_command_seq;
  s.status = f.status & ~static_cast<std::uint32_t>(kStatusHostBits);
  if (link_fault_) s.status |= kStatusLinkFault;
  for (int i = 0; i < kNumSensorChannels; ++i) s.raw_counts[i] = f.raw[i];
  return ReadStatus::kOk;
}

}  // namespace activeseat
