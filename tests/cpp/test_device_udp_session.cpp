// Box sessions and sequence jumps on the udp backend (issue 18 item 11), against a fake box: a
// UDP socket on 127.0.0.1 of this test that sends hand-made sample frames. A forged frame far
// ahead in the sequence is dropped (the real frames go on being delivered, not late) and faults
// the supervisor with its own bit until reset; a restarted box (new session, numbers from 0) is
// resynchronised, its samples delivered with the loop's numbers continuing, and the fault
// cleared by the operator's reset. Nothing is timed: each read waits for a frame already sent.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>

#include "common/config_error.hpp"
#include "device/rt_loop.hpp"
#include "device/supervisor.hpp"
#include "device/udp_backend.hpp"
#include "device/udp_frame.hpp"

namespace activeseat {
namespace {

// The box side: bound to an ephemeral port, learns the host from its hello.
class FakeBox {
 public:
  FakeBox() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~FakeBox() { ::close(fd_); }
  int port() const { return port_; }
  // Waits (10 s at most) for the host's hello and remembers its address.
  bool AwaitHello() {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 10000) != 1) return false;
    std::uint8_t buf[256];
    socklen_t len = sizeof host_;
    return ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&host_), &len) > 0;
  }
  void Send(std::uint32_t session, std::uint32_t seq) {
    SampleFrame f;
    f.seq = seq;
    f.session = session;
    f.t_ns = static_cast<std::int64_t>(seq) * 2000000;
    f.status = kStatusDriveEnabled;
    std::array<std::uint8_t, kSampleFrameSize> buf;
    EncodeSample(f, buf);
    ::sendto(fd_, buf.data(), buf.size(), 0, reinterpret_cast<const sockaddr*>(&host_),
             sizeof host_);
  }

 private:
  int fd_ = -1;
  int port_ = 0;
  sockaddr_in host_{};
};

constexpr std::int64_t kWait = 10'000'000'000;  // 10 s: only stops a hung test

struct Link {
  FakeBox box;
  UdpBackend udp;
  explicit Link(std::int64_t window = 1000) : udp(Config(box.port(), window)) {
    EXPECT_TRUE(udp.Configure().ok());
    EXPECT_TRUE(udp.Activate().ok());
    EXPECT_TRUE(box.AwaitHello());
  }
  static UdpBackendConfig Config(int port, std::int64_t window) {
    UdpBackendConfig c;
    c.box_port = port;
    c.seq_window = window;
    return c;
  }
  // Sends the frames, then one read; returns the delivered sample (seq, status) or fails.
  SensorSample Deliver(std::initializer_list<std::pair<std::uint32_t, std::uint32_t>> frames) {
    for (auto [session, seq] : frames) box.Send(session, seq);
    SensorSample s;
    EXPECT_EQ(udp.read(s, kWait), ReadStatus::kOk);
    return s;
  }
};

TEST(DeviceUdpSession, AForgedFrameFarAheadIsDroppedAndFaultsUntilReset) {
  Link l;
  constexpr std::uint32_t kS = 0xA5A5A5A5u;
  for (std::uint32_t k = 0; k < 5; ++k) {
    const SensorSample s = l.Deliver({{kS, k}});
    EXPECT_EQ(s.seq, k);
    EXPECT_EQ(s.status & kStatusLinkFault, 0u);
  }
  EXPECT_EQ(l.udp.session(), kS);
  // seq + 100000 (the attack of the issue), then the real stream goes on.
  const SensorSample s5 = l.Deliver({{kS, 4 + 100000}, {kS, 5}});
  EXPECT_EQ(s5.seq, 5u);  // the real frame, not the forged one and not "late"
  EXPECT_NE(s5.status & kStatusLinkFault, 0u);
  EXPECT_EQ(l.udp.stats().seq_jumps, 1u);
  EXPECT_EQ(l.udp.stats().late, 0u);
  for (std::uint32_t k = 6; k < 50; ++k) {
    const SensorSample s = l.Deliver({{kS, k}});
    EXPECT_EQ(s.seq, k);
    EXPECT_NE(s.status & kStatusLinkFault, 0u);  // latched until the reset
  }
  EXPECT_TRUE(l.udp.ResetFault());
  const SensorSample s50 = l.Deliver({{kS, 50}});
  EXPECT_EQ(s50.seq, 50u);
  EXPECT_EQ(s50.status & kStatusLinkFault, 0u);
  EXPECT_EQ(s50.status & kStatusDriveEnabled, kStatusDriveEnabled);  // box bits kept
  EXPECT_FALSE(l.udp.ResetFault());
  EXPECT_EQ(l.udp.stats().late, 0u);
  EXPECT_EQ(l.udp.stats().resyncs, 0u);
  // A forged frame of another session is dropped the same way.
  const SensorSample s51 = l.Deliver({{0x1234u, 7}, {kS, 51}});
  EXPECT_EQ(s51.seq, 51u);
  EXPECT_NE(s51.status & kStatusLinkFault, 0u);
  EXPECT_EQ(l.udp.session(), kS);
  EXPECT_EQ(l.udp.stats().foreign_session, 1u);
  const UdpBackendStats pub = l.udp.published_stats();
  EXPECT_EQ(pub.seq_jumps, 1u);
  EXPECT_EQ(pub.foreign_session, 1u);
  EXPECT_EQ(pub.delivered, l.udp.stats().delivered);
}

