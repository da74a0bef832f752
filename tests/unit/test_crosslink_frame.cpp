// The crosslink frames (firmware/comms/crosslink_frame, docs/formats/
// crosslink.md): the golden vector of every message type (bytes and HMAC tags
// computed apart, from the document, with Python's struct and hmac modules:
// the script is in the document's appendix), round trips at the bounds, the
// quantisation of the state share, every rejection reason counted once with
// the window unchanged, the replay window (in order, out of order, duplicate,
// too old, sender and receiver reboots), truncation at every length and every
// bit flip refused. The code under test is built with ASan/UBSan here
// (CMakeLists_xlink.cmake): each truncated frame sits in a buffer of exactly
// its length, so any read past it fails the test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "firmware/comms/crosslink_frame.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/core/hmac.hpp"
#include "support/hex.hpp"
#include "support/test_key.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Status;
using swarmsat::test::hex;
using swarmsat::test::unhex;
using Bytes = std::vector<uint8_t>;

constexpr uint8_t kLittlefoot = 0x3A, kPetrie = 0x3B, kCera = 0x3C;

// The crosslink key derived from the test key, 32 bytes.
struct Key {
  uint8_t k[kDerivedKeySize] = {};
  Key() { (void)derive_crosslink_key(swarmsat::test::kTestKeyRef, k); }  // checked by KeyDerivationGolden
  KeyRef ref() const { return {k, sizeof(k)}; }
};
const KeyRef kKey = [] {
  static const Key key;
  return key.ref();
}();

// ------------------------------------------------------------ golden frames
// docs/formats/crosslink.md, "Golden vectors": header | payload | tag.

const char* kXlinkKeyHex =
    "09 A2 89 30 38 6D 24 E3 D3 A2 DF 67 3F 7A 7B 50 54 45 5D EE 4D 3E 38 2F 12 44 7B 24 4C E7 43 F4";

const char* kStateShareHex =
    "01 01 00 3A FF 00 00 00 07 00 00 00 2A"
    "01 45 F6 80 B0 00 16 F2 16 3E DC 70 FA 8A FF FA 38 67 FA A4 54 5E FC 83 B0 D5 2C 33 47 71 06 72 13 88"
    "00 B4 00 D2 00 96 00 5F 00 78 00 50 25 1C 12 C0 00"
    "08 40 1C F2 6B A4 15 98 E1 58 C3 B5 08 F7 B2 B7";
const char* kScheduleHex =
    "01 02 01 3A FF 00 00 00 07 00 00 00 2B"
    "3A 3B 00 00 00 0C 01 45 F6 81 9A 60 00 FA 04 02 3B 3C"
    "C0 4B 69 9E 38 69 44 9C DC EB 60 63 94 72 14 1F";
const char* kRelayHex =
    "01 03 00 3B 3A 00 00 00 05 00 00 03 E8"
    "3C 01 01 00 00 00 03 00 00 00 11 FF 3C 00 11 22 33 44 55 66 77"
    "B5 76 C4 15 FE 17 FC 55 A4 8E DD 1E 8F D1 71 94";
const char* kAckHex =
    "01 04 00 3B 3A 00 00 00 05 00 00 03 E9"
    "01 00 00 00 07 00 00 00 2A 00 00 00 05"
    "9B 36 63 B4 B4 8C 22 E8 2C 0D 82 3A B5 E6 E0 22";
const char* kBulkHex =
    "01 05 01 3C 3A 00 00 00 02 00 00 00 00"
    "00 01 00 02 02 00 00 01 AA 00 00 03 E8 00 01 02 03 04 05 06 07 08 09 0A 0B 0C 0D 0E 0F"
    "86 73 8B D5 EA E5 53 D3 63 3D AF 02 9D BF E0 31";
const char* kCalibrationHex =
    "01 06 00 3C FF 00 00 00 02 00 00 00 01"
    "3A 0A 02 01 45 F6 82 84 C0 00 00 04 D2 FF FF 57 36 00 32 00 78 C1 80 00 F0"
    "81 89 54 D7 57 ED 0D 70 A6 4F BA 1B ED 04 57 9A";

CrosslinkHeader header(CrosslinkType t, uint8_t src, uint8_t dst, uint64_t seq, uint8_t flags = 0) {
  CrosslinkHeader h;
  h.type = t;
  h.flags = flags;
  h.source = src;
  h.destination = dst;
  h.sequence = seq;
  return h;
}

StateShare golden_state() {
  StateShare s;
  s.gps_ms = 1400000000000ull;
  const int32_t r[3] = {384964158, -596575606, -378777};   // the thesis' Table 9 S/C 1, cm
  const int32_t v[3] = {-89893794, -58478379, 741558129};  // its velocity, 1e-5 m/s
  const uint16_t sg[8] = {180, 210, 150, 95, 120, 80, 9500, 4800};
  for (int i = 0; i < 3; ++i) {
    s.pos_cm[i] = r[i];
    s.vel[i] = v[i];
  }
  for (int i = 0; i < 8; ++i) s.sigma[i] = sg[i];
  s.drag_b = 1650;
  s.srp_c = 5000;
  return s;
}

CrosslinkFrame golden_state_frame() {
  CrosslinkFrame f;
  f.header = header(CrosslinkType::state_share, kLittlefoot, kCrosslinkBroadcast, crosslink_sequence(7, 42));
  f.message.state = golden_state();
  return f;
}

RangingSchedule golden_schedule() {
  RangingSchedule s;
  s.leader = kLittlefoot;
  s.next_leader = kPetrie;  // hands over after this schedule
  s.schedule_seq = 12;
  s.start_gps_ms = 1400000060000ull;
  s.slot_ms = 250;
  s.rounds = 4;
  s.count = 2;
  s.peers[0] = kPetrie;
  s.peers[1] = kCera;
  return s;
}

CrosslinkFrame golden_schedule_frame() {
  CrosslinkFrame f;
  f.header = header(CrosslinkType::ranging_schedule, kLittlefoot, kCrosslinkBroadcast,
                    crosslink_sequence(7, 43), kCrosslinkAckRequested);
  f.message.set(golden_schedule());
  return f;
}

CrosslinkFrame golden_relay_frame() {
  CrosslinkFrame f;
  f.header = header(CrosslinkType::relay, kPetrie, kLittlefoot, crosslink_sequence(5, 1000));
  RelayMessage r;
  r.origin = kCera;
  r.hop_limit = 1;
  r.kind = 1;
  r.message_id = crosslink_sequence(3, 17);
  const Bytes p = unhex("FF 3C 00 11 22 33 44 55 66 77");
  r.length = static_cast<uint8_t>(p.size());
  std::memcpy(r.payload, p.data(), p.size());
  f.message.set(r);
  return f;
}

CrosslinkFrame golden_ack_frame() {
  CrosslinkFrame f;
  f.header = header(CrosslinkType::ack, kPetrie, kLittlefoot, crosslink_sequence(5, 1001));
  f.message.set(CrosslinkAck{CrosslinkType::state_share, crosslink_sequence(7, 42), 0x00000005});
  return f;
}

CrosslinkFrame golden_bulk_frame() {
  CrosslinkFrame f;
  f.header =
      header(CrosslinkType::bulk, kCera, kLittlefoot, crosslink_sequence(2, 0), kCrosslinkAckRequested);
  BulkChunk b;
  b.transfer_id = 0x00010002;
  b.kind = 2;
  b.offset = 426;
  b.total = 1000;
  b.length = 16;
  for (uint8_t i = 0; i < 16; ++i) b.data[i] = i;
  f.message.set(b);
  return f;
}

