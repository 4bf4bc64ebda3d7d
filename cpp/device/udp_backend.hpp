// The `udp` backend: the frame protocol of udp_frame.hpp to an I/O box over a UDP socket.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "device/io_backend.hpp"
#include "device/udp_frame.hpp"

namespace activeseat {

/// Settings of UdpBackend.
struct UdpBackendConfig {
  std::string box_address = "127.0.0.1";  ///< IPv4 address of the box (dotted quad)
  int box_port = 0;                       ///< UDP port of the box, 1..65535
  std::string local_address = "0.0.0.0";  ///< local IPv4 address to bind
  int local_port = 0;                     ///< local UDP port, 0..65535 (0 = any)
  /// The DAC code of a zero command, sent by write_safe; must equal
  /// Calibration::CommandToCounts(0) of the rig's calibration. Default 0 (no offset).
  std::int32_t safe_dac_counts = 0;
  /// Largest sequence step (forwards or backwards, in frames) taken as the same stream: a frame
  /// further from the last delivered one is a jump (a forged frame, a box restart without
  /// sessions, a long outage), 1..2^30. Default 1000 (2 s at 500 Hz).
  std::int64_t seq_window = 1000;
};

/// Throws ConfigError naming the first invalid field.
void Validate(const UdpBackendConfig& config);

/// Counters of the receive and send paths.
struct UdpBackendStats {
  std::uint64_t frames_received = 0;  ///< valid sample frames received
  std::uint64_t delivered = 0;        ///< samples handed to the loop
  std::uint64_t bad_frames = 0;       ///< datagrams discarded (size, CRC, magic, version, type)
  std::uint64_t late = 0;             ///< valid frames not newer than the last delivered one
  std::uint64_t superseded = 0;       ///< valid frames replaced by a newer one in the same read
  std::uint64_t seq_jumps = 0;        ///< valid frames of this session beyond seq_window
  std::uint64_t foreign_session = 0;  ///< valid frames of another session than the current one
  std::uint64_t resyncs = 0;          ///< resynchronisations (a new session, or a jump confirmed)
  std::uint64_t commands_sent = 0;    ///< command frames sent (write and write_safe)
  std::uint64_t send_errors = 0;
  std::uint64_t receive_errors = 0;
};

/// The host side of the UDP protocol. The box owns the sample clock (or answers each command, in
/// the host-clocked mode of activeseat-virtual-rig), so the backend paces the loop
/// (caps().paces_loop): read() waits, with ppoll on a non-blocking socket, up to its timeout for
/// the next sample. Each read drains every queued datagram and delivers only the newest valid
/// sample (design notes §1.5: reading one datagram per cycle lets a backlog build up); older or
/// repeated ones are counted as late, never delivered, so reordered frames cannot move the
/// loop's time backwards. write() sends one command frame (seq +1 per frame, flags from
/// drive_enable); write_safe() sends drive_enable = 0, the zero DAC code and reset_watchdog,
/// which is what lets a bitten box watchdog re-arm: the box re-enables the drive only on a
/// later enable = 1 (the supervisor's arm after an explicit reset).
///
/// Sessions and jumps (issue 18 item 11): a sample frame carries the box's session id, drawn at
/// each start of the box. The first frame sets the session. A frame of another session, or of
/// this session more than seq_window frames away from the last delivered one, is not delivered
/// (counted in foreign_session / seq_jumps) and raises the link fault: every sample delivered
/// from then on has kStatusLinkFault set, so the supervisor faults (kFaultLink, safe output),
/// until the operator's reset (ResetFault) clears it. A single forged frame (seq + 100000, or
/// another session) is thus dropped and cannot make the real frames late. The backend
/// resynchronises when a second frame follows the jumped one within the window (same session:
/// a real jump; a new session: the box restarted, its numbers from 0): the stream continues
/// from it, and the sequence numbers the loop sees continue from the last delivered one (+1), so
/// nothing is dropped as late. Configure opens and connects
/// the socket and sends one safe frame, so the box learns the host's address. read, write and
/// write_safe are RT-safe (fixed buffers, the only system calls are recv, ppoll, send and
/// clock_gettime).
class UdpBackend final : public IoBackend {
 public:
  explicit UdpBackend(const UdpBackendConfig& config);
  ~UdpBackend() override;

  ReadStatus read(SensorSample& sample, std::int64_t timeout_ns) noexcept override;
  WriteStatus write(const Command& command) noexcept override;
  WriteStatus write_safe() noexcept override;
  BackendCapabilities caps() const noexcept override { return {true, true}; }
  std::string name() const override { return "udp"; }

  const UdpBackendStats& stats() const noexcept { return stats_; }
  /// A copy of the counters as of the end of the last read, for other threads (the daemon's
  /// stats and status). Any thread.
  UdpBackendStats published_stats() const noexcept;
  /// Clears the link fault (see above). Returns true if one was raised. RT-safe.
  bool ResetFault() noexcept override;
  /// The box session the backend follows (0 before the first frame, or for a box without one).
  std::uint32_t session() const noexcept { return session_; }
  /// The local UDP port after configure (useful with local_port = 0).
  int local_port() const noexcept { return bound_port_; }

  /// Sends an excitation request frame (udp_frame.hpp; simulator boxes only) to start `spec`
  /// (duration_s <= 0 or NaN: its default length) or, with start = false, to stop the running
  /// one. Not RT: any thread, its own sequence numbers (from 1). Returns the request's seq, 0 if
  /// it could not be sent (or the spec is longer than 71 bytes).
  std::uint32_t SendExcitation(bool start, const std::string& spec, double duration_s);
  /// The newest excitation reply that read() received: true and its echo_seq and status, or
  /// false if none yet. Any thread.
  bool excitation_reply(std::uint32_t* echo_seq, std::int32_t* status) const noexcept;

 protected:
  BackendResult OnConfigure() override;
  BackendResult OnActivate() override;
  BackendResult OnDeactivate() override;
  BackendResult OnShutdown() override;

 private:
  WriteStatus Send(std::uint32_t flags, std::int32_t counts, std::uint32_t echo) noexcept;
  // Receives every queued datagram; keeps the newest valid sample newer than the last delivered.
  bool Drain(SampleFrame* newest, bool* have) noexcept;
  void Publish() noexcept;  // stats_ → pub_

  UdpBackendConfig cfg_;
  int fd_ = -1;
  int bound_port_ = 0;
  std::uint32_t cmd_seq_ = 0;
  bool have_delivered_ = false;
  std::uint32_t last_delivered_ = 0;  // box sequence number of the last delivered frame
  bool have_session_ = false;
  std::uint32_t session_ = 0;
  bool link_fault_ = false;
  bool have_candidate_ = false;  // the last frame beyond the window or of another session
  std::uint32_t candidate_session_ = 0;
  std::uint32_t candidate_seq_ = 0;
  std::uint32_t seq_offset_ = 0;  // loop sequence number = box sequence number + seq_offset_
  std::uint32_t last_out_ = 0;    // loop sequence number of the last delivered sample
  bool resync_pending_ = false;   // the next delivered frame starts the new stream
  UdpBackendStats stats_;
  static constexpr int kPublished = 11;
  std::atomic<std::uint64_t> pub_[kPublished] = {};
  std::atomic<std::uint32_t> exc_seq_{0};
  std::atomic<std::uint64_t> exc_reply_{0};  // echo_seq << 32 | status; 0 = none
};

}  // namespace activeseat
