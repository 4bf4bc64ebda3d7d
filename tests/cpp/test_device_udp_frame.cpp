// The UDP frame protocol: CRC-32 against published check values, encode/decode against frames
// written byte by byte from the documented layout, and corrupted frames rejected.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "device/udp_frame.hpp"

namespace activeseat {
namespace {

std::uint32_t Crc(const std::string& s) {
  return Crc32(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

TEST(DeviceUdpFrame, Crc32MatchesPublishedCheckValues) {
  // CRC-32/ISO-HDLC (zlib, Ethernet) catalogue check value and common test vectors.
  EXPECT_EQ(Crc("123456789"), 0xCBF43926u);
  EXPECT_EQ(Crc(""), 0x00000000u);
  EXPECT_EQ(Crc("a"), 0xE8B7BE43u);
  EXPECT_EQ(Crc("abc"), 0x352441C2u);
  EXPECT_EQ(Crc("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
}

void AppendCrc(std::vector<std::uint8_t>& f) {
  const std::uint32_t c = Crc32(f.data(), f.size());
  for (int i = 0; i < 4; ++i) f.push_back(static_cast<std::uint8_t>(c >> (8 * i)));
}

// A command frame written byte by byte from the layout in udp_frame.hpp.
std::vector<std::uint8_t> HandMadeCommand() {
  std::vector<std::uint8_t> f = {
      'A',  'S',  'R',  'G',                           // magic
      0x01, 0x00,                                      // version 1
      0x01, 0x00,                                      // type 1 = command
      0x04, 0x03, 0x02, 0x01,                          // seq 0x01020304
      0x03, 0x00, 0x00, 0x00,                          // flags: enable | reset_watchdog
      0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11,  // t_ns 0x1122334455667788
      0x0D, 0x0C, 0x0B, 0x0A,                          // echo_sample_seq 0x0A0B0C0D
      0xFE, 0xFF, 0xFF, 0xFF,                          // dac_counts -2
  };
  AppendCrc(f);
  return f;
}

std::vector<std::uint8_t> HandMadeSample() {
  std::vector<std::uint8_t> f = {
      'A',  'S',  'R',  'G',  0x01, 0x00, 0x02, 0x00,  // magic, version 1, type 2 = sample
      0xFF, 0xFF, 0xFF, 0xFF,                          // seq 0xFFFFFFFF
      0x00, 0x00, 0x00, 0x00,                          // flags
      0x00, 0xCA, 0x9A, 0x3B, 0x00, 0x00, 0x00, 0x00,  // t_ns 1e9 = 0x3B9ACA00
      0x07, 0x00, 0x00, 0x00,                          // last_command_seq 7
      0x00, 0x0A, 0x00, 0x00,                          // status 0x0A00: watchdog | drive enabled
      0x00, 0x80, 0x00, 0x00,                          // raw[0] 32768
      0x00, 0x80, 0xFF, 0xFF,                          // raw[1] -32768
      0x01, 0x00, 0x00, 0x00,                          // raw[2] 1
      0xFF, 0xFF, 0xFF, 0x7F,                          // raw[3] INT32_MAX
  };
  AppendCrc(f);
  return f;
}

TEST(DeviceUdpFrame, CommandMatchesTheDocumentedLayout) {
  const std::vector<std::uint8_t> hand = HandMadeCommand();
  ASSERT_EQ(hand.size(), kCommandFrameSize);
  CommandFrame f;
  ASSERT_EQ(DecodeCommand(hand.data(), hand.size(), &f), FrameStatus::kOk);
  EXPECT_EQ(f.seq, 0x01020304u);
  EXPECT_EQ(f.flags, kCommandDriveEnable | kCommandResetWatchdog);
  EXPECT_EQ(f.t_ns, 0x1122334455667788LL);
  EXPECT_EQ(f.echo_sample_seq, 0x0A0B0C0Du);
  EXPECT_EQ(f.dac_counts, -2);
  std::array<std::uint8_t, kCommandFrameSize> enc;
  EncodeCommand(f, enc);
  EXPECT_EQ(std::vector<std::uint8_t>(enc.begin(), enc.end()), hand);
}

TEST(DeviceUdpFrame, SampleMatchesTheDocumentedLayout) {
  const std::vector<std::uint8_t> hand = HandMadeSample();
  ASSERT_EQ(hand.size(), kSampleFrameSize);
  SampleFrame f;
  ASSERT_EQ(DecodeSample(hand.data(), hand.size(), &f), FrameStatus::kOk);
  EXPECT_EQ(f.seq, 0xFFFFFFFFu);
  EXPECT_EQ(f.t_ns, 1000000000LL);
  EXPECT_EQ(f.last_command_seq, 7u);
  EXPECT_EQ(f.status, 0x0A00u);
  EXPECT_EQ(f.raw[0], 32768);
  EXPECT_EQ(f.raw[1], -32768);
  EXPECT_EQ(f.raw[2], 1);
  EXPECT_EQ(f.raw[3], 2147483647);
  std::array<std::uint8_t, kSampleFrameSize> enc;
  EncodeSample(f, enc);
  EXPECT_EQ(std::vector<std::uint8_t>(enc.begin(), enc.end()), hand);
}

TEST(DeviceUdpFrame, EverySingleBitErrorIsDetected) {
  for (const std::vector<std::uint8_t>& good : {HandMadeCommand(), HandMadeSample()}) {
    for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
      std::vector<std::uint8_t> bad = good;
      bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      CommandFrame c;
      SampleFrame s;
      const FrameStatus st = good.size() == kCommandFrameSize
                                 ? DecodeCommand(bad.data(), bad.size(), &c)
                                 : DecodeSample(bad.data(), bad.size(), &s);
      ASSERT_EQ(st, FrameStatus::kBadCrc) << "bit " << bit;
    }
  }
}

TEST(DeviceUdpFrame, WrongSizeMagicVersionAndTypeAreRejected) {
  std::vector<std::uint8_t> f = HandMadeCommand();
  CommandFrame c;
  SampleFrame s;
  EXPECT_EQ(DecodeCommand(f.data(), f.size() - 1, &c), FrameStatus::kWrongSize);
  std::vector<std::uint8_t> longer = f;
  longer.push_back(0);
  EXPECT_EQ(DecodeCommand(longer.data(), longer.size(), &c), FrameStatus::kWrongSize);
  EXPECT_EQ(DecodeSample(f.data(), f.size(), &s), FrameStatus::kWrongSize);  // other direction
  auto resealed = [](std::vector<std::uint8_t> v, std::size_t at, std::uint8_t value) {
    v[at] = value;
    v.resize(v.size() - 4);
    AppendCrc(v);  // a consistent CRC: the header checks must catch it
    return v;
  };
  std::vector<std::uint8_t> m = resealed(f, 0, 'X');
  EXPECT_EQ(DecodeCommand(m.data(), m.size(), &c), FrameStatus::kBadMagic);
  std::vector<std::uint8_t> v = resealed(f, 4, 2);
  EXPECT_EQ(DecodeCommand(v.data(), v.size(), &c), FrameStatus::kBadVersion);
  std::vector<std::uint8_t> t = resealed(f, 6, 2);  // a "sample" of command size
  EXPECT_EQ(DecodeCommand(t.data(), t.size(), &c), FrameStatus::kBadType);
  EXPECT_STREQ(FrameStatusName(FrameStatus::kBadCrc), "bad_crc");
}

}  // namespace
}  // namespace activeseat