RangeCalibration golden_calibration() {
  RangeCalibration c;
  c.peer = kLittlefoot;
  c.sf = 10;
  c.bw = kRangingBw1625;
  c.gps_ms = 1400000120000ull;
  c.scale_ppb = 1234;
  c.offset_mm = -43210;
  c.sigma_scale = 50;
  c.sigma_offset = 120;
  c.correlation = -16000;
  c.samples = 240;
  return c;
}

CrosslinkFrame golden_calibration_frame() {
  CrosslinkFrame f;
  f.header = header(CrosslinkType::range_calibration, kCera, kCrosslinkBroadcast, crosslink_sequence(2, 1));
  f.message.set(golden_calibration());
  return f;
}

struct Golden {
  const char* name;
  const char* hex;
  std::function<CrosslinkFrame()> make;
  uint8_t receiver;  // a satellite the frame is for
};
const std::vector<Golden>& goldens() {
  static const std::vector<Golden> g = {
      {"state_share", kStateShareHex, golden_state_frame, kPetrie},
      {"ranging_schedule", kScheduleHex, golden_schedule_frame, kCera},
      {"relay", kRelayHex, golden_relay_frame, kLittlefoot},
      {"ack", kAckHex, golden_ack_frame, kLittlefoot},
      {"bulk", kBulkHex, golden_bulk_frame, kLittlefoot},
      {"range_calibration", kCalibrationHex, golden_calibration_frame, kPetrie},
  };
  return g;
}

Bytes encode(const CrosslinkFrame& f, KeyRef key = kKey) {
  Bytes out(kCrosslinkMaxFrame);
  const auto r = encode_crosslink(f, key, out.data(), out.size());
  EXPECT_TRUE(r.ok()) << hal::to_string(r.status());
  out.resize(r.value_or(0));
  return out;
}

// Re-signs raw bytes (header and payload as given, the last 16 replaced).
Bytes resign(Bytes b, KeyRef key = kKey) {
  EXPECT_GE(b.size(), kFrameTagSize);
  EXPECT_EQ(append_frame_tag(key, b.data(), b.size() - kFrameTagSize), Status::ok);
  return b;
}

// The bytes of a frame re-encoded from what was decoded.
Bytes reencode(const CrosslinkFrame& f) { return encode(f); }

// ------------------------------------------------------------------ layout

TEST(CrosslinkFrame, SizesAsDocumented) {
  EXPECT_EQ(kCrosslinkHeaderSize, 13u);
  EXPECT_EQ(kCrosslinkOverhead, 29u);
  EXPECT_EQ(kCrosslinkMaxPayload, 226u);
  EXPECT_EQ(kStateShareSize, 51u);
  EXPECT_EQ(kScheduleFixedSize + kScheduleMaxPeers, 48u);
  EXPECT_EQ(kRelayMaxPayload, 215u);
  EXPECT_EQ(kAckPayloadSize, 13u);
  EXPECT_EQ(kBulkMaxChunk, 213u);
  EXPECT_EQ(kRangeCalibrationSize, 25u);
  // The receiver's RAM: 16 peers of 24 bytes.
  EXPECT_LE(sizeof(ReplayTable), 16u * 24u);
  EXPECT_LE(sizeof(CrosslinkMessage), 240u);
}

TEST(CrosslinkFrame, KeyDerivationGoldenAndSeparation) {
  EXPECT_EQ(Bytes(kKey.data, kKey.data + kKey.len), unhex(kXlinkKeyHex));
  uint8_t other[32];
  derive_downlink_key(swarmsat::test::kTestKeyRef, other);
  EXPECT_NE(Bytes(other, other + 32), unhex(kXlinkKeyHex));
  derive_ack_key(swarmsat::test::kTestKeyRef, other);
  EXPECT_NE(Bytes(other, other + 32), unhex(kXlinkKeyHex));
  // A short swarm key derives nothing (a 32-byte result would pass every
  // later length check).
  uint8_t k[32];
  std::memset(k, 0xAA, sizeof(k));
  EXPECT_EQ(derive_crosslink_key({swarmsat::test::kTestKey, 15}, k), Status::invalid_argument);
  EXPECT_EQ(Bytes(k, k + 32), Bytes(32, 0));
  EXPECT_EQ(derive_crosslink_key({nullptr, 32}, k), Status::invalid_argument);
}

// --------------------------------------------------------------- goldens

TEST(CrosslinkFrame, GoldenVectorsEncodeDecodeAndReceive) {
  for (const Golden& g : goldens()) {
    SCOPED_TRACE(g.name);
    const CrosslinkFrame f = g.make();
    const Bytes want = unhex(g.hex);
    const Bytes got = encode(f);
    EXPECT_EQ(hex(got.data(), got.size(), " "), hex(want.data(), want.size(), " "));
    CrosslinkFrame d;
    const CrosslinkVerdict v = decode_crosslink(want.data(), want.size(), kKey, d);
    ASSERT_TRUE(v.accepted) << to_string(v.reason);
    EXPECT_EQ(reencode(d), want);
    EXPECT_EQ(d.header.type, f.header.type);
    EXPECT_EQ(d.header.sequence, f.header.sequence);
    CrosslinkReceiver rx(kKey, g.receiver);
    CrosslinkFrame r;
    const CrosslinkVerdict w = rx.receive(want.data(), want.size(), r);
    ASSERT_TRUE(w.accepted) << to_string(w.reason);
    EXPECT_TRUE(w.authentic);
    EXPECT_TRUE(w.new_epoch);  // the peer's first frame
    EXPECT_EQ(reencode(r), want);
    EXPECT_EQ(rx.counters().accepted, 1u);
    EXPECT_EQ(rx.counters().rejected, 0u);
  }
}

TEST(CrosslinkFrame, GoldenFieldsDecoded) {
  CrosslinkFrame d;
  Bytes b = unhex(kStateShareHex);
  ASSERT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  EXPECT_EQ(d.header.source, kLittlefoot);
  EXPECT_EQ(d.header.destination, kCrosslinkBroadcast);
  EXPECT_EQ(sequence_epoch(d.header.sequence), 7u);
  EXPECT_EQ(sequence_counter(d.header.sequence), 42u);
  EXPECT_EQ(d.message.state.gps_ms, 1400000000000ull);
  EXPECT_EQ(d.message.state.pos_cm[1], -596575606);
  EXPECT_EQ(d.message.state.vel[2], 741558129);
  EXPECT_EQ(d.message.state.srp_c, 5000);
  EXPECT_EQ(d.message.state.sigma[6], 9500);
  const StateEstimate e = dequantise_state(d.message.state);
  EXPECT_NEAR(std::sqrt(e.r_m[0] * e.r_m[0] + e.r_m[1] * e.r_m[1] + e.r_m[2] * e.r_m[2]), 7100e3, 1);

  b = unhex(kScheduleHex);
  ASSERT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  EXPECT_EQ(d.header.flags, kCrosslinkAckRequested);
  EXPECT_EQ(d.message.schedule.next_leader, kPetrie);
  EXPECT_EQ(d.message.schedule.count, 2);
  EXPECT_EQ(d.message.schedule.peers[1], kCera);
  EXPECT_EQ(d.message.schedule.slot_ms, 250);

  b = unhex(kRelayHex);
  ASSERT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  EXPECT_EQ(d.message.relay.origin, kCera);
  EXPECT_EQ(d.message.relay.message_id, crosslink_sequence(3, 17));
  EXPECT_EQ(d.message.relay.length, 10);
  EXPECT_EQ(d.message.relay.payload[0], 0xFF);

  b = unhex(kAckHex);
  ASSERT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  EXPECT_EQ(d.message.ack.acked_type, CrosslinkType::state_share);
  EXPECT_EQ(d.message.ack.acked_sequence, crosslink_sequence(7, 42));
  EXPECT_EQ(d.message.ack.received, 5u);

  b = unhex(kBulkHex);
  ASSERT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  EXPECT_EQ(d.message.bulk.offset, 426u);
  EXPECT_EQ(d.message.bulk.total, 1000u);
  EXPECT_EQ(d.message.bulk.length, 16);
  EXPECT_EQ(d.message.bulk.data[15], 15);

  b = unhex(kCalibrationHex);
  ASSERT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  const RangeCalibrationSi c = dequantise_calibration(d.message.calibration);
  EXPECT_DOUBLE_EQ(c.a, 1.000001234);
  EXPECT_DOUBLE_EQ(c.b_m, -43.21);
  EXPECT_NEAR(c.rho, -16000.0 / 32767, 1e-15);
  EXPECT_EQ(c.samples, 240);
}

