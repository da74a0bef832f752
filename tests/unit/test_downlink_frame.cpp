// The bulk downlink's air frames (firmware/comms/downlink_frame): the golden
// vectors of docs/formats/downlink.md (the ack's tag was computed apart with
// Python's hmac module), round trips, and every malformed frame refused.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "support/hex.hpp"
#include "support/test_key.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Status;
using Bytes = std::vector<uint8_t>;
using swarmsat::test::unhex;

TEST(DownlinkFrame, RequestGoldenAndValidation) {
  const DownlinkRequest q{0x0030, 1, 8110, 0, 0xFFFFFFFF};
  Bytes a(kDownlinkRequestSize);
  encode_downlink_request(q, a.data());
  EXPECT_EQ(a, unhex("00 30 00 00 00 01 00 00 1F AE 00 00 00 00 FF FF FF FF"));
  const DownlinkRequest d = decode_downlink_request(a.data());
  EXPECT_EQ(d.types, 0x0030);
  EXPECT_EQ(d.seq_first, 1u);
  EXPECT_EQ(d.seq_last, 8110u);
  EXPECT_EQ(d.t_last_s, 0xFFFFFFFFu);
  EXPECT_TRUE(downlink_request_valid(q));
  EXPECT_FALSE(downlink_request_valid({0, 0, 1, 0, 1}));       // no type
  EXPECT_FALSE(downlink_request_valid({0x0031, 0, 1, 0, 1}));  // bit 0 is not a type
  EXPECT_FALSE(downlink_request_valid({0x0030, 2, 1, 0, 1}));  // seq range reversed
  EXPECT_FALSE(downlink_request_valid({0x0030, 0, 1, 2, 1}));  // time range reversed
  // The command table knows it: 18 bytes exactly, ranges checked.
  EXPECT_EQ(validate_command(0x08, a.data(), a.size()), ArgCheck::ok);
  EXPECT_EQ(validate_command(0x08, a.data(), 17), ArgCheck::bad_length);
  a[1] = 0x31;
  EXPECT_EQ(validate_command(0x08, a.data(), a.size()), ArgCheck::out_of_bounds);
}

TEST(DownlinkFrame, DataHeaderGoldenRoundTripAndRejections) {
  const DownlinkDataHeader h{0x3A, 7, 2, 3, 16, 0, 100, 107};
  Bytes b(kDownlinkDataHeaderSize);
  encode_downlink_data_header(h, b.data());
  EXPECT_EQ(b, unhex("3A D1 00 00 00 07 00 02 03 10 00 00 00 00 64 00 00 00 6B"));
  // A record after the header (docs/formats/log-records.md): a power sample.
  const Bytes rec = unhex("A5 0E 65 00 00 00 60 EA 00 00 00 00 ED 0C F0 6F E2 1D 00 00 00 00 00 00 00 00 00 00 01 00");
  Bytes pkt = b;
  pkt.insert(pkt.end(), rec.begin(), rec.end());
  const auto d = decode_downlink_data_header(pkt.data(), pkt.size());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value().session, 7u);
  EXPECT_EQ(d.value().burst, 2u);
  EXPECT_EQ(d.value().index, 3u);
  EXPECT_EQ(d.value().count, 16u);
  EXPECT_EQ(d.value().covers_from, 100u);
  EXPECT_EQ(d.value().covers_to, 107u);

  auto bad = [&](Bytes p) { return !decode_downlink_data_header(p.data(), p.size()).ok(); };
  EXPECT_TRUE(bad(Bytes(b.begin(), b.end() - 1)));  // short
  Bytes t = b;
  t[1] = kDownlinkPoll;
  EXPECT_TRUE(bad(t));  // another kind
  t = b;
  t[9] = 0;
  EXPECT_TRUE(bad(t));  // empty burst
  t = b;
  t[9] = 17;
  EXPECT_TRUE(bad(t));  // longer than the bitmap
  t = b;
  t[8] = 16;
  EXPECT_TRUE(bad(t));  // index past count
  t = b;
  t[18] = 0x63;
  EXPECT_TRUE(bad(t));  // covers_to < covers_from
  EXPECT_TRUE(bad(Bytes(256, 0)));
  EXPECT_FALSE(decode_downlink_data_header(nullptr, 19).ok());
}

TEST(DownlinkFrame, PollGoldenAndRejections) {
  Bytes p(kDownlinkPollSize);
  encode_downlink_poll({0x3A, 7, 2, 16}, p.data());
  EXPECT_EQ(p, unhex("3A D2 00 00 00 07 00 02 10"));
  const auto d = decode_downlink_poll(p.data(), p.size());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value().burst, 2u);
  EXPECT_EQ(d.value().count, 16u);
  EXPECT_FALSE(decode_downlink_poll(p.data(), 8).ok());
  p[8] = 0;
  EXPECT_FALSE(decode_downlink_poll(p.data(), p.size()).ok());
}

TEST(DownlinkFrame, AckGoldenUnderTheDerivedKeyAndEveryBitFlipRefused) {
  uint8_t k[32];
  derive_downlink_key(swarmsat::test::kTestKeyRef, k);
  EXPECT_EQ(Bytes(k, k + 32),
            unhex("23 56 E9 FB 99 D8 48 30 79 82 BF 9B 5E 98 5C AC B3 AB D1 36 45 A1 E7 CA 15 A9 41 32 37 5D CA 08"));
  const KeyRef dk{k, 32};
  Bytes f(kDownlinkAckSize);
  ASSERT_TRUE(encode_downlink_ack({0x3A, 7, 2, 0xFFF7, 0}, dk, f.data(), f.size()).ok());
  EXPECT_EQ(f, unhex("3A DA 00 00 00 07 00 02 FF F7 00 00 EC 78 F1 7D F3 A4 B0 62 16 29 2F 3D 20 06 9E F2"));
  const auto a = verify_downlink_ack(f.data(), f.size(), dk);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.value().session, 7u);
  EXPECT_EQ(a.value().bitmap, 0xFFF7);
  EXPECT_EQ(a.value().flags, 0);
  for (size_t i = 0; i < f.size() * 8; ++i) {
    Bytes g = f;
    g[i / 8] ^= static_cast<uint8_t>(1u << (i % 8));
    EXPECT_FALSE(verify_downlink_ack(g.data(), g.size(), dk).ok()) << "bit " << i;
  }
  // Not under the command key itself (key separation), not truncated.
  EXPECT_EQ(verify_downlink_ack(f.data(), f.size(), swarmsat::test::kTestKeyRef).status(), Status::crc_error);
  EXPECT_FALSE(verify_downlink_ack(f.data(), f.size() - 1, dk).ok());
  uint8_t small[8];
  EXPECT_EQ(encode_downlink_ack({}, dk, small, sizeof(small)).status(), Status::overflow);
  EXPECT_EQ(encode_downlink_ack({}, KeyRef{k, 8}, f.data(), f.size()).status(), Status::invalid_argument);
}

}  // namespace
