// firmware/comms/bulk_transfer: the sender's bursts and its reading of the
// receiver's ack bitmap, timeouts, and the receiver's reassembly, joined by
// a lossy in-test link that numbers frames like the crosslink sequencer.
#include "firmware/comms/bulk_transfer.hpp"

#include <gtest/gtest.h>

#include <set>

namespace {

using swarmsat::comms::BulkChunk;
using swarmsat::comms::BulkChunkVerdict;
using swarmsat::comms::BulkReceiver;
using swarmsat::comms::BulkSender;
using swarmsat::comms::BulkSenderConfig;
using swarmsat::comms::BulkState;
using swarmsat::comms::kBulkKindLinkTest;
using swarmsat::comms::kBulkMaxChunk;

// One exchange of bursts: chunks numbered from `seq`, `lost` frame numbers
// never arrive; the receiver's bitmap is built the way ReplayTable does
// (bit i = sequence - 1 - i arrived). Returns false when no ack came back.
struct Link {
  Link(BulkSender& t, BulkReceiver& r) : tx(t), rx(r) {}
  BulkSender& tx;
  BulkReceiver& rx;
  uint64_t seq = 100;
  uint64_t now = 0;
  std::set<uint64_t> lost;  // frame numbers (sequence) that are lost
  std::set<uint64_t> arrived;
  uint32_t frames = 0;

  bool burst() {
    BulkChunk c;
    bool last = false;
    uint64_t last_seq = 0;
    bool last_arrived = false;
    while (tx.next_chunk(c, last)) {
      swarmsat::comms::fill_bulk_test(c.transfer_id, c.offset, c.data, c.length);
      const uint64_t s = seq++;
      now += 10000;
      tx.on_sent(s, now);
      ++frames;
      if (lost.count(s) == 0) {
        arrived.insert(s);
        rx.on_chunk(c, 0x3A, now);
        if (last) last_arrived = true;
      }
      last_seq = s;
      if (last) break;
    }
    if (!last_arrived) return false;
    uint32_t bits = 0;
    for (uint32_t i = 0; i < 32 && i < last_seq; ++i)
      if (arrived.count(last_seq - 1 - i)) bits |= 1u << i;
    now += 3000;
    tx.on_ack(last_seq, bits, now);
    return true;
  }
};

TEST(BulkTransfer, LinkTestBytesDependOnIdAndOffset) {
  int same = 0;
  for (uint32_t o = 0; o < 1000; ++o) same += swarmsat::comms::bulk_test_byte(1, o) == swarmsat::comms::bulk_test_byte(2, o);
  EXPECT_LT(same, 20);  // ~1000/256 by chance
  int repeats = 0;
  for (uint32_t o = 0; o + 213 < 2000; ++o)
    repeats += swarmsat::comms::bulk_test_byte(7, o) == swarmsat::comms::bulk_test_byte(7, o + 213);
  EXPECT_LT(repeats, 30);  // no period of one chunk
}

TEST(BulkTransfer, CleanLinkSendsEveryChunkOnceInBurstsOfSixteen) {
  BulkSender tx;
  BulkReceiver rx;
  ASSERT_TRUE(tx.start(0x3A000001, 0x3B, kBulkKindLinkTest, 32768, 0));
  Link l{tx, rx};
  int bursts = 0;
  while (tx.active() && bursts < 100) {
    EXPECT_TRUE(l.burst());
    ++bursts;
  }
  EXPECT_EQ(tx.state(), BulkState::complete);
  EXPECT_EQ(bursts, 10);  // 154 chunks: 9 x 16 + 10
  EXPECT_EQ(tx.chunks_sent(), 154u);
  EXPECT_EQ(tx.chunks_resent(), 0u);
  EXPECT_EQ(tx.acked_bytes(), 32768u);
  EXPECT_TRUE(rx.complete());
  EXPECT_EQ(rx.bytes(), 32768u);
  EXPECT_EQ(rx.data_errors(), 0u);
  EXPECT_EQ(rx.duplicates(), 0u);
}

TEST(BulkTransfer, LostChunksAreResentExactlyOnceFromTheAckBitmap) {
  BulkSender tx;
  BulkReceiver rx;
  ASSERT_TRUE(tx.start(5, 0x3B, kBulkKindLinkTest, 16 * kBulkMaxChunk, 0));
  Link l{tx, rx};
  l.lost = {102, 107, 110};  // three chunks of the first burst, not its last
  ASSERT_TRUE(l.burst());
  EXPECT_EQ(tx.state(), BulkState::sending);
  EXPECT_EQ(tx.acked_bytes(), 13 * kBulkMaxChunk);
  ASSERT_TRUE(l.burst());  // the three again
  EXPECT_EQ(tx.state(), BulkState::complete);
  EXPECT_EQ(tx.chunks_sent(), 19u);
  EXPECT_EQ(tx.chunks_resent(), 3u);
  EXPECT_TRUE(rx.complete());
  EXPECT_EQ(rx.duplicates(), 0u);
}

TEST(BulkTransfer, ALostBurstEndTimesOutAndTheBurstIsSentAgain) {
  BulkSenderConfig cfg;
  cfg.ack_timeout_us = 50000;
  BulkSender tx(cfg);
  BulkReceiver rx;
  ASSERT_TRUE(tx.start(6, 0x3B, kBulkKindLinkTest, 4 * kBulkMaxChunk, 0));
  Link l{tx, rx};
  l.lost = {103};  // the last of the only burst
  EXPECT_FALSE(l.burst());
  EXPECT_EQ(tx.state(), BulkState::awaiting_ack);
  tx.tick(l.now + 49000);
  EXPECT_EQ(tx.state(), BulkState::awaiting_ack);
  tx.tick(l.now + 50000);
  EXPECT_EQ(tx.state(), BulkState::sending);
  EXPECT_EQ(tx.silent_bursts(), 1u);
  l.now += 50000;
  ASSERT_TRUE(l.burst());  // all four again (nothing was acked); three are duplicates there
  EXPECT_EQ(tx.state(), BulkState::complete);
  EXPECT_EQ(rx.duplicates(), 3u);
  EXPECT_TRUE(rx.complete());
}

TEST(BulkTransfer, SilenceFailsTheSessionAfterMaxSilentBursts) {
  BulkSenderConfig cfg;
  cfg.ack_timeout_us = 1000;
  cfg.max_silent_bursts = 3;
  BulkSender tx(cfg);
  BulkReceiver rx;
  ASSERT_TRUE(tx.start(7, 0x3B, kBulkKindLinkTest, 1000, 0));
  Link l{tx, rx};
  for (uint64_t s = 100; s < 200; ++s) l.lost.insert(s);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(l.burst());
    l.now += 1000;
    tx.tick(l.now);
  }
  EXPECT_EQ(tx.state(), BulkState::failed);
  EXPECT_FALSE(tx.active());
  EXPECT_EQ(tx.acked_bytes(), 0u);
}