// ------------------------------------------------------------ round trips

void expect_round_trip(const CrosslinkFrame& f, uint8_t receiver) {
  const Bytes b = encode(f);
  ASSERT_FALSE(b.empty());
  ASSERT_LE(b.size(), kCrosslinkMaxFrame);
  CrosslinkReceiver rx(kKey, receiver);
  CrosslinkFrame d;
  const CrosslinkVerdict v = rx.receive(b.data(), b.size(), d);
  ASSERT_TRUE(v.accepted) << to_string(v.reason);
  EXPECT_EQ(reencode(d), b);
}

TEST(CrosslinkFrame, RoundTripsAtTheBounds) {
  // State share: the orbit bounds and the integer extremes that pass them.
  CrosslinkFrame f = golden_state_frame();
  StateShare& s = f.message.state;
  s.pos_cm[0] = 630000000;  // exactly 6300 km
  s.pos_cm[1] = s.pos_cm[2] = 0;
  s.vel[0] = 1200000000;  // exactly 12 km/s
  s.vel[1] = s.vel[2] = 0;
  s.drag_b = 0xFFFF;
  s.srp_c = -32768;
  for (uint16_t& x : s.sigma) x = 1;
  s.flags = kStateFlagsDefined;
  s.gps_ms = kCrosslinkGpsMsMin;
  expect_round_trip(f, kPetrie);
  s.pos_cm[0] = 2000000000;  // exactly 20 000 km
  for (uint16_t& x : s.sigma) x = kStateSigmaSaturated;
  s.gps_ms = kCrosslinkGpsMsEnd - 1;
  expect_round_trip(f, kPetrie);

  // A schedule of 32 peers (the most), every slot bound.
  f = golden_schedule_frame();
  RangingSchedule& r = f.message.schedule;
  r.count = kScheduleMaxPeers;
  for (uint8_t i = 0; i < kScheduleMaxPeers; ++i) r.peers[i] = static_cast<uint8_t>(0x40 + i);
  r.slot_ms = kScheduleMaxSlotMs;
  r.rounds = 255;
  r.schedule_seq = 0xFFFFFFFF;
  expect_round_trip(f, kCera);
  EXPECT_EQ(encode(f).size(), kCrosslinkOverhead + 48);
  r.count = 1;
  r.slot_ms = kScheduleMinSlotMs;
  r.rounds = 1;
  r.next_leader = r.leader;  // no handover
  expect_round_trip(f, kCera);

  // The longest relay and bulk chunk fill one 255-byte packet exactly.
  f = golden_relay_frame();
  f.message.relay.length = kRelayMaxPayload;
  f.message.relay.hop_limit = kRelayMaxHops;
  for (size_t i = 0; i < kRelayMaxPayload; ++i) f.message.relay.payload[i] = static_cast<uint8_t>(i * 7);
  expect_round_trip(f, kLittlefoot);
  EXPECT_EQ(encode(f).size(), kCrosslinkMaxFrame);
  f.message.relay.length = 1;
  f.message.relay.hop_limit = 0;
  f.header.destination = kCrosslinkBroadcast;  // "whoever sees the ground next"
  expect_round_trip(f, kCera);

  f = golden_bulk_frame();
  BulkChunk& b = f.message.bulk;
  b.length = kBulkMaxChunk;
  b.total = kBulkMaxTotal;
  b.offset = kBulkMaxTotal - kBulkMaxChunk;  // the last chunk of the largest transfer
  expect_round_trip(f, kLittlefoot);
  EXPECT_EQ(encode(f).size(), kCrosslinkMaxFrame);
  b.length = 1;
  b.total = 1;
  b.offset = 0;
  expect_round_trip(f, kLittlefoot);

  // Acks of every type but ack, any bitmap.
  f = golden_ack_frame();
  for (uint8_t t : {1, 2, 3, 5, 6}) {
    f.message.ack.acked_type = static_cast<CrosslinkType>(t);
    f.message.ack.received = 0xFFFFFFFF;
    f.message.ack.acked_sequence = ~uint64_t{0};
    expect_round_trip(f, kLittlefoot);
  }

  // Calibration extremes; peer 0xFF = this unit alone.
  f = golden_calibration_frame();
  RangeCalibration& c = f.message.calibration;
  c.peer = kCrosslinkBroadcast;
  c.sf = 5;
  c.bw = kRangingBw406;
  c.scale_ppb = -kCalMaxScalePpb;
  c.offset_mm = kCalMaxOffsetMm;
  c.correlation = 32766;
  c.samples = 2;
  c.sigma_scale = c.sigma_offset = 1;
  expect_round_trip(f, kPetrie);
  c.correlation = -32766;
  c.sf = 10;
  c.bw = kRangingBw812;
  expect_round_trip(f, kPetrie);
}

// -------------------------------------------------------- quantisation

TEST(CrosslinkFrame, StateQuantisationWithinHalfAStep) {
  StateEstimate e;
  e.gps_ms = 1400000000000ull;
  const double r[3] = {3849641.578128, -5965756.060445, -3787.771949};
  const double v[3] = {-898.937943, -584.783786, 7415.581285};
  for (int i = 0; i < 3; ++i) {
    e.r_m[i] = r[i];
    e.v_mps[i] = v[i];
  }
  e.drag_b = 0.0165432;
  e.srp_c = -4.44e-8;
  const double sigma[8] = {1.8, 2.1, 1.5, 0.0095, 0.012, 0.008, 0.0095, 4.8e-8};
  for (int i = 0; i < 8; ++i) e.sigma[i] = sigma[i];
  const auto q = quantise_state(e);
  ASSERT_TRUE(q.ok());
  const StateEstimate d = dequantise_state(q.value());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::fabs(d.r_m[i] - e.r_m[i]), 0.005 + 1e-9);      // 1 cm steps
    EXPECT_LE(std::fabs(d.v_mps[i] - e.v_mps[i]), 5e-6 + 1e-12);  // 10 um/s steps
  }
  EXPECT_LE(std::fabs(d.drag_b - e.drag_b), 5e-6 + 1e-15);
  EXPECT_LE(std::fabs(d.srp_c - e.srp_c), 5e-12 + 1e-20);
  for (int i = 0; i < 8; ++i) {
    EXPECT_GE(d.sigma[i], e.sigma[i] * (1 - 1e-12)) << i;                      // never better than the filter
    EXPECT_LE(d.sigma[i], e.sigma[i] + kStateSigmaUnit[i] * (1 + 1e-9)) << i;  // by at most one step
  }
  EXPECT_EQ(q.value().pos_cm[0], 384964158);
  EXPECT_EQ(q.value().vel[1], -58478379);
  // Tiny sigmas take one step, huge ones saturate.
  e.sigma[0] = 0;
  e.sigma[3] = 1e3;
  const auto t = quantise_state(e);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t.value().sigma[0], 1);
  EXPECT_EQ(t.value().sigma[3], kStateSigmaSaturated);
}

