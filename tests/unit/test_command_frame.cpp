// firmware/comms/command_frame.hpp and command_table.hpp: golden frame and
// ack bytes, every structural rejection with its distinct reason, the
// command and parameter tables, argument validation and the two-step reboot.
// Golden tags were computed independently with Python's hmac module:
//   key = b"swarmsat-test-key-not-for-flight"
//   hmac.new(key, frame_without_tag, hashlib.sha256).digest()[:16]
//   ack_key = hmac.new(key, b"swarmsat ack v1", hashlib.sha256).digest()
// and, when OpenSSL was found at configure time, are re-derived below with
// OpenSSL's HMAC.
#include <gtest/gtest.h>

#include "support/test_key.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"

#if SWARMSAT_HAVE_OPENSSL
#include <openssl/evp.h>
#include <openssl/hmac.h>
#endif

namespace {

using namespace swarmsat::comms;
using swarmsat::Status;
using Bytes = std::vector<uint8_t>;

// The fixed test key. Never a flight key (DESIGN.md §7).
using swarmsat::test::kTestKey;
constexpr KeyRef kKey = swarmsat::test::kTestKeyRef;

// set_parameter(beacon_period_s = 60) to satellite 0x3A, sequence 0x01020304.
const Bytes kGoldenSetParam = {
    0x3A,                    // satellite id
    0x03,                    // command id: set_parameter
    0x01, 0x02, 0x03, 0x04,  // sequence, big-endian
    0x05,                    // argument length
    0x01,                    // parameter id: beacon_period_s
    0x00, 0x00, 0x00, 0x3C,  // value 60, big-endian
    0x16, 0xB7, 0x97, 0xBC, 0x30, 0x6D, 0x67, 0x50,  // tag (HMAC-SHA-256, first 16)
    0xDA, 0x4A, 0x21, 0xC1, 0x0F, 0x6B, 0x18, 0x46};
// ping to 0x3A, sequence 7, no arguments.
const Bytes kGoldenPing = {0x3A, 0x01, 0x00, 0x00, 0x00, 0x07, 0x00, 0x06,
                           0x6A, 0xC5, 0x78, 0xE2, 0x43, 0x14, 0xAE, 0x95,
                           0x8E, 0x13, 0x30, 0x6B, 0x87, 0xFD, 0x9F};
// The ack of that ping: executed.
const Bytes kGoldenPingAck = {0x3A, 0x01, 0x00, 0x00, 0x00, 0x07, 0x00, 0x1E,
                              0x11, 0xE8, 0xB1, 0x9B, 0x8B, 0xC0, 0x8C, 0x1E,
                              0x83, 0xD4, 0xBE, 0x23, 0x2F, 0x84, 0x0F};

Bytes encode(uint8_t sat, uint8_t cmd, uint32_t seq, const Bytes& args, KeyRef key = kKey) {
  Bytes out(kCommandMaxFrameSize);
  auto r = encode_command(sat, cmd, seq, args.data(), args.size(), key, out.data(), out.size());
  EXPECT_TRUE(r.ok());
  out.resize(r.value_or(0));
  return out;
}

// ---------------------------------------------------------------- frames

TEST(CommandFrame, GoldenSetParameter) {
  const Bytes args = {0x01, 0x00, 0x00, 0x00, 0x3C};
  EXPECT_EQ(encode(0x3A, 0x03, 0x01020304, args), kGoldenSetParam);
  auto f = parse_command(kGoldenSetParam.data(), kGoldenSetParam.size());
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f.value().satellite_id, 0x3A);
  EXPECT_EQ(f.value().command_id, 0x03);
  EXPECT_EQ(f.value().sequence, 0x01020304u);
  EXPECT_EQ(f.value().arg_len, 5);
  EXPECT_EQ(Bytes(f.value().args, f.value().args + 5), args);
  EXPECT_EQ(Bytes(f.value().tag, f.value().tag + 16), Bytes(kGoldenSetParam.begin() + 12, kGoldenSetParam.end()));
}

TEST(CommandFrame, GoldenPing) { EXPECT_EQ(encode(0x3A, 0x01, 7, {}), kGoldenPing); }