TEST(BulkTransfer, SessionTimeoutFailsEvenWithAcksComing) {
  BulkSenderConfig cfg;
  cfg.session_timeout_us = 25000;
  BulkSender tx(cfg);
  BulkReceiver rx;
  ASSERT_TRUE(tx.start(8, 0x3B, kBulkKindLinkTest, 32768, 0));
  Link l{tx, rx};
  ASSERT_TRUE(l.burst());  // 16 chunks: 163 ms of link time
  tx.tick(l.now);
  EXPECT_EQ(tx.state(), BulkState::failed);
}

// Any ack's bitmap is the peer's replay window: it may complete the
// transfer, but only the burst end's own ack starts the next burst.
TEST(BulkTransfer, AnAckOfAnotherFrameCountsItsBitmapButDoesNotEndTheBurst) {
  BulkSender tx;
  ASSERT_TRUE(tx.start(9, 0x3B, kBulkKindLinkTest, 2 * kBulkMaxChunk, 0));
  BulkChunk c;
  bool last = false;
  ASSERT_TRUE(tx.next_chunk(c, last));
  tx.on_sent(10, 1);
  ASSERT_TRUE(tx.next_chunk(c, last));
  EXPECT_TRUE(last);
  tx.on_sent(11, 2);
  tx.on_ack(12, 0x2u, 3);  // a frame after the burst (a state share's ack): 10 arrived, 11 not
  EXPECT_EQ(tx.state(), BulkState::awaiting_ack);
  EXPECT_EQ(tx.acked_bytes(), kBulkMaxChunk);
  tx.on_ack(12, 0x3u, 4);  // ... now both
  EXPECT_EQ(tx.state(), BulkState::complete);
}

TEST(BulkTransfer, StartRefusesEmptyAndOversizedTransfers) {
  BulkSender tx;
  EXPECT_FALSE(tx.start(1, 2, 0, 0, 0));
  EXPECT_FALSE(tx.start(1, 2, 0, swarmsat::comms::kBulkMaxChunks * kBulkMaxChunk + 1, 0));
  EXPECT_TRUE(tx.start(1, 2, 0, swarmsat::comms::kBulkMaxChunks * kBulkMaxChunk, 0));
}

TEST(BulkTransfer, ReceiverRejectsMisalignedOrInconsistentChunksAndCountsBadBytes) {
  BulkReceiver rx;
  BulkChunk c;
  c.transfer_id = 3;
  c.kind = kBulkKindLinkTest;
  c.total = 300;
  c.offset = 5;  // not on a chunk boundary
  c.length = 10;
  EXPECT_EQ(rx.on_chunk(c, 1, 0), BulkChunkVerdict::bad);
  c.offset = 0;
  c.length = 100;  // the first chunk of 300 bytes is 213 long
  EXPECT_EQ(rx.on_chunk(c, 1, 0), BulkChunkVerdict::bad);
  c.length = kBulkMaxChunk;
  swarmsat::comms::fill_bulk_test(3, 0, c.data, c.length);
  c.data[17] ^= 0x40;
  EXPECT_EQ(rx.on_chunk(c, 1, 0), BulkChunkVerdict::fresh);
  EXPECT_EQ(rx.data_errors(), 1u);
  EXPECT_EQ(rx.on_chunk(c, 1, 0), BulkChunkVerdict::duplicate);
  c.offset = kBulkMaxChunk;
  c.length = 300 - kBulkMaxChunk;
  swarmsat::comms::fill_bulk_test(3, c.offset, c.data, c.length);
  EXPECT_EQ(rx.on_chunk(c, 1, 5), BulkChunkVerdict::complete);
  EXPECT_EQ(rx.bytes(), 300u);
  // Another transfer starts a new session.
  c.transfer_id = 4;
  EXPECT_EQ(rx.on_chunk(c, 1, 6), BulkChunkVerdict::fresh);
  EXPECT_EQ(rx.bytes(), 300u - kBulkMaxChunk);
  EXPECT_EQ(rx.first_us(), 6u);
}

}  // namespace