TEST(CrosslinkFrame, DecodedStatesAndCalibrationsQuantiseBackToThemselves) {
  // What a teammate decodes, quantised again, is the same message: the
  // sender may keep the decoded state as "what the team believes".
  StateShare s = golden_state();
  for (uint16_t code : {1, 3, 7, 180, 9999, 65534, 65535}) {
    for (uint16_t& x : s.sigma) x = code;
    const auto q = quantise_state(dequantise_state(s));
    ASSERT_TRUE(q.ok());
    for (int i = 0; i < 8; ++i) EXPECT_EQ(q.value().sigma[i], code) << i;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(q.value().pos_cm[i], s.pos_cm[i]);
      EXPECT_EQ(q.value().vel[i], s.vel[i]);
    }
    EXPECT_EQ(q.value().srp_c, s.srp_c);
    EXPECT_EQ(q.value().drag_b, s.drag_b);
  }
  const RangeCalibration c = golden_calibration();
  const auto q = quantise_calibration(dequantise_calibration(c));
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q.value().scale_ppb, c.scale_ppb);
  EXPECT_EQ(q.value().offset_mm, c.offset_mm);
  EXPECT_EQ(q.value().sigma_scale, c.sigma_scale);
  EXPECT_EQ(q.value().sigma_offset, c.sigma_offset);
  EXPECT_EQ(q.value().correlation, c.correlation);
}

TEST(CrosslinkFrame, StateQuantisationRefusesWhatCannotBeSent) {
  StateEstimate e;
  e.gps_ms = 1400000000000ull;
  e.r_m[0] = 7000e3;
  e.v_mps[1] = 7500;
  ASSERT_TRUE(quantise_state(e).ok());
  auto bad = [&](auto change) {
    StateEstimate x = e;
    change(x);
    return quantise_state(x).status() == Status::invalid_argument;
  };
  EXPECT_TRUE(bad([](StateEstimate& x) { x.r_m[2] = NAN; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.v_mps[0] = INFINITY; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.r_m[0] = 6000e3; }));   // inside the Earth
  EXPECT_TRUE(bad([](StateEstimate& x) { x.r_m[0] = 2.2e7; }));    // past an int32 of cm
  EXPECT_TRUE(bad([](StateEstimate& x) { x.v_mps[1] = 12001; }));  // faster than any orbit here
  EXPECT_TRUE(bad([](StateEstimate& x) { x.drag_b = -1e-5; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.drag_b = 0.7; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.srp_c = 3.3e-7; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.sigma[5] = -1; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.sigma[7] = NAN; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.gps_ms = kCrosslinkGpsMsMin - 1; }));
  EXPECT_TRUE(bad([](StateEstimate& x) { x.flags = 0x04; }));
}

TEST(CrosslinkFrame, CalibrationQuantisation) {
  RangeCalibrationSi si;
  si.peer = kPetrie;
  si.sf = 10;
  si.bw = kRangingBw1625;
  si.gps_ms = 1400000120000ull;
  si.a = 1.000001234;
  si.b_m = -43.2104;
  si.sigma_a = 4.99e-7;
  si.sigma_b_m = 1.195;
  si.rho = -0.4883;
  si.samples = 240;
  const auto q = quantise_calibration(si);
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q.value().scale_ppb, 1234);
  EXPECT_EQ(q.value().offset_mm, -43210);
  EXPECT_EQ(q.value().sigma_scale, 50);    // 4.99e-7 rounded up to 5.0e-7
  EXPECT_EQ(q.value().sigma_offset, 120);  // 1.195 m up to 1.20 m
  EXPECT_EQ(q.value().correlation, -16000);
  const RangeCalibrationSi d = dequantise_calibration(q.value());
  EXPECT_NEAR(d.a, si.a, 5e-10);
  EXPECT_NEAR(d.b_m, si.b_m, 5e-4);
  RangeCalibrationSi x = si;
  x.rho = 1.0;
  EXPECT_FALSE(quantise_calibration(x).ok());  // |rho| < 1
  x = si;
  x.a = 1.2;
  EXPECT_FALSE(quantise_calibration(x).ok());
  x = si;
  x.b_m = NAN;
  EXPECT_FALSE(quantise_calibration(x).ok());
  x = si;
  x.samples = 1;
  EXPECT_FALSE(quantise_calibration(x).ok());
  x = si;
  x.sf = 11;
  EXPECT_FALSE(quantise_calibration(x).ok());
}

// ---------------------------------------------------------------- encoder

TEST(CrosslinkFrame, EncoderRefusesBrokenHeadersAndMessages) {
  auto refused = [](auto change, Status want = Status::invalid_argument) {
    CrosslinkFrame f = golden_ack_frame();
    change(f);
    uint8_t out[kCrosslinkMaxFrame];
    std::memset(out, 0x5A, sizeof(out));
    const auto r = encode_crosslink(f, kKey, out, sizeof(out));
    bool untouched = true;
    for (uint8_t b : out) untouched = untouched && b == 0x5A;
    return r.status() == want && untouched;
  };
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.version = 2; }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.type = static_cast<CrosslinkType>(7); }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.type = static_cast<CrosslinkType>(0); }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.flags = 0x02; }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.source = 0; }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.source = kCrosslinkBroadcast; }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.destination = 0; }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.destination = f.header.source; }));
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.header.destination = kCrosslinkBroadcast; }));  // an ack
  EXPECT_TRUE(refused([](CrosslinkFrame& f) { f.message.ack.acked_type = CrosslinkType::ack; }));
  // Short key; too little room.
  CrosslinkFrame f = golden_ack_frame();
  uint8_t out[kCrosslinkMaxFrame];
  EXPECT_EQ(encode_crosslink(f, {kKey.data, 15}, out, sizeof(out)).status(), Status::invalid_argument);
  EXPECT_EQ(encode_crosslink(f, kKey, out, 41).status(), Status::overflow);
  EXPECT_EQ(encode_crosslink(f, kKey, nullptr, 255).status(), Status::overflow);
  EXPECT_TRUE(encode_crosslink(f, kKey, out, 42).ok());

  // Each type's encoder refuses what its decoder would refuse.
  StateShare s = golden_state();
  s.sigma[2] = 0;
  EXPECT_EQ(encode_state_share(s, out, sizeof(out)).status(), Status::invalid_argument);
  EXPECT_EQ(encode_state_share(golden_state(), out, 50).status(), Status::overflow);
  RangingSchedule r = golden_schedule();
  r.count = 0;
  EXPECT_EQ(encode_ranging_schedule(r, out, sizeof(out)).status(), Status::invalid_argument);
  r = golden_schedule();
  r.count = kScheduleMaxPeers + 1;
  EXPECT_EQ(encode_ranging_schedule(r, out, sizeof(out)).status(), Status::invalid_argument);
  RelayMessage m;
  m.origin = kCera;
  m.length = 0;
  EXPECT_EQ(encode_relay(m, out, sizeof(out)).status(), Status::invalid_argument);
  m.length = kRelayMaxPayload + 1;
  EXPECT_EQ(encode_relay(m, out, sizeof(out)).status(), Status::invalid_argument);
  BulkChunk b;
  b.total = 10;
  b.offset = 5;
  b.length = 6;
  EXPECT_EQ(encode_bulk(b, out, sizeof(out)).status(), Status::invalid_argument);
  b.length = 5;
  EXPECT_TRUE(encode_bulk(b, out, sizeof(out)).ok());
  RangeCalibration c = golden_calibration();
  c.samples = 1;
  EXPECT_EQ(encode_range_calibration(c, out, sizeof(out)).status(), Status::invalid_argument);
}