TEST(CommandFrame, GoldenTagsAgreeWithOpenSsl) {
#if !SWARMSAT_HAVE_OPENSSL
  GTEST_SKIP() << "OpenSSL not found at configure time; Python-derived goldens still checked";
#else
  for (const Bytes* g : {&kGoldenSetParam, &kGoldenPing}) {
    uint8_t md[32];
    unsigned md_len = 0;
    const size_t signed_len = g->size() - kCommandTagSize;
    ASSERT_NE(HMAC(EVP_sha256(), kTestKey, sizeof(kTestKey), g->data(), signed_len, md, &md_len), nullptr);
    EXPECT_EQ(Bytes(md, md + 16), Bytes(g->begin() + signed_len, g->end()));
  }
  uint8_t ack_key[32];
  unsigned n = 0;
  const char label[] = "swarmsat ack v1";
  HMAC(EVP_sha256(), kTestKey, sizeof(kTestKey), reinterpret_cast<const uint8_t*>(label), 15, ack_key, &n);
  uint8_t md[32];
  HMAC(EVP_sha256(), ack_key, 32, kGoldenPingAck.data(), 7, md, &n);
  EXPECT_EQ(Bytes(md, md + 16), Bytes(kGoldenPingAck.begin() + 7, kGoldenPingAck.end()));
#endif
}

TEST(CommandFrame, RoundTripsEveryArgumentLength) {
  for (size_t n = 0; n <= kCommandMaxArgs; ++n) {
    Bytes args(n);
    for (size_t i = 0; i < n; ++i) args[i] = static_cast<uint8_t>(0xA0 + i);
    const Bytes b = encode(0x3C, 0x42, 0xFFFFFFFEu, args);
    ASSERT_EQ(b.size(), kCommandMinFrameSize + n);
    FrameError why = FrameError::too_long;
    auto f = parse_command(b.data(), b.size(), &why);
    ASSERT_TRUE(f.ok()) << n;
    EXPECT_EQ(why, FrameError::none);
    EXPECT_EQ(f.value().sequence, 0xFFFFFFFEu);
    EXPECT_EQ(Bytes(f.value().args, f.value().args + f.value().arg_len), args);
  }
}

TEST(CommandFrame, StructuralRejectionsHaveDistinctReasons) {
  const Bytes good = kGoldenSetParam;
  struct Case {
    Bytes bytes;
    FrameError why;
    Status status;
  };
  Bytes too_long(kCommandMaxFrameSize + 1, 0);
  Bytes over_limit(kCommandMaxFrameSize, 0);
  over_limit[6] = 65;
  Bytes exceeds = good;
  exceeds[6] = 6;  // one more argument byte than the frame holds
  Bytes trailing = good;
  trailing.push_back(0);
  const Case cases[] = {
      {Bytes(good.begin(), good.begin() + 22), FrameError::too_short, Status::invalid_argument},
      {Bytes{}, FrameError::too_short, Status::invalid_argument},
      {too_long, FrameError::too_long, Status::invalid_argument},
      {over_limit, FrameError::args_over_limit, Status::overflow},
      {exceeds, FrameError::args_exceed_frame, Status::overflow},
      {trailing, FrameError::trailing_bytes, Status::invalid_argument},
  };
  for (const Case& c : cases) {
    FrameError why = FrameError::none;
    auto r = parse_command(c.bytes.data(), c.bytes.size(), &why);
    EXPECT_FALSE(r.ok()) << to_string(c.why);
    EXPECT_EQ(why, c.why);
    EXPECT_EQ(r.status(), c.status) << to_string(c.why);
    EXPECT_EQ(check_command_frame(c.bytes.data(), c.bytes.size()), c.why);
  }
  EXPECT_EQ(check_command_frame(nullptr, 30), FrameError::too_short);
  // Every length cut of a good frame is rejected, never read past.
  for (size_t n = 0; n < good.size(); ++n) EXPECT_FALSE(parse_command(good.data(), n).ok()) << n;
}

TEST(CommandFrame, EncodeRefusesBadInputAndLeavesOutUntouched) {
  uint8_t out[kCommandMaxFrameSize + 8];
  std::fill(std::begin(out), std::end(out), 0xEE);
  uint8_t args[kCommandMaxArgs + 1] = {};
  EXPECT_EQ(encode_command(1, 1, 1, args, kCommandMaxArgs + 1, kKey, out, sizeof(out)).status(),
            Status::invalid_argument);
  EXPECT_EQ(encode_command(1, 1, 1, nullptr, 3, kKey, out, sizeof(out)).status(), Status::invalid_argument);
  EXPECT_EQ(encode_command(1, 1, 1, args, 0, KeyRef{kTestKey, 15}, out, sizeof(out)).status(),
            Status::invalid_argument);
  EXPECT_EQ(encode_command(1, 1, 1, args, 4, kKey, out, 26).status(), Status::overflow);
  for (uint8_t b : out) EXPECT_EQ(b, 0xEE);
  EXPECT_EQ(encode_command(1, 1, 1, args, 4, kKey, out, 27).value_or(0), 27u);
}

