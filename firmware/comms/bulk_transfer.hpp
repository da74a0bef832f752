// Bulk transfers over the crosslink (issue 7 item 3, "bulk transfer"): the
// bookkeeping of one sending and one receiving session, without the radio.
// docs/formats/crosslink.md §5 and docs/sband.md "Bulk transfer".
//
// The sender cuts a transfer into chunks of kBulkMaxChunk bytes and sends
// them in bursts of up to `burst` frames; the last chunk of a burst asks
// for an ack, whose bitmap (the receiver's replay window) says which chunks
// of the burst arrived. The next burst takes the chunks still missing, in
// order. An ack that does not come is a lost burst end: after ack_timeout a
// new burst starts; after max_silent_bursts in a row, or session_timeout,
// the session fails.
//
// The only kind of transfer so far is the link test: bytes that both ends
// compute from (transfer id, offset), so the receiver checks every byte.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/comms/crosslink_frame.hpp"

namespace swarmsat::comms {

inline constexpr uint8_t kBulkKindLinkTest = 0x7F;
inline constexpr size_t kBulkMaxChunks = 512;  // 109 056 bytes per session
inline constexpr size_t kBulkMaxBurst = 16;

// The link test's byte at `offset` of transfer `id` (a hash of both).
uint8_t bulk_test_byte(uint32_t id, uint32_t offset);
void fill_bulk_test(uint32_t id, uint32_t offset, uint8_t* out, size_t len);

struct BulkSenderConfig {
  uint8_t burst = kBulkMaxBurst;
  uint32_t ack_timeout_us = 200000;
  uint8_t max_silent_bursts = 8;
  uint64_t session_timeout_us = 900000000;  // 15 min
};

enum class BulkState : uint8_t { idle, sending, awaiting_ack, complete, failed };

class BulkSender {
 public:
  explicit BulkSender(const BulkSenderConfig& cfg = {}) : cfg_(cfg) {}

  // A new session (any previous one is abandoned). False: total is 0 or
  // more than kBulkMaxChunks chunks.
  bool start(uint32_t id, uint8_t peer, uint8_t kind, uint32_t total, uint64_t now_us);
  // The next chunk of the current burst (header fields and length; the
  // caller fills data), and whether it is the burst's last. False when no
  // chunk is due (awaiting the ack, or no session).
  bool next_chunk(BulkChunk& out, bool& last_of_burst) const;
  // That chunk went on the air as crosslink frame `sequence`.
  void on_sent(uint64_t sequence, uint64_t now_us);
  // It could not be sent: the burst ends here (its ack comes from an earlier chunk, or times out).
  void on_send_failed(uint64_t now_us);
  // An ack from the peer: of `acked_sequence`, with its received bitmap.
  void on_ack(uint64_t acked_sequence, uint32_t received, uint64_t now_us);
  // Timeouts.
  void tick(uint64_t now_us);

  BulkState state() const { return state_; }
  bool active() const { return state_ == BulkState::sending || state_ == BulkState::awaiting_ack; }
  // Whether a burst is under way (chunks after its first may follow at once).
  bool mid_burst() const { return state_ == BulkState::sending && burst_sent_ > 0; }
  uint8_t peer() const { return peer_; }
  uint32_t id() const { return id_; }
  uint32_t total() const { return total_; }
  uint32_t acked_bytes() const;
  uint32_t chunks_sent() const { return chunks_sent_; }
  uint32_t chunks_resent() const { return chunks_resent_; }
  uint32_t bursts() const { return bursts_; }
  uint32_t silent_bursts() const { return silent_total_; }
  uint64_t started_us() const { return started_us_; }
  uint64_t ended_us() const { return ended_us_; }
  uint64_t ack_deadline_us() const { return ack_deadline_us_; }

 private:
  size_t chunk_count() const { return (total_ + kBulkMaxChunk - 1) / kBulkMaxChunk; }
  bool acked(size_t i) const { return (acked_[i / 8] >> (i % 8)) & 1u; }
  void plan_burst();
  void finish(BulkState s, uint64_t now_us);

  BulkSenderConfig cfg_;
  BulkState state_ = BulkState::idle;
  uint32_t id_ = 0, total_ = 0;
  uint8_t peer_ = 0, kind_ = 0;
  uint8_t acked_[kBulkMaxChunks / 8] = {};
  uint8_t sent_once_[kBulkMaxChunks / 8] = {};
  uint16_t burst_[kBulkMaxBurst] = {};
  uint64_t burst_seq_[kBulkMaxBurst] = {};
  uint8_t burst_len_ = 0, burst_sent_ = 0;
  uint8_t silent_ = 0;
  uint32_t chunks_sent_ = 0, chunks_resent_ = 0, bursts_ = 0, silent_total_ = 0;
  uint64_t started_us_ = 0, ended_us_ = 0, ack_deadline_us_ = 0;
};

enum class BulkChunkVerdict : uint8_t { fresh, duplicate, bad, complete };

class BulkReceiver {
 public:
  // One chunk from `from` (already authenticated). A chunk of another
  // transfer starts a new session. `complete` once every byte is in.
  BulkChunkVerdict on_chunk(const BulkChunk& c, uint8_t from, uint64_t now_us);

  uint8_t from() const { return from_; }
  uint32_t id() const { return id_; }
  uint32_t total() const { return total_; }
  uint32_t bytes() const { return bytes_; }
  uint32_t chunks() const { return chunks_; }
  uint32_t duplicates() const { return duplicates_; }
  uint32_t data_errors() const { return data_errors_; }  // link test bytes that differ
  uint64_t first_us() const { return first_us_; }
  uint64_t last_us() const { return last_us_; }
  bool complete() const { return active_ && bytes_ == total_; }

 private:
  bool active_ = false;
  uint8_t from_ = 0;
  uint32_t id_ = 0, total_ = 0, bytes_ = 0, chunks_ = 0, duplicates_ = 0, data_errors_ = 0;
  uint8_t have_[kBulkMaxChunks / 8] = {};
  uint64_t first_us_ = 0, last_us_ = 0;
};

}  // namespace swarmsat::comms