// ------------------------------------------------------------- rejections

// A receiver, with a snapshot of everything a rejection must leave alone.
struct Rig {
  CrosslinkReceiver rx{kKey, kPetrie};
  CrosslinkVerdict receive(const Bytes& b) {
    CrosslinkFrame out;
    Bytes exact(b);  // exactly its length: ASan sees any overread
    return rx.receive(exact.empty() ? nullptr : exact.data(), exact.size(), out);
  }
};

// One rejection: that reason, counted once, nothing else changed.
void expect_rejected(const Bytes& b, CrosslinkReject want, bool authentic) {
  Rig rig;
  // A known peer first, so that the window is there to be left alone.
  const Bytes first = unhex(kStateShareHex);
  ASSERT_TRUE(rig.receive(first).accepted);
  const uint64_t top = rig.rx.peers().highest(kLittlefoot);
  const size_t peers = rig.rx.peers().peer_count();
  const CrosslinkVerdict v = rig.receive(b);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, want) << "got " << to_string(v.reason);
  EXPECT_EQ(v.authentic, authentic);
  EXPECT_FALSE(v.new_epoch);
  const CrosslinkCounters& c = rig.rx.counters();
  EXPECT_EQ(c.rejected, 1u);
  EXPECT_EQ(c.accepted, 1u);
  for (size_t i = 0; i < kCrosslinkRejectCount; ++i)
    EXPECT_EQ(c.by_reason[i], static_cast<CrosslinkReject>(i) == want ? 1u : 0u) << i;
  EXPECT_EQ(rig.rx.peers().highest(kLittlefoot), top);
  EXPECT_EQ(rig.rx.peers().peer_count(), peers);
}

// The bytes of a frame signed with the right key after `change`.
Bytes tampered(const char* golden_hex, const std::function<void(Bytes&)>& change) {
  Bytes b = unhex(golden_hex);
  change(b);
  return resign(b);
}

TEST(CrosslinkFrame, EveryRejectionReasonCountedOnce) {
  using R = CrosslinkReject;
  const Bytes golden = unhex(kStateShareHex);  // littlefoot -> broadcast, (7, 42)
  // bad_length: shorter than header + tag, longer than a packet, a payload
  // the type does not allow (state share 50, schedule count not the length).
  expect_rejected(Bytes(golden.begin(), golden.begin() + 28), R::bad_length, false);
  expect_rejected(Bytes(), R::bad_length, false);
  Bytes longer = golden;
  longer.resize(256, 0);
  expect_rejected(resign(longer), R::bad_length, false);
  Bytes b = golden;
  b.erase(b.begin() + 20);
  expect_rejected(resign(b), R::bad_length, false);
  expect_rejected(tampered(kScheduleHex, [](Bytes& x) { x[13 + 15] = 3; }), R::bad_length, false);
  b = unhex(kAckHex);
  b.insert(b.begin() + 20, 0);
  expect_rejected(resign(b), R::bad_length, false);
  // bad_version, unknown_type: refused before the tag, even when it is right.
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[0] = 2; }), R::bad_version, false);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[0] = 0; }), R::bad_version, false);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[1] = 7; }), R::unknown_type, false);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[1] = 0; }), R::unknown_type, false);
  // not_for_us: another satellite, nobody.
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[4] = kCera; }), R::not_for_us, false);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[4] = 0; }), R::not_for_us, false);
  // bad_source: ours (reflected), broadcast, nobody.
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[3] = kPetrie; }), R::bad_source, false);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[3] = 0xFF; }), R::bad_source, false);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[3] = 0; }), R::bad_source, false);
  // bad_tag: a bit of the tag, a bit of the payload, other keys.
  b = golden;
  b.back() ^= 1;
  expect_rejected(b, R::bad_tag, false);
  b = golden;
  b[30] ^= 0x10;
  expect_rejected(b, R::bad_tag, false);
  expect_rejected(resign(golden, swarmsat::test::kTestKeyRef), R::bad_tag, false);  // the swarm key itself
  uint8_t dk[32];
  derive_downlink_key(swarmsat::test::kTestKeyRef, dk);
  expect_rejected(resign(golden, {dk, 32}), R::bad_tag, false);
  // replay: the same frame again; too_old: 64 behind the newest.
  expect_rejected(golden, R::replay, true);
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[8] = 6; }), R::too_old, true);  // boot 6
  // out_of_range (authentic): a header flag this version does not define,
  // and a field of each type.
  expect_rejected(tampered(kStateShareHex, [](Bytes& x) { x[2] = 0x80, x[12] = 43; }), R::out_of_range, true);
}