TEST(DeviceUdpSession, ARestartedBoxIsResynchronisedWithTheLoopsNumbersContinuing) {
  Link l;
  for (std::uint32_t k = 0; k < 300; ++k) EXPECT_EQ(l.Deliver({{111u, 1000 + k}}).seq, 1000 + k);
  // The box restarts: a new session from 0. Its first frame is held back, the second confirms.
  l.box.Send(222u, 0);
  SensorSample s;
  EXPECT_EQ(l.udp.read(s, 0), ReadStatus::kNoNewSample);
  s = l.Deliver({{222u, 1}});
  EXPECT_EQ(s.seq, 1300u);  // the loop's numbers continue: no gap, nothing late
  EXPECT_NE(s.status & kStatusLinkFault, 0u);
  EXPECT_EQ(l.udp.session(), 222u);
  EXPECT_EQ(l.udp.stats().resyncs, 1u);
  for (std::uint32_t k = 2; k < 20; ++k) EXPECT_EQ(l.Deliver({{222u, k}}).seq, 1299u + k);
  EXPECT_EQ(l.udp.stats().late, 0u);
  // Frames of the old session (a stray, reordered one) are dropped.
  EXPECT_EQ(l.Deliver({{111u, 1300}, {222u, 20}}).seq, 1319u);
  l.udp.ResetFault();
  EXPECT_EQ(l.Deliver({{222u, 21}}).status & kStatusLinkFault, 0u);
}

TEST(DeviceUdpSession, ABoxWithoutSessionsThatRestartsIsAJumpBackwards) {
  Link l(/*window=*/100);
  for (std::uint32_t k = 0; k < 500; ++k) EXPECT_EQ(l.Deliver({{0u, k}}).seq, k);
  const SensorSample s = l.Deliver({{0u, 0}, {0u, 1}});  // restarted at 0
  EXPECT_EQ(s.seq, 500u);
  EXPECT_NE(s.status & kStatusLinkFault, 0u);
  EXPECT_EQ(l.udp.stats().seq_jumps, 2u);
  EXPECT_EQ(l.udp.stats().resyncs, 1u);
  EXPECT_EQ(l.udp.stats().late, 0u);
  // Within the window, older frames are late as before.
  EXPECT_EQ(l.Deliver({{0u, 2}}).seq, 501u);
  EXPECT_EQ(l.Deliver({{0u, 1}, {0u, 3}}).seq, 502u);
  EXPECT_EQ(l.udp.stats().late, 1u);
}

TEST(DeviceUdpSession, TheSupervisorFaultsWithTheLinkBitAndTheResetClearsIt) {
  SupervisorConfig sc;
  Supervisor sup(sc);
  SensorSample s;
  s.status = kStatusAllChannelsValid;
  SupervisorInput in;
  in.sample = &s;
  in.read_status = ReadStatus::kOk;
  for (std::uint32_t k = 0; k < 3; ++k) {
    s.seq = k;
    EXPECT_EQ(sup.Step(in).faults, 0u);
  }
  s.seq = 3;
  s.status |= kStatusLinkFault;
  const SupervisorOutput o = sup.Step(in);
  EXPECT_EQ(o.state, SupervisorState::kFault);
  EXPECT_EQ(o.latched_faults, static_cast<std::uint32_t>(kFaultLink));
  EXPECT_FALSE(o.drive_enable);
  s.seq = 4;
  in.request = SupervisorRequest::kReset;
  EXPECT_TRUE(sup.Step(in).request_refused);  // persists while the link bit is set
  s.seq = 5;
  s.status &= ~static_cast<std::uint32_t>(kStatusLinkFault);
  const SupervisorOutput r = sup.Step(in);
  EXPECT_FALSE(r.request_refused);
  EXPECT_EQ(r.state, SupervisorState::kIdle);
}

TEST(DeviceUdpSession, TheSequenceWindowIsValidated) {
  UdpBackendConfig c;
  c.box_port = 40000;
  c.seq_window = 0;
  EXPECT_THROW(Validate(c), ConfigError);
  c.seq_window = (1LL << 30) + 1;
  EXPECT_THROW(Validate(c), ConfigError);
}

}  // namespace
}  // namespace activeseat