// ------------------------------------------------------------------ acks

TEST(CommandAck, GoldenAndVerify) {
  AckFrame a{0x3A, 0x01, 7, static_cast<uint8_t>(AckResult::executed)};
  uint8_t out[kAckSize];
  ASSERT_EQ(encode_ack(a, kKey, out, sizeof(out)).value_or(0), kAckSize);
  EXPECT_EQ(Bytes(out, out + kAckSize), kGoldenPingAck);
  auto v = verify_ack(out, kAckSize, kKey);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value().satellite_id, 0x3A);
  EXPECT_EQ(v.value().command_id, 0x01);
  EXPECT_EQ(v.value().sequence, 7u);
  EXPECT_EQ(v.value().result, 0);
}

TEST(CommandAck, RejectsTamperingWrongKeyAndLength) {
  const Bytes good = kGoldenPingAck;
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {
    Bytes b = good;
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_EQ(verify_ack(b.data(), b.size(), kKey).status(), Status::crc_error) << bit;
  }
  uint8_t other_key[32] = {};
  EXPECT_EQ(verify_ack(good.data(), good.size(), KeyRef{other_key, 32}).status(), Status::crc_error);
  EXPECT_EQ(verify_ack(good.data(), good.size() - 1, kKey).status(), Status::invalid_argument);
  uint8_t small[kAckSize - 1];
  EXPECT_EQ(encode_ack(AckFrame{}, kKey, small, sizeof(small)).status(), Status::overflow);
}

TEST(CommandAck, AnAckIsNotAValidCommandAndViceVersa) {
  // Same bytes before the tag (ping, arg_len 0 vs. ack, result 0): the key
  // separation makes the tags differ.
  ASSERT_EQ(Bytes(kGoldenPing.begin(), kGoldenPing.begin() + 7),
            Bytes(kGoldenPingAck.begin(), kGoldenPingAck.begin() + 7));
  EXPECT_NE(kGoldenPing, kGoldenPingAck);
  EXPECT_FALSE(verify_ack(kGoldenPing.data(), kGoldenPing.size(), kKey).ok());
}

// --------------------------------------------------------------- replies

// A reply with 4 data bytes: sat 0x3A, telemetry_snapshot (0x05), sequence 9,
// executed, data 01 02 03 04; tag = HMAC-SHA-256(ack_key, bytes 0..10)[:16]
// (Python's hmac module, as above).
const Bytes kGoldenReply4 = {0x3A, 0x05, 0x00, 0x00, 0x00, 0x09, 0x00, 0x01, 0x02, 0x03, 0x04,
                             0x5B, 0x93, 0xE7, 0xBD, 0x6F, 0xA9, 0x8E, 0x7D, 0x22, 0x47, 0x23,
                             0x3D, 0xD0, 0xA6, 0x3E, 0x36};

Bytes reply(const AckFrame& a, const Bytes& data, KeyRef key = kKey) {
  Bytes out(kReplyMaxSize);
  auto r = encode_reply(a, data.data(), data.size(), key, out.data(), out.size());
  EXPECT_TRUE(r.ok());
  out.resize(r.value_or(0));
  return out;
}

TEST(CommandReply, WithoutDataIsByteForByteTheAck) {
  const AckFrame a{0x3A, 0x01, 7, static_cast<uint8_t>(AckResult::executed)};
  EXPECT_EQ(reply(a, {}), kGoldenPingAck);
  uint8_t out[kReplyMaxSize];
  EXPECT_EQ(encode_reply(a, nullptr, 0, kKey, out, sizeof(out)).value_or(0), kAckSize);
  EXPECT_EQ(Bytes(out, out + kAckSize), kGoldenPingAck);
  // Either verifier takes it.
  auto v = verify_reply(kGoldenPingAck.data(), kGoldenPingAck.size(), kKey);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value().data_len, 0);
  EXPECT_EQ(v.value().ack.sequence, 7u);
  EXPECT_TRUE(verify_ack(kGoldenPingAck.data(), kGoldenPingAck.size(), kKey).ok());
}