// Out-of-range fields of every type, each re-signed (so only the field is
// wrong) and sent from a fresh sequence.
TEST(CrosslinkFrame, OutOfRangeFieldsOfEveryType) {
  using R = CrosslinkReject;
  struct Case {
    const char* what;
    const char* golden;
    std::function<void(Bytes&)> change;
  };
  constexpr size_t P = kCrosslinkHeaderSize;  // payload offset
  const std::vector<Case> cases = {
      {"state: epoch before 2024", kStateShareHex, [](Bytes& x) { x[P + 1] = 0x40; }},
      {"state: epoch 2100 or later", kStateShareHex, [](Bytes& x) { x[P] = 0x04; }},
      {"state: inside the Earth", kStateShareHex,
       [](Bytes& x) { x[P + 6] = 0, x[P + 10] = 0, x[P + 14] = 0; }},
      {"state: beyond 20000 km", kStateShareHex, [](Bytes& x) { x[P + 6] = 0x7F, x[P + 10] = 0x80; }},
      {"state: faster than 12 km/s", kStateShareHex, [](Bytes& x) { x[P + 26] = 0x60; }},
      {"state: a zero sigma", kStateShareHex, [](Bytes& x) { x[P + 34] = 0, x[P + 35] = 0; }},
      {"state: reserved flag", kStateShareHex, [](Bytes& x) { x[P + 50] = 0x04; }},
      {"schedule: leader 0", kScheduleHex, [](Bytes& x) { x[P] = 0; }},
      {"schedule: next leader broadcast", kScheduleHex, [](Bytes& x) { x[P + 1] = 0xFF; }},
      {"schedule: slot 9 ms", kScheduleHex, [](Bytes& x) { x[P + 12] = 0, x[P + 13] = 9; }},
      {"schedule: slot 60001 ms", kScheduleHex, [](Bytes& x) { x[P + 12] = 0xEA, x[P + 13] = 0x61; }},
      {"schedule: no rounds", kScheduleHex, [](Bytes& x) { x[P + 14] = 0; }},
      {"schedule: peer twice", kScheduleHex, [](Bytes& x) { x[P + 17] = kPetrie; }},
      {"schedule: the leader listed", kScheduleHex, [](Bytes& x) { x[P + 17] = kLittlefoot; }},
      {"schedule: peer broadcast", kScheduleHex, [](Bytes& x) { x[P + 16] = 0xFF; }},
      {"schedule: start before 2024", kScheduleHex, [](Bytes& x) { x[P + 7] = 0; }},
      {"relay: origin 0", kRelayHex, [](Bytes& x) { x[P] = 0; }},
      {"relay: 8 hops", kRelayHex, [](Bytes& x) { x[P + 1] = 8; }},
      {"ack: of an ack", kAckHex, [](Bytes& x) { x[P] = 4; }},
      {"ack: of type 0", kAckHex, [](Bytes& x) { x[P] = 0; }},
      {"ack: of type 9", kAckHex, [](Bytes& x) { x[P] = 9; }},
      {"ack: to broadcast", kAckHex, [](Bytes& x) { x[4] = 0xFF; }},
      {"bulk: past the total", kBulkHex, [](Bytes& x) { x[P + 7] = 0x03, x[P + 8] = 0xE0; }},  // 992 + 16
      {"bulk: total 0", kBulkHex, [](Bytes& x) { x[P + 11] = 0, x[P + 12] = 0; }},
      {"bulk: total over 16 MiB", kBulkHex,
       [](Bytes& x) { x[P + 9] = 0x01, x[P + 10] = 0x00, x[P + 11] = 0x00, x[P + 12] = 0x01; }},
      {"calibration: peer 0", kCalibrationHex, [](Bytes& x) { x[P] = 0; }},
      {"calibration: sf 4", kCalibrationHex, [](Bytes& x) { x[P + 1] = 4; }},
      {"calibration: sf 11", kCalibrationHex, [](Bytes& x) { x[P + 1] = 11; }},
      {"calibration: bw 3", kCalibrationHex, [](Bytes& x) { x[P + 2] = 3; }},
      {"calibration: |a - 1| > 10 %", kCalibrationHex, [](Bytes& x) { x[P + 9] = 0x10; }},
      {"calibration: |b| > 10 km", kCalibrationHex, [](Bytes& x) { x[P + 13] = 0xFE; }},
      {"calibration: sigma a 0", kCalibrationHex, [](Bytes& x) { x[P + 17] = 0, x[P + 18] = 0; }},
      {"calibration: sigma b 0", kCalibrationHex, [](Bytes& x) { x[P + 19] = 0, x[P + 20] = 0; }},
      {"calibration: rho -1", kCalibrationHex, [](Bytes& x) { x[P + 21] = 0x80, x[P + 22] = 0x01; }},
      {"calibration: rho -32768", kCalibrationHex, [](Bytes& x) { x[P + 21] = 0x80, x[P + 22] = 0x00; }},
      {"calibration: one sample", kCalibrationHex, [](Bytes& x) { x[P + 23] = 0, x[P + 24] = 1; }},
      {"header: reserved flag", kRelayHex, [](Bytes& x) { x[2] = 0x02; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Bytes b = tampered(c.golden, c.change);
    CrosslinkFrame d;
    const CrosslinkVerdict s = decode_crosslink(b.data(), b.size(), kKey, d);
    EXPECT_FALSE(s.accepted);
    EXPECT_EQ(s.reason, R::out_of_range) << to_string(s.reason);
    EXPECT_TRUE(s.authentic);
    // The receiver it is meant for counts it, and its window does not move:
    // the good frame with the same sequence is still accepted afterwards.
    const uint8_t own = b[4] != kCrosslinkBroadcast ? b[4] : b[3] == kPetrie ? kLittlefoot : kPetrie;
    CrosslinkReceiver rx(kKey, own);
    const CrosslinkVerdict v = rx.receive(b.data(), b.size(), d);
    EXPECT_EQ(v.reason, R::out_of_range) << to_string(v.reason);
    EXPECT_EQ(rx.counters().of(R::out_of_range), 1u);
    EXPECT_FALSE(rx.peers().knows(b[3]));
    const Bytes good = unhex(c.golden);
    if (good[4] == b[4]) {
      EXPECT_TRUE(rx.receive(good.data(), good.size(), d).accepted);
    }
  }
}

TEST(CrosslinkFrame, PeerTableFull) {
  CrosslinkReceiver rx(kKey, kPetrie);
  CrosslinkFrame f = golden_state_frame();
  CrosslinkFrame d;
  for (size_t i = 0; i < kCrosslinkMaxPeers; ++i) {
    f.header.source = static_cast<uint8_t>(0x50 + i);
    const Bytes b = encode(f);
    ASSERT_TRUE(rx.receive(b.data(), b.size(), d).accepted) << i;
  }
  EXPECT_EQ(rx.peers().peer_count(), kCrosslinkMaxPeers);
  f.header.source = 0x70;
  Bytes b = encode(f);
  CrosslinkVerdict v = rx.receive(b.data(), b.size(), d);
  EXPECT_EQ(v.reason, CrosslinkReject::peer_table_full);
  EXPECT_TRUE(v.authentic);
  EXPECT_EQ(rx.counters().of(CrosslinkReject::peer_table_full), 1u);
  EXPECT_FALSE(rx.peers().knows(0x70));
  // Known peers go on; a forgotten one frees its slot.
  f.header.source = 0x50;
  f.header.sequence += 1;
  b = encode(f);
  EXPECT_TRUE(rx.receive(b.data(), b.size(), d).accepted);
  rx.peers().forget(0x51);
  f.header.source = 0x70;
  b = encode(f);
  EXPECT_TRUE(rx.receive(b.data(), b.size(), d).accepted);
}

TEST(CrosslinkFrame, OwnIdThatIsNoSatelliteTakesNothing) {
  for (uint8_t own : {uint8_t{0}, uint8_t{0xFF}}) {
    CrosslinkReceiver rx(kKey, own);
    const Bytes b = unhex(kStateShareHex);  // broadcast
    CrosslinkFrame d;
    EXPECT_EQ(rx.receive(b.data(), b.size(), d).reason, CrosslinkReject::not_for_us);
  }
}

// ----------------------------------------------------------- replay window

// Frames from littlefoot to petrie numbered (epoch, counter).
Bytes numbered(uint32_t epoch, uint32_t counter, uint8_t src = kLittlefoot) {
  CrosslinkFrame f = golden_state_frame();
  f.header.source = src;
  f.header.sequence = crosslink_sequence(epoch, counter);
  return encode(f);
}

CrosslinkVerdict feed(CrosslinkReceiver& rx, const Bytes& b) {
  CrosslinkFrame d;
  return rx.receive(b.data(), b.size(), d);
}

TEST(CrosslinkReplay, InOrderWithGaps) {
  CrosslinkReceiver rx(kKey, kPetrie);
  EXPECT_TRUE(feed(rx, numbered(7, 0)).new_epoch);
  for (uint32_t c : {1u, 2u, 5u, 6u, 100u, 101u}) {  // losses leave gaps
    const CrosslinkVerdict v = feed(rx, numbered(7, c));
    EXPECT_TRUE(v.accepted) << c;
    EXPECT_FALSE(v.new_epoch) << c;
  }
  EXPECT_EQ(rx.peers().highest(kLittlefoot), crosslink_sequence(7, 101));
  EXPECT_EQ(rx.counters().accepted, 7u);
}

TEST(CrosslinkReplay, OutOfOrderWithinTheWindowDuplicateAndTooOld) {
  CrosslinkReceiver rx(kKey, kPetrie);
  ASSERT_TRUE(feed(rx, numbered(7, 100)).accepted);
  // Late arrivals (a resend of the same bytes, a frame sent ahead of a queued
  // one) within 63 behind the newest are taken once.
  EXPECT_TRUE(feed(rx, numbered(7, 98)).accepted);
  EXPECT_TRUE(feed(rx, numbered(7, 37)).accepted);                        // 63 behind: the window's last
  EXPECT_EQ(feed(rx, numbered(7, 36)).reason, CrosslinkReject::too_old);  // 64 behind
  EXPECT_EQ(feed(rx, numbered(7, 98)).reason, CrosslinkReject::replay);
  EXPECT_EQ(feed(rx, numbered(7, 100)).reason, CrosslinkReject::replay);
  EXPECT_EQ(feed(rx, numbered(7, 37)).reason, CrosslinkReject::replay);
  EXPECT_TRUE(feed(rx, numbered(7, 99)).accepted);
  // Moving ahead by 10 slides the window: 37 .. 46 fall out of it.
  ASSERT_TRUE(feed(rx, numbered(7, 110)).accepted);
  EXPECT_EQ(feed(rx, numbered(7, 46)).reason, CrosslinkReject::too_old);
  EXPECT_EQ(feed(rx, numbered(7, 98)).reason, CrosslinkReject::replay);  // still remembered
  EXPECT_TRUE(feed(rx, numbered(7, 47)).accepted);                       // 63 behind 110
  // A jump past the whole window forgets everything behind it.
  ASSERT_TRUE(feed(rx, numbered(7, 1000)).accepted);
  EXPECT_EQ(feed(rx, numbered(7, 999 - 63)).reason, CrosslinkReject::too_old);
  EXPECT_TRUE(feed(rx, numbered(7, 999)).accepted);
  const CrosslinkCounters& c = rx.counters();
  EXPECT_EQ(c.of(CrosslinkReject::replay), 4u);
  EXPECT_EQ(c.of(CrosslinkReject::too_old), 3u);
  // The ack's map: 999 accepted, 998 .. 969 not.
  EXPECT_EQ(rx.peers().received_before(kLittlefoot, crosslink_sequence(7, 1000)), 1u);
  EXPECT_EQ(rx.peers().received_before(kLittlefoot, crosslink_sequence(7, 1001)), 3u);
}

TEST(CrosslinkReplay, WindowsArePerPeer) {
  CrosslinkReceiver rx(kKey, kPetrie);
  ASSERT_TRUE(feed(rx, numbered(7, 500, kLittlefoot)).accepted);
  EXPECT_TRUE(feed(rx, numbered(7, 1, kCera)).accepted);  // cera's own numbering
  EXPECT_EQ(feed(rx, numbered(7, 1, kCera)).reason, CrosslinkReject::replay);
  EXPECT_TRUE(feed(rx, numbered(7, 499, kLittlefoot)).accepted);
  EXPECT_EQ(rx.peers().peer_count(), 2u);
}

TEST(CrosslinkReplay, ReceivedBeforeGivesTheAckBitmap) {
  CrosslinkReceiver rx(kKey, kPetrie);
  // A burst of bulk chunks 10 .. 25 with 12 and 20 lost.
  for (uint32_t c = 10; c <= 25; ++c)
    if (c != 12 && c != 20) {
      ASSERT_TRUE(feed(rx, numbered(4, c)).accepted);
    }
  const uint32_t m = rx.peers().received_before(kLittlefoot, crosslink_sequence(4, 25));
  // bit i = 24 - i: 24..21 set, 20 clear, 19..13 set, 12 clear, 11, 10 set.
  uint32_t want = 0;
  for (uint32_t i = 0; i < 32; ++i) {
    const uint32_t c = 24 - i;
    if (i <= 14 && c != 12 && c != 20) want |= 1u << i;
  }
  EXPECT_EQ(m, want);
  EXPECT_EQ(rx.peers().received_before(kCera, 5), 0u);  // unknown peer
  EXPECT_EQ(rx.peers().received_before(kLittlefoot, 0), 0u);
}

TEST(CrosslinkReplay, AfterTheSenderReboots) {
  CrosslinkReceiver rx(kKey, kPetrie);
  ASSERT_TRUE(feed(rx, numbered(7, 5000)).accepted);
  // Boot 8: the counter starts again at 0 under a higher epoch.
  CrosslinkSequencer seq(8);
  const auto s0 = seq.next();
  ASSERT_TRUE(s0.ok());
  EXPECT_EQ(s0.value(), crosslink_sequence(8, 0));
  const CrosslinkVerdict v = feed(rx, numbered(8, 0));
  EXPECT_TRUE(v.accepted);
  EXPECT_TRUE(v.new_epoch);  // the moment to persist the floor
  EXPECT_TRUE(feed(rx, numbered(8, 1)).accepted);
  // Everything of the previous boot is now behind the window.
  EXPECT_EQ(feed(rx, numbered(7, 5001)).reason, CrosslinkReject::too_old);
  EXPECT_EQ(feed(rx, numbered(7, 4999)).reason, CrosslinkReject::too_old);
  // A sender that lost its boot record (epoch back to 1) is refused until
  // it is forgotten by command.
  EXPECT_EQ(feed(rx, numbered(1, 0)).reason, CrosslinkReject::too_old);
  rx.peers().forget(kLittlefoot);
  EXPECT_TRUE(feed(rx, numbered(1, 1)).accepted);
}

TEST(CrosslinkReplay, AfterTheReceiverReboots) {
  const Bytes old7 = numbered(7, 10), now8 = numbered(8, 3), next8 = numbered(8, 4);
  {
    CrosslinkReceiver before(kKey, kPetrie);
    ASSERT_TRUE(feed(before, old7).accepted);
    const CrosslinkVerdict v = feed(before, now8);
    ASSERT_TRUE(v.accepted && v.new_epoch);  // persisted: littlefoot is at epoch 8
  }
  // Rebooted with the persisted floor: the old epoch is refused; the current
  // one is taken from its floor on.
  CrosslinkReceiver after(kKey, kPetrie);
  ASSERT_TRUE(after.peers().restore_epoch(kLittlefoot, 8));
  EXPECT_EQ(after.peers().highest(kLittlefoot), crosslink_sequence(8, 0));
  EXPECT_EQ(feed(after, old7).reason, CrosslinkReject::too_old);
  const CrosslinkVerdict v = feed(after, now8);  // the residual risk: within the epoch (doc)
  EXPECT_TRUE(v.accepted);
  EXPECT_FALSE(v.new_epoch);  // epoch 8 was already persisted
  EXPECT_TRUE(feed(after, next8).accepted);
  EXPECT_EQ(feed(after, now8).reason, CrosslinkReject::replay);
  // Restoring never moves a window back, and refuses what is no satellite.
  EXPECT_TRUE(after.peers().restore_epoch(kLittlefoot, 2));
  EXPECT_EQ(after.peers().highest(kLittlefoot), crosslink_sequence(8, 4));
  EXPECT_FALSE(after.peers().restore_epoch(0, 1));
  EXPECT_FALSE(after.peers().restore_epoch(0xFF, 1));
  // A restored floor counts as a peer: a full table restores no more.
  ReplayTable t;
  for (size_t i = 0; i < kCrosslinkMaxPeers; ++i)
    ASSERT_TRUE(t.restore_epoch(static_cast<uint8_t>(1 + i), 3));
  EXPECT_FALSE(t.restore_epoch(0x70, 3));
  EXPECT_EQ(t.check(0x70, 0), ReplayCheck::table_full);
  EXPECT_EQ(t.check(1, crosslink_sequence(3, 0)), ReplayCheck::fresh);
  EXPECT_EQ(t.check(1, crosslink_sequence(2, 0xFFFFFFFF)), ReplayCheck::too_old);
  // Without a persisted floor, the first authentic frame anchors the window.
  CrosslinkReceiver bare(kKey, kPetrie);
  EXPECT_TRUE(feed(bare, old7).accepted);
  EXPECT_TRUE(feed(bare, now8).accepted);
}

TEST(CrosslinkReplay, SequencerNumbersAndNeverWraps) {
  CrosslinkSequencer s(3);
  EXPECT_EQ(s.next().value_or(0), crosslink_sequence(3, 0));
  EXPECT_EQ(s.next().value_or(0), crosslink_sequence(3, 1));
  CrosslinkSequencer end(3, 0xFFFFFFFE);
  EXPECT_EQ(end.next().value_or(0), crosslink_sequence(3, 0xFFFFFFFE));
  EXPECT_EQ(end.next().value_or(0), crosslink_sequence(3, 0xFFFFFFFF));
  EXPECT_EQ(end.next().status(), Status::overflow);
  EXPECT_EQ(end.next().status(), Status::overflow);
  EXPECT_EQ(end.next_counter(), uint64_t{1} << 32);
  EXPECT_LT(crosslink_sequence(3, 0xFFFFFFFF), crosslink_sequence(4, 0));
}

TEST(CrosslinkReplay, AReplayIsAuthenticSoItMayBeAckedAgain) {
  CrosslinkReceiver rx(kKey, kLittlefoot);
  const Bytes b = unhex(kBulkHex);  // cera -> littlefoot, ack requested
  CrosslinkFrame d;
  ASSERT_TRUE(rx.receive(b.data(), b.size(), d).accepted);
  CrosslinkFrame again;
  const CrosslinkVerdict v = rx.receive(b.data(), b.size(), again);
  EXPECT_EQ(v.reason, CrosslinkReject::replay);
  EXPECT_TRUE(v.authentic);
  EXPECT_EQ(again.header.source, kCera);
  EXPECT_EQ(again.header.sequence, crosslink_sequence(2, 0));
  EXPECT_EQ(again.header.flags & kCrosslinkAckRequested, kCrosslinkAckRequested);
}

// ------------------------------------------------ truncation and bit flips

TEST(CrosslinkFrame, TruncationAtEveryLengthIsRefusedWithoutOverreads) {
  for (const Golden& g : goldens()) {
    SCOPED_TRACE(g.name);
    const Bytes full = unhex(g.hex);
    for (size_t n = 0; n < full.size(); ++n) {
      Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));  // exactly n bytes on the heap
      CrosslinkReceiver rx(kKey, g.receiver);
      CrosslinkFrame d;
      const CrosslinkVerdict v = rx.receive(cut.empty() ? nullptr : cut.data(), cut.size(), d);
      EXPECT_FALSE(v.accepted) << n;
      EXPECT_FALSE(v.authentic) << n;
      EXPECT_TRUE(v.reason == CrosslinkReject::bad_length || v.reason == CrosslinkReject::bad_tag) << n;
      EXPECT_FALSE(decode_crosslink(cut.empty() ? nullptr : cut.data(), cut.size(), kKey, d).accepted) << n;
    }
    // And the payload decoders alone, on every prefix of the payload.
    const Bytes payload(full.begin() + kCrosslinkHeaderSize, full.end() - kFrameTagSize);
    for (size_t n = 0; n < payload.size(); ++n) {
      Bytes cut(payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n));
      const uint8_t* p = cut.empty() ? nullptr : cut.data();
      StateShare st;
      RangingSchedule sc;
      RelayMessage re;
      CrosslinkAck ac;
      BulkChunk bu;
      RangeCalibration ca;
      PayloadCheck c = PayloadCheck::ok;
      switch (static_cast<CrosslinkType>(full[1])) {
        case CrosslinkType::state_share:
          c = decode_state_share(p, n, st);
          break;
        case CrosslinkType::ranging_schedule:
          c = decode_ranging_schedule(p, n, sc);
          break;
        case CrosslinkType::relay:
          c = decode_relay(p, n, re);
          break;
        case CrosslinkType::ack:
          c = decode_crosslink_ack(p, n, ac);
          break;
        case CrosslinkType::bulk:
          c = decode_bulk(p, n, bu);
          break;
        case CrosslinkType::range_calibration:
          c = decode_range_calibration(p, n, ca);
          break;
      }
      // A relay or chunk cut short is a shorter message to its decoder (the
      // frame's tag refuses it); any other prefix is refused.
      const size_t fixed = full[1] == 3 ? kRelayFixedSize : full[1] == 5 ? kBulkFixedSize : payload.size();
      if (n <= fixed) {
        EXPECT_NE(c, PayloadCheck::ok) << n;
      }
    }
  }
}

