#include "firmware/comms/bulk_transfer.hpp"

namespace swarmsat::comms {

uint8_t bulk_test_byte(uint32_t id, uint32_t offset) {
  // A 32-bit mix (murmur3's finaliser) of both: no period a chunk could hide in.
  uint32_t h = id * 0x9E3779B1u ^ offset;
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return static_cast<uint8_t>(h);
}

void fill_bulk_test(uint32_t id, uint32_t offset, uint8_t* out, size_t len) {
  for (size_t i = 0; i < len; ++i) out[i] = bulk_test_byte(id, offset + static_cast<uint32_t>(i));
}

// ---------------------------------------------------------------- sender

bool BulkSender::start(uint32_t id, uint8_t peer, uint8_t kind, uint32_t total, uint64_t now_us) {
  if (total == 0 || (total + kBulkMaxChunk - 1) / kBulkMaxChunk > kBulkMaxChunks) return false;
  *this = BulkSender(cfg_);
  id_ = id;
  peer_ = peer;
  kind_ = kind;
  total_ = total;
  started_us_ = now_us;
  if (cfg_.burst == 0 || cfg_.burst > kBulkMaxBurst) cfg_.burst = kBulkMaxBurst;
  state_ = BulkState::sending;
  plan_burst();
  return true;
}

// The next burst: the first `burst` chunks not yet acknowledged.
void BulkSender::plan_burst() {
  burst_len_ = burst_sent_ = 0;
  for (size_t i = 0; i < chunk_count() && burst_len_ < cfg_.burst; ++i)
    if (!acked(i)) burst_[burst_len_++] = static_cast<uint16_t>(i);
}

bool BulkSender::next_chunk(BulkChunk& out, bool& last_of_burst) const {
  if (state_ != BulkState::sending || burst_sent_ >= burst_len_) return false;
  const uint32_t offset = static_cast<uint32_t>(burst_[burst_sent_]) * kBulkMaxChunk;
  const uint32_t left = total_ - offset;
  out.transfer_id = id_;
  out.kind = kind_;
  out.offset = offset;
  out.total = total_;
  out.length = static_cast<uint8_t>(left < kBulkMaxChunk ? left : kBulkMaxChunk);
  last_of_burst = burst_sent_ + 1u == burst_len_;
  return true;
}

void BulkSender::on_sent(uint64_t sequence, uint64_t now_us) {
  if (state_ != BulkState::sending || burst_sent_ >= burst_len_) return;
  const uint16_t c = burst_[burst_sent_];
  if ((sent_once_[c / 8] >> (c % 8)) & 1u) ++chunks_resent_;
  sent_once_[c / 8] = static_cast<uint8_t>(sent_once_[c / 8] | (1u << (c % 8)));
  burst_seq_[burst_sent_++] = sequence;
  ++chunks_sent_;
  if (burst_sent_ == burst_len_) {
    ++bursts_;
    state_ = BulkState::awaiting_ack;
    ack_deadline_us_ = now_us + cfg_.ack_timeout_us;
  }
}

void BulkSender::on_send_failed(uint64_t now_us) {
  if (state_ != BulkState::sending) return;
  if (burst_sent_ == 0) return;  // nothing of this burst is out: try again
  ++bursts_;
  burst_len_ = burst_sent_;
  state_ = BulkState::awaiting_ack;
  ack_deadline_us_ = now_us + cfg_.ack_timeout_us;
}

void BulkSender::on_ack(uint64_t acked_sequence, uint32_t received, uint64_t now_us) {
  if (state_ != BulkState::awaiting_ack && state_ != BulkState::sending) return;
  bool ours = false;
  for (size_t j = 0; j < burst_sent_; ++j) {
    const uint64_t s = burst_seq_[j];
    bool got = s == acked_sequence;
    if (s < acked_sequence && acked_sequence - s <= 32) got = ((received >> (acked_sequence - 1 - s)) & 1u) != 0;
    ours = ours || s == acked_sequence;
    if (got) acked_[burst_[j] / 8] = static_cast<uint8_t>(acked_[burst_[j] / 8] | (1u << (burst_[j] % 8)));
  }
  // The bitmap of any ack from the peer tells what arrived (it is its replay
  // window); only the ack of the burst's own end starts the next burst.
  if (acked_bytes() >= total_) {
    finish(BulkState::complete, now_us);
    return;
  }
  if (!ours) return;
  silent_ = 0;
  state_ = BulkState::sending;
  plan_burst();
}

void BulkSender::tick(uint64_t now_us) {
  if (!active()) return;
  if (now_us - started_us_ > cfg_.session_timeout_us) {
    finish(BulkState::failed, now_us);
    return;
  }
  if (state_ != BulkState::awaiting_ack || now_us < ack_deadline_us_) return;
  ++silent_total_;
  if (++silent_ >= cfg_.max_silent_bursts) {
    finish(BulkState::failed, now_us);
    return;
  }
  state_ = BulkState::sending;
  plan_burst();
}

uint32_t BulkSender::acked_bytes() const {
  uint32_t n = 0;
  for (size_t i = 0; i < chunk_count(); ++i) {
    if (!acked(i)) continue;
    const uint32_t left = total_ - static_cast<uint32_t>(i * kBulkMaxChunk);
    n += left < kBulkMaxChunk ? left : static_cast<uint32_t>(kBulkMaxChunk);
  }
  return n;
}

void BulkSender::finish(BulkState s, uint64_t now_us) {
  state_ = s;
  ended_us_ = now_us;
}

// ---------------------------------------------------------------- receiver

BulkChunkVerdict BulkReceiver::on_chunk(const BulkChunk& c, uint8_t from, uint64_t now_us) {
  if (c.length == 0 || c.offset % kBulkMaxChunk != 0 || c.total == 0 ||
      (c.total + kBulkMaxChunk - 1) / kBulkMaxChunk > kBulkMaxChunks || c.offset + c.length > c.total)
    return BulkChunkVerdict::bad;
  const uint32_t left = c.total - c.offset;
  if (c.length != (left < kBulkMaxChunk ? left : kBulkMaxChunk)) return BulkChunkVerdict::bad;
  if (!active_ || from != from_ || c.transfer_id != id_ || c.total != total_) {
    *this = BulkReceiver();
    active_ = true;
    from_ = from;
    id_ = c.transfer_id;
    total_ = c.total;
    first_us_ = now_us;
  }
  const size_t i = c.offset / kBulkMaxChunk;
  if ((have_[i / 8] >> (i % 8)) & 1u) {
    ++duplicates_;
    return BulkChunkVerdict::duplicate;
  }
  have_[i / 8] = static_cast<uint8_t>(have_[i / 8] | (1u << (i % 8)));
  ++chunks_;
  bytes_ += c.length;
  last_us_ = now_us;
  if (c.kind == kBulkKindLinkTest)
    for (size_t k = 0; k < c.length; ++k)
      if (c.data[k] != bulk_test_byte(id_, c.offset + static_cast<uint32_t>(k))) ++data_errors_;
  return bytes_ == total_ ? BulkChunkVerdict::complete : BulkChunkVerdict::fresh;
}

}  // namespace swarmsat::comms