TEST(CommandReply, GoldenWithData) {
  const AckFrame a{0x3A, 0x05, 9, static_cast<uint8_t>(AckResult::executed)};
  EXPECT_EQ(reply(a, {1, 2, 3, 4}), kGoldenReply4);
  auto v = verify_reply(kGoldenReply4.data(), kGoldenReply4.size(), kKey);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value().ack.satellite_id, 0x3A);
  EXPECT_EQ(v.value().ack.command_id, 0x05);
  EXPECT_EQ(v.value().ack.sequence, 9u);
  EXPECT_EQ(v.value().ack.result, 0);
  ASSERT_EQ(v.value().data_len, 4);
  EXPECT_EQ(Bytes(v.value().data, v.value().data + 4), (Bytes{1, 2, 3, 4}));
  // An ack verifier refuses it: its length is not 23.
  EXPECT_EQ(verify_ack(kGoldenReply4.data(), kGoldenReply4.size(), kKey).status(),
            Status::invalid_argument);
#if SWARMSAT_HAVE_OPENSSL
  uint8_t ack_key[32], md[32];
  unsigned n = 0;
  const char label[] = "swarmsat ack v1";
  HMAC(EVP_sha256(), kTestKey, sizeof(kTestKey), reinterpret_cast<const uint8_t*>(label), 15, ack_key, &n);
  HMAC(EVP_sha256(), ack_key, 32, kGoldenReply4.data(), 11, md, &n);
  EXPECT_EQ(Bytes(md, md + 16), Bytes(kGoldenReply4.begin() + 11, kGoldenReply4.end()));
#endif
}

TEST(CommandReply, RoundTripsEveryDataLength) {
  for (size_t n = 0; n <= kReplyMaxData; ++n) {
    Bytes data(n);
    for (size_t i = 0; i < n; ++i) data[i] = static_cast<uint8_t>(0x11 * i + 3);
    const AckFrame a{0x3C, 0x05, 0xFFFFFFF0u, static_cast<uint8_t>(AckResult::refused)};
    const Bytes b = reply(a, data);
    ASSERT_EQ(b.size(), kReplyMinSize + n);
    auto v = verify_reply(b.data(), b.size(), kKey);
    ASSERT_TRUE(v.ok()) << n;
    EXPECT_EQ(v.value().ack.sequence, 0xFFFFFFF0u);
    EXPECT_EQ(v.value().ack.result, 1);
    EXPECT_EQ(Bytes(v.value().data, v.value().data + v.value().data_len), data);
  }
}

TEST(CommandReply, RejectsTamperingTruncationWrongKeyAndLength) {
  const Bytes good = kGoldenReply4;
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {
    Bytes b = good;
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_EQ(verify_reply(b.data(), b.size(), kKey).status(), Status::crc_error) << bit;
  }
  // Cutting data bytes off (the tag moves) never verifies.
  for (size_t n = kReplyMinSize; n < good.size(); ++n)
    EXPECT_FALSE(verify_reply(good.data(), n, kKey).ok()) << n;
  for (size_t n = 0; n < kReplyMinSize; ++n)
    EXPECT_EQ(verify_reply(good.data(), n, kKey).status(), Status::invalid_argument) << n;
  Bytes too_long(kReplyMaxSize + 1, 0);
  EXPECT_EQ(verify_reply(too_long.data(), too_long.size(), kKey).status(), Status::invalid_argument);
  EXPECT_EQ(verify_reply(nullptr, 30, kKey).status(), Status::invalid_argument);
  uint8_t other_key[32] = {};
  EXPECT_EQ(verify_reply(good.data(), good.size(), KeyRef{other_key, 32}).status(), Status::crc_error);
  EXPECT_EQ(verify_reply(good.data(), good.size(), KeyRef{kTestKey, 15}).status(),
            Status::invalid_argument);
}