TEST(CrosslinkFrame, EveryBitFlipIsRefused) {
  for (const Golden& g : goldens()) {
    SCOPED_TRACE(g.name);
    const Bytes full = unhex(g.hex);
    for (size_t i = 0; i < full.size() * 8; ++i) {
      Bytes b = full;
      b[i / 8] ^= static_cast<uint8_t>(1u << (i % 8));
      CrosslinkReceiver rx(kKey, g.receiver);
      CrosslinkFrame d;
      const CrosslinkVerdict v = rx.receive(b.data(), b.size(), d);
      EXPECT_FALSE(v.accepted) << "bit " << i;
      EXPECT_FALSE(v.authentic) << "bit " << i;
      EXPECT_EQ(rx.counters().rejected, 1u);
    }
    // One byte more is refused too.
    Bytes longer = full;
    longer.push_back(0);
    CrosslinkReceiver rx(kKey, g.receiver);
    CrosslinkFrame d;
    EXPECT_FALSE(rx.receive(longer.data(), longer.size(), d).accepted);
  }
}

TEST(CrosslinkFrame, StatelessDecodeTakesAnyDestinationButChecksAddressing) {
  // The ground's view: a unicast frame between two others decodes.
  const Bytes b = unhex(kRelayHex);  // petrie -> littlefoot
  CrosslinkFrame d;
  EXPECT_TRUE(decode_crosslink(b.data(), b.size(), kKey, d).accepted);
  // Source == destination, or a source that is not a satellite: refused.
  EXPECT_EQ(
      decode_crosslink(tampered(kRelayHex, [](Bytes& x) { x[3] = x[4]; }).data(), b.size(), kKey, d).reason,
      CrosslinkReject::bad_source);
  const Bytes nobody = tampered(kRelayHex, [](Bytes& x) { x[4] = 0; });
  EXPECT_EQ(decode_crosslink(nobody.data(), nobody.size(), kKey, d).reason, CrosslinkReject::not_for_us);
  EXPECT_EQ(decode_crosslink(b.data(), b.size(), {kKey.data, 8}, d).reason, CrosslinkReject::bad_tag);
}

TEST(CrosslinkFrame, ReasonNamesAreDistinct) {
  std::vector<std::string> names;
  for (size_t i = 0; i < kCrosslinkRejectCount; ++i) {
    const std::string n = to_string(static_cast<CrosslinkReject>(i));
    EXPECT_NE(n, "unknown");
    for (const std::string& m : names) EXPECT_NE(n, m);
    names.push_back(n);
  }
  for (uint8_t t = 1; t <= kCrosslinkTypeMax; ++t)
    EXPECT_NE(std::string(to_string(static_cast<CrosslinkType>(t))), "unknown");
}

}  // namespace
