// The binary frame protocol between the host loop and a UDP I/O box (or activeseat-virtual-rig).
// docs/rig.md describes it for the people who implement the box side.
//
// Every frame is one UDP datagram of fixed size, all integers little-endian:
//
//   offset size  field
//   0      4     magic       0x47525341, i.e. the bytes "ASRG"
//   4      2     version     kFrameVersion (1)
//   6      2     type        1 = command (host → box), 2 = sample (box → host)
//   8      4     seq         sender's sequence number, +1 per frame (wraps at 2^32)
//   12     4     flags       command: bit 0 drive_enable, bit 1 reset_watchdog; sample: the
//                            box's session id, a nonzero number the box draws at each start (0:
//                            a box without sessions); a new session (a restarted box) faults
//                            the host's supervisor until the operator's reset (udp_backend.hpp)
//   16     8     t_ns        sender's clock at sending (command) or sampling (sample) [ns], int64
//   24     ...   payload
//     command (8 bytes):  24 u32 echo_sample_seq (the sample the command was computed from)
//                         28 i32 dac_counts (already saturated by the host)
//     sample (24 bytes):  24 u32 last_command_seq (the newest command the box has applied)
//                         28 u32 status (SampleStatusBit device bits: e-stop, watchdog bitten,
//                                DAC clamped, drive enabled)
//                         32 i32 raw[4] ADC counts of channels 0..3 (SensorChannel order)
//   end−4  4     crc32       CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial value
//                            and final XOR 0xFFFFFFFF) of all preceding bytes of the frame
//
// Command frames are 36 bytes, sample frames 52. A receiver discards any datagram of the wrong
// size, CRC, magic, version or type, and counts it.
//
// Optional excitation frames, for simulator boxes only (activeseat-virtual-rig implements them; a
// real box discards them by size and never answers, which the host reads as "not supported"):
//     excitation request (type 3, host → box, 108 bytes): flags bit 0 start, bit 1 stop;
//                         24 i64 duration_ns (<= 0: the excitation's default length)
//                         32 char spec[72], the excitation string of docs/rig.md, NUL-padded
//     excitation reply (type 4, box → host, 36 bytes):
//                         24 u32 echo_seq (seq of the request answered)
//                         28 i32 status (0 accepted, 1 invalid excitation string, 2 busy: one is
//                                running)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace activeseat {

inline constexpr std::uint32_t kFrameMagic = 0x47525341u;  // "ASRG" on the wire
inline constexpr std::uint16_t kFrameVersion = 1;
inline constexpr std::size_t kCommandFrameSize = 36;
inline constexpr std::size_t kSampleFrameSize = 52;
inline constexpr std::size_t kExcitationFrameSize = 108;
inline constexpr std::size_t kExcitationReplySize = 36;
inline constexpr std::size_t kExcitationSpecBytes = 72;  ///< spec field, NUL padding included

enum class FrameType : std::uint16_t {
  kCommand = 1,
  kSample = 2,
  kExcitation = 3,
  kExcitationReply = 4
};

/// Excitation request flags.
enum ExcitationFlag : std::uint32_t {
  kExcitationStart = 1u << 0,
  kExcitationStop = 1u << 1,
};

/// Host → simulator box: start or stop a platform excitation.
struct ExcitationFrame {
  std::uint32_t seq = 0;
  std::uint32_t flags = 0;  ///< ExcitationFlag bits
  std::int64_t t_ns = 0;
  std::int64_t duration_ns = 0;                   ///< <= 0: the excitation's default length
  std::array<char, kExcitationSpecBytes> spec{};  ///< NUL-terminated (at most 71 characters)
};

/// Simulator box → host: the answer to an ExcitationFrame.
struct ExcitationReplyFrame {
  std::uint32_t seq = 0;
  std::uint32_t flags = 0;
  std::int64_t t_ns = 0;
  std::uint32_t echo_seq = 0;
  std::int32_t status = 0;  ///< 0 accepted, 1 invalid string, 2 busy
};

/// Command flags.
enum CommandFlag : std::uint32_t {
  kCommandDriveEnable = 1u << 0,    ///< drive enable (servo on)
  kCommandResetWatchdog = 1u << 1,  ///< with drive_enable = 0: re-arm a bitten box watchdog
};

/// Outcome of decoding a datagram.
enum class FrameStatus : int {
  kOk = 0,
  kWrongSize,   ///< not the frame size of the expected type
  kBadCrc,      ///< CRC mismatch (corrupted)
  kBadMagic,    ///< not an activeseat frame
  kBadVersion,  ///< another protocol version
  kBadType,     ///< a frame of the other direction
};

/// Host → box.
struct CommandFrame {
  std::uint32_t seq = 0;
  std::uint32_t flags = 0;  ///< CommandFlag bits
  std::int64_t t_ns = 0;
  std::uint32_t echo_sample_seq = 0;
  std::int32_t dac_counts = 0;
};

/// Box → host.
struct SampleFrame {
  std::uint32_t seq = 0;
  std::uint32_t session = 0;  ///< the box's session id (the header's flags field; 0 = none)
  std::int64_t t_ns = 0;
  std::uint32_t last_command_seq = 0;
  std::uint32_t status = 0;
  std::array<std::int32_t, 4> raw{};
};

/// CRC-32 (IEEE 802.3, as zlib's crc32) of `n` bytes. RT-safe.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) noexcept;

/// Encodes into exactly kCommandFrameSize bytes. RT-safe.
void EncodeCommand(const CommandFrame& f,
                   std::array<std::uint8_t, kCommandFrameSize>& out) noexcept;
/// Encodes into exactly kSampleFrameSize bytes. RT-safe.
void EncodeSample(const SampleFrame& f, std::array<std::uint8_t, kSampleFrameSize>& out) noexcept;
/// Decodes a datagram of `n` bytes; `out` is written only for kOk. RT-safe.
FrameStatus DecodeCommand(const std::uint8_t* data, std::size_t n, CommandFrame* out) noexcept;
FrameStatus DecodeSample(const std::uint8_t* data, std::size_t n, SampleFrame* out) noexcept;

/// Excitation frames (RT-safe). DecodeExcitation guarantees a NUL-terminated spec.
void EncodeExcitation(const ExcitationFrame& f,
                      std::array<std::uint8_t, kExcitationFrameSize>& out) noexcept;
void EncodeExcitationReply(const ExcitationReplyFrame& f,
                           std::array<std::uint8_t, kExcitationReplySize>& out) noexcept;
FrameStatus DecodeExcitation(const std::uint8_t* data, std::size_t n,
                             ExcitationFrame* out) noexcept;
FrameStatus DecodeExcitationReply(const std::uint8_t* data, std::size_t n,
                                  ExcitationReplyFrame* out) noexcept;

/// Short name of a status ("ok", "wrong_size", "bad_crc", ...).
const char* FrameStatusName(FrameStatus s) noexcept;

}  // namespace activeseat
