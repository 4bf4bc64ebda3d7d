#include "device/udp_frame.hpp"

namespace activeseat {

namespace {

struct CrcTable {
  std::uint32_t t[256];
  constexpr CrcTable() : t() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
  }
};
constexpr CrcTable kCrc;

void Put16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void Put32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void Put64(std::uint8_t* p, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t Get16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t Get32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t Get64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

void PutHeader(std::uint8_t* p, FrameType type, std::uint32_t seq, std::uint32_t flags,
               std::int64_t t_ns) noexcept {
  Put32(p, kFrameMagic);
  Put16(p + 4, kFrameVersion);
  Put16(p + 6, static_cast<std::uint16_t>(type));
  Put32(p + 8, seq);
  Put32(p + 12, flags);
  Put64(p + 16, static_cast<std::uint64_t>(t_ns));
}

FrameStatus CheckHeader(const std::uint8_t* p, std::size_t n, std::size_t size,
                        FrameType type) noexcept {
  if (n != size) return FrameStatus::kWrongSize;
  if (Crc32(p, size - 4) != Get32(p + size - 4)) return FrameStatus::kBadCrc;
  if (Get32(p) != kFrameMagic) return FrameStatus::kBadMagic;
  if (Get16(p + 4) != kFrameVersion) return FrameStatus::kBadVersion;
  if (Get16(p + 6) != static_cast<std::uint16_t>(type)) return FrameStatus::kBadType;
  return FrameStatus::kOk;
}

// CheckHeader, then the common header fields into `out` (every frame struct has seq, flags and
// t_ns); the twin of PutHeader.
template <class Frame>
FrameStatus DecodeHeader(const std::uint8_t* p, std::size_t n, std::size_t size, FrameType type,
                         Frame* out) noexcept {
  const FrameStatus s = CheckHeader(p, n, size, type);
  if (s != FrameStatus::kOk) return s;
  out->seq = Get32(p + 8);
  out->flags = Get32(p + 12);
  out->t_ns = static_cast<std::int64_t>(Get64(p + 16));
  return s;
}

}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) noexcept {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = kCrc.t[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void EncodeCommand(const CommandFrame& f,
                   std::array<std::uint8_t, kCommandFrameSize>& out) noexcept {
  std::uint8_t* p = out.data();
  PutHeader(p, FrameType::kCommand, f.seq, f.flags, f.t_ns);
  Put32(p + 24, f.echo_sample_seq);
  Put32(p + 28, static_cast<std::uint32_t>(f.dac_counts));
  Put32(p + 32, Crc32(p, 32));
}

void EncodeSample(const SampleFrame& f, std::array<std::uint8_t, kSampleFrameSize>& out) noexcept {
  std::uint8_t* p = out.data();
  PutHeader(p, FrameType::kSample, f.seq, f.session, f.t_ns);
  Put32(p + 24, f.last_command_seq);
  Put32(p + 28, f.status);
  for (int i = 0; i < 4; ++i) Put32(p + 32 + 4 * i, static_cast<std::uint32_t>(f.raw[i]));
  Put32(p + 48, Crc32(p, 48));
}

FrameStatus DecodeCommand(const std::uint8_t* p, std::size_t n, CommandFrame* out) noexcept {
  const FrameStatus s = DecodeHeader(p, n, kCommandFrameSize, FrameType::kCommand, out);
  if (s != FrameStatus::kOk) return s;
  out->echo_sample_seq = Get32(p + 24);
  out->dac_counts = static_cast<std::int32_t>(Get32(p + 28));
  return s;
}

FrameStatus DecodeSample(const std::uint8_t* p, std::size_t n, SampleFrame* out) noexcept {
  const FrameStatus s = CheckHeader(p, n, kSampleFrameSize, FrameType::kSample);
  if (s != FrameStatus::kOk) return s;
  out->seq = Get32(p + 8);
  out->session = Get32(p + 12);
  out->t_ns = static_cast<std::int64_t>(Get64(p + 16));
  out->last_command_seq = Get32(p + 24);
  out->status = Get32(p + 28);
  for (int i = 0; i < 4; ++i) out->raw[i] = static_cast<std::int32_t>(Get32(p + 32 + 4 * i));
  return s;
}

void EncodeExcitation(const ExcitationFrame& f,
                      std::array<std::uint8_t, kExcitationFrameSize>& out) noexcept {
  std::uint8_t* p = out.data();
  PutHeader(p, FrameType::kExcitation, f.seq, f.flags, f.t_ns);
  Put64(p + 24, static_cast<std::uint64_t>(f.duration_ns));
  for (std::size_t i = 0; i < kExcitationSpecBytes; ++i)
    p[32 + i] = i + 1 < kExcitationSpecBytes ? static_cast<std::uint8_t>(f.spec[i]) : 0;
  Put32(p + 104, Crc32(p, 104));
}

void EncodeExcitationReply(const ExcitationReplyFrame& f,
                           std::array<std::uint8_t, kExcitationReplySize>& out) noexcept {
  std::uint8_t* p = out.data();
  PutHeader(p, FrameType::kExcitationReply, f.seq, f.flags, f.t_ns);
  Put32(p + 24, f.echo_seq);
  Put32(p + 28, static_cast<std::uint32_t>(f.status));
  Put32(p + 32, Crc32(p, 32));
}

FrameStatus DecodeExcitation(const std::uint8_t* p, std::size_t n, ExcitationFrame* out) noexcept {
  const FrameStatus s = DecodeHeader(p, n, kExcitationFrameSize, FrameType::kExcitation, out);
  if (s != FrameStatus::kOk) return s;
  out->duration_ns = static_cast<std::int64_t>(Get64(p + 24));
  for (std::size_t i = 0; i < kExcitationSpecBytes; ++i)
    out->spec[i] = static_cast<char>(p[32 + i]);
  out->spec[kExcitationSpecBytes - 1] = '\0';
  return s;
}

FrameStatus DecodeExcitationReply(const std::uint8_t* p, std::size_t n,
                                  ExcitationReplyFrame* out) noexcept {
  const FrameStatus s = DecodeHeader(p, n, kExcitationReplySize, FrameType::kExcitationReply, out);
  if (s != FrameStatus::kOk) return s;
  out->echo_seq = Get32(p + 24);
  out->status = static_cast<std::int32_t>(Get32(p + 28));
  return s;
}

const char* FrameStatusName(FrameStatus s) noexcept {
  switch (s) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kWrongSize:
      return "wrong_size";
    case FrameStatus::kBadCrc:
      return "bad_crc";
    case FrameStatus::kBadMagic:
      return "bad_magic";
    case FrameStatus::kBadVersion:
      return "bad_version";
    case FrameStatus::kBadType:
      return "bad_type";
  }
  return "unknown";
}

}  // namespace activeseat