TEST(CommandReply, EncodeRefusesBadInputAndLeavesOutUntouched) {
  uint8_t out[kReplyMaxSize + 8];
  std::fill(std::begin(out), std::end(out), 0xEE);
  uint8_t data[kReplyMaxData + 1] = {};
  const AckFrame a{};
  EXPECT_EQ(encode_reply(a, data, kReplyMaxData + 1, kKey, out, sizeof(out)).status(),
            Status::invalid_argument);
  EXPECT_EQ(encode_reply(a, nullptr, 2, kKey, out, sizeof(out)).status(), Status::invalid_argument);
  EXPECT_EQ(encode_reply(a, data, 2, KeyRef{kTestKey, 15}, out, sizeof(out)).status(),
            Status::invalid_argument);
  EXPECT_EQ(encode_reply(a, data, 2, kKey, out, 24).status(), Status::overflow);
  EXPECT_EQ(encode_reply(a, data, 2, kKey, nullptr, 100).status(), Status::overflow);
  for (uint8_t b : out) EXPECT_EQ(b, 0xEE);
  EXPECT_EQ(encode_reply(a, data, 2, kKey, out, 25).value_or(0), 25u);
  EXPECT_EQ(encode_reply(a, data, kReplyMaxData, kKey, out, sizeof(out)).value_or(0), kReplyMaxSize);
}

TEST(CommandReply, AReplyIsNeverAValidCommand) {
  // A reply carrying data shaped like a command's arguments still carries an
  // ack-key tag, never a command-key tag.
  const AckFrame a{0x3A, 0x03, 0x01020304, 0x05};
  const Bytes r = reply(a, {0x01, 0x00, 0x00, 0x00, 0x3C});
  ASSERT_EQ(Bytes(r.begin(), r.begin() + 12), Bytes(kGoldenSetParam.begin(), kGoldenSetParam.begin() + 12));
  EXPECT_NE(r, kGoldenSetParam);
}

// ----------------------------------------------------------------- table

TEST(CommandTable, IdsAndNamesAreUniqueAndArgumentsFit) {
  for (size_t i = 0; i < kCommandCount; ++i) {
    EXPECT_LE(kCommandTable[i].arg_len, kCommandMaxArgs);
    EXPECT_EQ(find_command(static_cast<uint8_t>(kCommandTable[i].id)), &kCommandTable[i]);
    for (size_t j = i + 1; j < kCommandCount; ++j) {
      EXPECT_NE(kCommandTable[i].id, kCommandTable[j].id);
      EXPECT_STRNE(kCommandTable[i].name, kCommandTable[j].name);
    }
  }
  for (size_t i = 0; i < kParamCount; ++i) {
    EXPECT_LE(kParamTable[i].min, kParamTable[i].default_value);
    EXPECT_LE(kParamTable[i].default_value, kParamTable[i].max);
  }
  static_assert(find_command(0x00) == nullptr);
  static_assert(find_command(0x01)->handler == HandlerKind::ping);
  static_assert(find_param(0x02)->max == 20);
}

Bytes param(uint8_t id, uint32_t v) {
  return {id, uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
}
ArgCheck check(CommandId id, const Bytes& a) {
  return validate_command(static_cast<uint8_t>(id), a.data(), a.size());
}

TEST(CommandTable, UnknownCommandAndBadLength) {
  for (int id = 0; id < 256; ++id) {
    if (find_command(static_cast<uint8_t>(id)) == nullptr) {
      EXPECT_EQ(validate_command(static_cast<uint8_t>(id), nullptr, 0), ArgCheck::unknown_command);
    }
  }
  EXPECT_EQ(check(CommandId::ping, {}), ArgCheck::ok);
  EXPECT_EQ(check(CommandId::ping, {0}), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::set_mode, {}), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::set_mode, {1, 1}), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::set_parameter, {1, 0, 0, 60}), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::time_sync, Bytes(7)), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::telemetry_snapshot, {}), ArgCheck::ok);      // at most 1
  EXPECT_EQ(check(CommandId::telemetry_snapshot, {3}), ArgCheck::ok);
  EXPECT_EQ(check(CommandId::telemetry_snapshot, {0, 0}), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::reboot_arm, {0}), ArgCheck::bad_length);
  EXPECT_EQ(check(CommandId::reboot_confirm, {}), ArgCheck::ok);
}

