// The excitation strings of start_excitation (device/excitation_spec.hpp) against the analytic
// properties of each kind, and PlatformMix's switched-in motion: continuous at the switch, faded
// out after a stop, and with velocity and acceleration the derivatives of the displacement.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/config_error.hpp"
#include "device/excitation_spec.hpp"
#include "device/udp_frame.hpp"
#include "plant/sine_excitation.hpp"

namespace activeseat {
namespace {

TEST(DeviceExcitationSpec, InvalidStringsNameTheString) {
  for (const std::string bad :
       {"", "sine", "sine:2", "sine:2:1.5:3", "sine:x:1.5", "sine:2:-1", "sine:0:1", "sine:2:inf",
        "stepped_sine:4:1:1.5", "stepped_sine:1:4", "random:", "random:0", "EM0", "EM10", "em3",
        "shock:0", "shock:abc", "triangle:1", "sine:2:1.5 "}) {
    SCOPED_TRACE(bad);
    try {
      MakeExcitationFromSpec(bad, NAN);
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "excitation");
      EXPECT_NE(std::string(e.what()).find("\"" + bad + "\""), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(MakeExcitationFromSpec("sine:2:1.5", -1.0), ConfigError);
  EXPECT_THROW(MakeExcitationFromSpec("sine:2:1.5", 0.0), ConfigError);
}

// max |ẍ_b| over [t0, t1] on a fine grid.
double PeakAcceleration(const Excitation& e, double t0, double t1) {
  double peak = 0.0;
  for (double t = t0; t <= t1; t += 1e-4)
    peak = std::max(peak, std::fabs(e.Evaluate(t).acceleration_m_per_s2));
  return peak;
}

TEST(DeviceExcitationSpec, EachKindHasTheRequestedAmplitude) {
  // Sine: after the fade-in, ẍ = −A·sin(ωt) has peak A.
  const auto sine = MakeExcitationFromSpec("sine:2:1.5", 10.0);
  EXPECT_DOUBLE_EQ(sine->duration_s(), 10.0);
  EXPECT_NEAR(PeakAcceleration(*sine, 4.0, 5.0), 1.5, 1e-4);
  EXPECT_NEAR(sine->Evaluate(0.0).displacement_m, 0.0, 1e-15);  // starts at rest at 0
  EXPECT_NEAR(sine->Evaluate(10.0).displacement_m, 0.0, 1e-12);
  EXPECT_EQ(MakeExcitationFromSpec("sine:2:1.5", NAN)->duration_s(), 60.0);
  // Random: the r.m.s. of ẍ inside the record equals the request (band-limited 0.5–10 Hz; the
  // taper at the ends is left out).
  const auto rnd = MakeExcitationFromSpec("random:1.2", 60.0);
  double ss = 0.0;
  int n = 0;
  for (double t = 1.0; t < 59.0; t += 0.005, ++n)
    ss += std::pow(rnd->Evaluate(t).acceleration_m_per_s2, 2);
  EXPECT_NEAR(std::sqrt(ss / n), 1.2, 0.12);
  // Shock: the main half-sine's peak.
  const auto shock = MakeExcitationFromSpec("shock:-5", NAN);
  EXPECT_NEAR(PeakAcceleration(*shock, 0.0, shock->duration_s()), 5.0, 1e-3);
  EXPECT_NEAR(shock->Evaluate(shock->duration_s()).displacement_m, 0.0, 1e-12);
  // Stepped sine: 16 dwells from f0 to f1.
  const auto stepped = MakeExcitationFromSpec("stepped_sine:1:4:1.5", NAN);
  const auto dwells = stepped->dwells();
  ASSERT_EQ(dwells.size(), 16u);
  EXPECT_NEAR(dwells.front().frequency_hz, 1.0, 1e-12);
  EXPECT_NEAR(dwells.back().frequency_hz, 4.0, 1e-12);
  // A stepped sine caps each dwell's displacement at 10 mm, so 1 m/s² from 0.5 Hz (101 mm
  // uncapped) fits the platform's 50 mm: the peak displacement is the cap, not a/ω².
  const auto low = MakeExcitationFromSpec("stepped_sine:0.5:10:1.0", NAN);
  double x_peak = 0.0;
  for (double t = 0.0; t < low->dwells().front().end_s; t += 1e-3)
    x_peak = std::max(x_peak, std::fabs(low->Evaluate(t).displacement_m));
  EXPECT_NEAR(x_peak, 0.010, 1e-5);
  // A plain sine is not capped: the same amplitude and frequency is refused.
  EXPECT_THROW(MakeExcitationFromSpec("sine:0.5:1.0", NAN), ConfigError);
  // ISO 7096 class.
  const auto em = MakeExcitationFromSpec("EM6", 20.0);
  EXPECT_NE(em->name().find("EM6"), std::string::npos) << em->name();
  EXPECT_NEAR(em->duration_s(), 20.0, 0.01);
}

TEST(DeviceExcitationSpec, PlatformMixSwitchesInAndFadesOutSmoothly) {
  SineParams bp;  // a slow base motion
  bp.frequency_hz = 0.5;
  bp.displacement_amplitude_m = 0.001;
  bp.duration_s = 100.0;
  SineExcitation base_ref(bp);
  PlatformMix mix(std::make_unique<SineExcitation>(bp));
  SineParams ep;
  ep.frequency_hz = 3.0;
  ep.displacement_amplitude_m = 0.004;
  ep.duration_s = 50.0;
  ep.fade_in_s = 0.5;
  auto e = std::make_unique<SineExcitation>(ep);
  SineExcitation e_ref(ep);
  const double t0 = 1.0, stop = 3.1, fade = 0.5;
  mix.Start(std::move(e), "sine", t0, INFINITY, fade);
  EXPECT_EQ(mix.active_name(0.5), "sine");
  mix.Stop(stop);
  // Before t0 and after the fade: the base only; between: base + e(t − t0), then faded.
  for (double t : {0.0, 0.5, 0.999, 3.7, 10.0})
    EXPECT_DOUBLE_EQ(mix.Evaluate(t).displacement_m, base_ref.Evaluate(t).displacement_m) << t;
  for (double t : {1.2, 2.0, 3.0})
    EXPECT_NEAR(mix.Evaluate(t).displacement_m,
                base_ref.Evaluate(t).displacement_m + e_ref.Evaluate(t - t0).displacement_m, 1e-15)
        << t;
  EXPECT_EQ(mix.active_name(3.5), "sine");
  EXPECT_EQ(mix.active_name(3.61), "");
  // x continuous across the stop's fade, and ẋ, ẍ are the derivatives of x (central differences).
  const double h = 1e-5;
  for (double t = 0.9; t < 3.8; t += 0.0137) {
    const PlatformMotion m = mix.Evaluate(t);
    const PlatformMotion p = mix.Evaluate(t + h), q = mix.Evaluate(t - h);
    EXPECT_NEAR(m.velocity_m_per_s, (p.displacement_m - q.displacement_m) / (2 * h), 1e-6) << t;
    EXPECT_NEAR(m.acceleration_m_per_s2, (p.velocity_m_per_s - q.velocity_m_per_s) / (2 * h), 1e-4)
        << t;
  }
  // A new start replaces it (the daemon allows it only once the old one has ended).
  mix.Start(std::make_unique<SineExcitation>(ep), "second", 20.0, 2.0, fade);
  EXPECT_EQ(mix.active_name(21.0), "second");
  EXPECT_EQ(mix.active_name(22.6), "");
  EXPECT_NE(mix.name().find("second"), std::string::npos);
}

TEST(DeviceExcitationSpec, ExcitationFramesRoundTripAndRejectCorruption) {
  ExcitationFrame f;
  f.seq = 7;
  f.flags = kExcitationStart;
  f.t_ns = -123456789012345LL;
  f.duration_ns = 2500000000LL;
  const std::string spec(kExcitationSpecBytes - 1, 'x');  // the longest that fits
  for (std::size_t i = 0; i < spec.size(); ++i) f.spec[i] = spec[i];
  std::array<std::uint8_t, kExcitationFrameSize> buf;
  EncodeExcitation(f, buf);
  // Layout of udp_frame.hpp: magic "ASRG", version 1, type 3, little-endian fields, CRC-32 last.
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(buf.data()), 4), "ASRG");
  EXPECT_EQ(buf[4], 1);
  EXPECT_EQ(buf[6], 3);
  EXPECT_EQ(buf[24], 0x00);  // 2.5e9 = 0x9502F900
  EXPECT_EQ(buf[25], 0xF9);
  EXPECT_EQ(buf[26], 0x02);
  EXPECT_EQ(buf[27], 0x95);
  EXPECT_EQ(buf[32], 'x');
  EXPECT_EQ(buf[32 + kExcitationSpecBytes - 1], 0);
  ExcitationFrame g;
  ASSERT_EQ(DecodeExcitation(buf.data(), buf.size(), &g), FrameStatus::kOk);
  EXPECT_EQ(g.seq, 7u);
  EXPECT_EQ(g.flags, static_cast<std::uint32_t>(kExcitationStart));
  EXPECT_EQ(g.t_ns, f.t_ns);
  EXPECT_EQ(g.duration_ns, f.duration_ns);
  EXPECT_EQ(std::string(g.spec.data()), spec);
  buf[40] ^= 1;
  EXPECT_EQ(DecodeExcitation(buf.data(), buf.size(), &g), FrameStatus::kBadCrc);
  EXPECT_EQ(DecodeExcitation(buf.data(), buf.size() - 1, &g), FrameStatus::kWrongSize);
  ExcitationReplyFrame r;
  r.seq = 3;
  r.echo_seq = 7;
  r.status = 2;
  std::array<std::uint8_t, kExcitationReplySize> rb;
  EncodeExcitationReply(r, rb);
  ExcitationReplyFrame q;
  ASSERT_EQ(DecodeExcitationReply(rb.data(), rb.size(), &q), FrameStatus::kOk);
  EXPECT_EQ(q.echo_seq, 7u);
  EXPECT_EQ(q.status, 2);
  // A reply is not a command frame (same size: the type tells them apart).
  CommandFrame cmd;
  EXPECT_EQ(DecodeCommand(rb.data(), rb.size(), &cmd), FrameStatus::kBadType);
  EXPECT_EQ(Crc32(rb.data(), 32),
            static_cast<std::uint32_t>(rb[32] | rb[33] << 8 | rb[34] << 16 |
                                       static_cast<std::uint32_t>(rb[35]) << 24));
}

}  // namespace
}  // namespace activeseat