TEST(CommandTable, ParameterBoundsAreInclusive) {
  for (size_t i = 0; i < kParamCount; ++i) {
    const ParamSpec& p = kParamTable[i];
    const uint8_t id = static_cast<uint8_t>(p.id);
    SCOPED_TRACE(p.name);
    EXPECT_EQ(check(CommandId::set_parameter, param(id, p.min)), ArgCheck::ok);
    EXPECT_EQ(check(CommandId::set_parameter, param(id, p.max)), ArgCheck::ok);
    EXPECT_EQ(check(CommandId::set_parameter, param(id, p.default_value)), ArgCheck::ok);
    EXPECT_EQ(check(CommandId::set_parameter, param(id, p.min - 1)), ArgCheck::out_of_bounds);
    EXPECT_EQ(check(CommandId::set_parameter, param(id, p.max + 1)), ArgCheck::out_of_bounds);
    EXPECT_EQ(check(CommandId::set_parameter, param(id, 0xFFFFFFFFu)), ArgCheck::out_of_bounds);
  }
  EXPECT_EQ(check(CommandId::set_parameter, param(0x00, 30)), ArgCheck::out_of_bounds);  // unknown id
  EXPECT_EQ(check(CommandId::set_parameter, param(0x7F, 30)), ArgCheck::out_of_bounds);
  const SetParameterArgs a = decode_set_parameter(param(2, 0x0A0B0C0D).data());
  EXPECT_EQ(a.param_id, 2);
  EXPECT_EQ(a.value, 0x0A0B0C0Du);
}

TEST(CommandTable, ModeTimeAndSnapshotBounds) {
  EXPECT_EQ(check(CommandId::set_mode, {0}), ArgCheck::out_of_bounds);  // deploy: never commanded
  for (uint8_t m = 1; m <= 4; ++m) EXPECT_EQ(check(CommandId::set_mode, {m}), ArgCheck::ok);
  EXPECT_EQ(check(CommandId::set_mode, {5}), ArgCheck::out_of_bounds);
  auto t = [](uint64_t ms) {
    Bytes b(8);
    for (int i = 0; i < 8; ++i) b[i] = uint8_t(ms >> (56 - 8 * i));
    return b;
  };
  EXPECT_EQ(decode_time_sync(t(0x0102030405060708ull).data()), 0x0102030405060708ull);
  EXPECT_EQ(check(CommandId::time_sync, t(kTimeSyncMinMs)), ArgCheck::ok);
  EXPECT_EQ(check(CommandId::time_sync, t(kTimeSyncMinMs - 1)), ArgCheck::out_of_bounds);
  EXPECT_EQ(check(CommandId::time_sync, t(kTimeSyncMaxMs - 1)), ArgCheck::ok);
  EXPECT_EQ(check(CommandId::time_sync, t(kTimeSyncMaxMs)), ArgCheck::out_of_bounds);
  EXPECT_EQ(check(CommandId::telemetry_snapshot, {4}), ArgCheck::out_of_bounds);
}

// ---------------------------------------------------------- reboot arming

constexpr uint64_t kS = 1'000'000;

TEST(RebootArming, ConfirmWithinTheTimeoutAndNextSequence) {
  RebootArming r;
  r.arm(100, 5 * kS);
  EXPECT_TRUE(r.armed());
  EXPECT_TRUE(r.confirm(101, 5 * kS + kRebootConfirmTimeoutUs));  // the edge counts
  EXPECT_FALSE(r.armed());
  EXPECT_FALSE(r.confirm(102, 6 * kS));  // a second confirm: not armed
}

TEST(RebootArming, ConfirmRefusedWhenLateWrongSequenceOrNotArmed) {
  RebootArming r;
  EXPECT_FALSE(r.confirm(1, 0));  // never armed
  r.arm(100, 5 * kS);
  EXPECT_FALSE(r.confirm(101, 5 * kS + kRebootConfirmTimeoutUs + 1));  // late
  EXPECT_FALSE(r.armed());
  for (uint32_t seq : {100u, 102u, 99u, 0u}) {
    r.arm(100, 5 * kS);
    EXPECT_FALSE(r.confirm(seq, 6 * kS)) << seq;
    EXPECT_FALSE(r.armed());  // a bad confirm disarms
  }
  r.arm(100, 5 * kS);
  EXPECT_FALSE(r.confirm(101, 4 * kS));  // clock went backwards
  r.arm(100, 5 * kS);
  r.disarm();
  EXPECT_FALSE(r.confirm(101, 6 * kS));
  r.arm(UINT32_MAX, 5 * kS);
  EXPECT_FALSE(r.confirm(0, 6 * kS));  // no wrap-around
  // Re-arming restarts the timer and the sequence.
  r.arm(100, 5 * kS);
  r.arm(200, 50 * kS);
  EXPECT_FALSE(r.confirm(101, 51 * kS));
  r.arm(100, 5 * kS);
  r.arm(200, 50 * kS);
  EXPECT_TRUE(r.confirm(201, 50 * kS + kRebootConfirmTimeoutUs));
}

}  // namespace
