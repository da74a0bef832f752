#include "firmware/comms/crosslink_frame.hpp"

#include <cmath>

#include "firmware/core/endian.hpp"

namespace swarmsat::comms {
namespace {

constexpr uint8_t kCrosslinkLabel[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't', ' ', 'c', 'r',
                                       'o', 's', 's', 'l', 'i', 'n', 'k', ' ', 'v', '1'};

// 48- and 64-bit big-endian fields (core/endian has 16 and 32).
void store_be48(uint8_t* p, uint64_t v) {
  store_be16(p, static_cast<uint16_t>(v >> 32));
  store_be32(p + 2, static_cast<uint32_t>(v));
}
uint64_t load_be48(const uint8_t* p) { return (uint64_t{load_be16(p)} << 32) | load_be32(p + 2); }
void store_be64(uint8_t* p, uint64_t v) {
  store_be32(p, static_cast<uint32_t>(v >> 32));
  store_be32(p + 4, static_cast<uint32_t>(v));
}
uint64_t load_be64(const uint8_t* p) { return (uint64_t{load_be32(p)} << 32) | load_be32(p + 4); }

// The state share's plausible-orbit bounds in its own units (exact integers;
// the double constants in the header say the same in SI).
constexpr uint64_t kMinRadiusCm = 630000000;     // 6300 km
constexpr uint64_t kMaxRadiusCm = 2000000000;    // 20 000 km
constexpr uint64_t kMaxSpeedUnits = 1200000000;  // 12 km/s in 1e-5 m/s

// |v|^2 of three int32: each square is at most 2^62, their sum below 2^64.
uint64_t norm2(const int32_t v[3]) {
  uint64_t s = 0;
  for (int i = 0; i < 3; ++i) {
    const int64_t c = v[i];
    s += static_cast<uint64_t>(c * c);
  }
  return s;
}

PayloadCheck range(bool ok) { return ok ? PayloadCheck::ok : PayloadCheck::out_of_range; }

// Encoders: the range check, the room, then exactly `size` bytes.
Result<size_t> room(PayloadCheck c, const uint8_t* out, size_t cap, size_t size) {
  if (c != PayloadCheck::ok) return Status::invalid_argument;
  if (out == nullptr || cap < size) return Status::overflow;
  return size;
}

}  // namespace

const char* to_string(CrosslinkType t) {
  switch (t) {
    case CrosslinkType::state_share:
      return "state_share";
    case CrosslinkType::ranging_schedule:
      return "ranging_schedule";
    case CrosslinkType::relay:
      return "relay";
    case CrosslinkType::ack:
      return "ack";
    case CrosslinkType::bulk:
      return "bulk";
    case CrosslinkType::range_calibration:
      return "range_calibration";
  }
  return "unknown";
}

const char* to_string(CrosslinkReject r) {
  switch (r) {
    case CrosslinkReject::bad_length:
      return "bad_length";
    case CrosslinkReject::bad_version:
      return "bad_version";
    case CrosslinkReject::unknown_type:
      return "unknown_type";
    case CrosslinkReject::not_for_us:
      return "not_for_us";
    case CrosslinkReject::bad_source:
      return "bad_source";
    case CrosslinkReject::bad_tag:
      return "bad_tag";
    case CrosslinkReject::peer_table_full:
      return "peer_table_full";
    case CrosslinkReject::too_old:
      return "too_old";
    case CrosslinkReject::replay:
      return "replay";
    case CrosslinkReject::out_of_range:
      return "out_of_range";
  }
  return "unknown";
}

// ------------------------------------------------------------- state share

PayloadCheck check_state_share(const StateShare& s) {
  const uint64_t r2 = norm2(s.pos_cm);
  bool ok = gps_ms_ok(s.gps_ms) && r2 >= kMinRadiusCm * kMinRadiusCm && r2 <= kMaxRadiusCm * kMaxRadiusCm &&
            norm2(s.vel) <= kMaxSpeedUnits * kMaxSpeedUnits && (s.flags & ~kStateFlagsDefined) == 0;
  for (uint16_t sigma : s.sigma) ok = ok && sigma != 0;
  return range(ok);
}

Result<size_t> encode_state_share(const StateShare& s, uint8_t* out, size_t cap) {
  const Result<size_t> r = room(check_state_share(s), out, cap, kStateShareSize);
  if (!r.ok()) return r;
  store_be48(out, s.gps_ms);
  for (size_t i = 0; i < 3; ++i) {
    store_be32(out + 6 + 4 * i, static_cast<uint32_t>(s.pos_cm[i]));
    store_be32(out + 18 + 4 * i, static_cast<uint32_t>(s.vel[i]));
  }
  store_be16(out + 30, s.drag_b);
  store_be16(out + 32, static_cast<uint16_t>(s.srp_c));
  for (size_t i = 0; i < 8; ++i) store_be16(out + 34 + 2 * i, s.sigma[i]);
  out[50] = s.flags;
  return r;
}

PayloadCheck decode_state_share(const uint8_t* in, size_t len, StateShare& s) {
  if (in == nullptr || len != kStateShareSize) return PayloadCheck::bad_length;
  s.gps_ms = load_be48(in);
  for (size_t i = 0; i < 3; ++i) {
    s.pos_cm[i] = static_cast<int32_t>(load_be32(in + 6 + 4 * i));
    s.vel[i] = static_cast<int32_t>(load_be32(in + 18 + 4 * i));
  }
  s.drag_b = load_be16(in + 30);
  s.srp_c = static_cast<int16_t>(load_be16(in + 32));
  for (size_t i = 0; i < 8; ++i) s.sigma[i] = load_be16(in + 34 + 2 * i);
  s.flags = in[50];
  return check_state_share(s);
}

namespace {

// x / unit rounded to the nearest integer, if finite and within [lo, hi].
bool to_fixed(double x, double unit, double lo, double hi, int64_t& out) {
  if (!std::isfinite(x)) return false;
  const double q = std::round(x / unit);
  if (!(q >= lo && q <= hi)) return false;
  out = static_cast<int64_t>(q);
  return true;
}

// A sigma in steps of `unit`, rounded up, at least 1, saturating at 0xFFFF.
// "Up" past a whole number of steps by more than rounding (1e-12 of it), so
// that a decoded sigma quantises back to the same code.
bool sigma_code(double sigma, double unit, uint16_t& out) {
  if (!(sigma >= 0) || !std::isfinite(sigma)) return false;
  const double steps = sigma / unit;
  const double q = std::ceil(steps - steps * 1e-12);
  out = q < 1 ? 1 : q >= 65535 ? 0xFFFF : static_cast<uint16_t>(q);
  return true;
}

}  // namespace

Result<StateShare> quantise_state(const StateEstimate& e) {
  StateShare s;
  s.gps_ms = e.gps_ms;
  s.flags = e.flags;
  constexpr double kI32Min = -2147483648.0, kI32Max = 2147483647.0;
  int64_t q = 0;
  for (int i = 0; i < 3; ++i) {
    if (!to_fixed(e.r_m[i], kStatePosUnit, kI32Min, kI32Max, q)) return Status::invalid_argument;
    s.pos_cm[i] = static_cast<int32_t>(q);
    if (!to_fixed(e.v_mps[i], kStateVelUnit, kI32Min, kI32Max, q)) return Status::invalid_argument;
    s.vel[i] = static_cast<int32_t>(q);
  }
  if (!to_fixed(e.drag_b, kStateDragUnit, 0, 65535, q)) return Status::invalid_argument;
  s.drag_b = static_cast<uint16_t>(q);
  if (!to_fixed(e.srp_c, kStateSrpUnit, -32768, 32767, q)) return Status::invalid_argument;
  s.srp_c = static_cast<int16_t>(q);
  for (int i = 0; i < 8; ++i)
    if (!sigma_code(e.sigma[i], kStateSigmaUnit[i], s.sigma[i])) return Status::invalid_argument;
  if (check_state_share(s) != PayloadCheck::ok) return Status::invalid_argument;
  return s;
}

StateEstimate dequantise_state(const StateShare& s) {
  StateEstimate e;
  e.gps_ms = s.gps_ms;
  for (int i = 0; i < 3; ++i) {
    e.r_m[i] = s.pos_cm[i] * kStatePosUnit;
    e.v_mps[i] = s.vel[i] * kStateVelUnit;
  }
  e.drag_b = s.drag_b * kStateDragUnit;
  e.srp_c = s.srp_c * kStateSrpUnit;
  for (int i = 0; i < 8; ++i) e.sigma[i] = s.sigma[i] * kStateSigmaUnit[i];
  e.flags = s.flags;
  return e;
}

// -------------------------------------------------------- ranging schedule

PayloadCheck check_ranging_schedule(const RangingSchedule& s) {
  bool ok = is_satellite_id(s.leader) && is_satellite_id(s.next_leader) && gps_ms_ok(s.start_gps_ms) &&
            s.slot_ms >= kScheduleMinSlotMs && s.slot_ms <= kScheduleMaxSlotMs && s.rounds >= 1 &&
            s.count >= 1 && s.count <= kScheduleMaxPeers;
  uint32_t listed[8] = {};  // one bit per id: each peer at most once
  for (size_t i = 0; ok && i < s.count; ++i) {
    const uint8_t p = s.peers[i];
    const uint32_t bit = 1u << (p & 31);
    ok = is_satellite_id(p) && p != s.leader && (listed[p >> 5] & bit) == 0;
    listed[p >> 5] |= bit;
  }
  return range(ok);
}

Result<size_t> encode_ranging_schedule(const RangingSchedule& s, uint8_t* out, size_t cap) {
  const PayloadCheck c = check_ranging_schedule(s);
  const Result<size_t> r = room(c, out, cap, kScheduleFixedSize + (c == PayloadCheck::ok ? s.count : 0));
  if (!r.ok()) return r;
  out[0] = s.leader;
  out[1] = s.next_leader;
  store_be32(out + 2, s.schedule_seq);
  store_be48(out + 6, s.start_gps_ms);
  store_be16(out + 12, s.slot_ms);
  out[14] = s.rounds;
  out[15] = s.count;
  for (size_t i = 0; i < s.count; ++i) out[kScheduleFixedSize + i] = s.peers[i];
  return r;
}

PayloadCheck decode_ranging_schedule(const uint8_t* in, size_t len, RangingSchedule& s) {
  if (in == nullptr || len <= kScheduleFixedSize || len > kScheduleFixedSize + kScheduleMaxPeers ||
      in[15] != len - kScheduleFixedSize)
    return PayloadCheck::bad_length;
  s.leader = in[0];
  s.next_leader = in[1];
  s.schedule_seq = load_be32(in + 2);
  s.start_gps_ms = load_be48(in + 6);
  s.slot_ms = load_be16(in + 12);
  s.rounds = in[14];
  s.count = in[15];
  for (size_t i = 0; i < kScheduleMaxPeers; ++i) s.peers[i] = i < s.count ? in[kScheduleFixedSize + i] : 0;
  return check_ranging_schedule(s);
}

// ------------------------------------------------------------------- relay

PayloadCheck check_relay(const RelayMessage& r) {
  return range(is_satellite_id(r.origin) && r.hop_limit <= kRelayMaxHops && r.length >= 1 &&
               r.length <= kRelayMaxPayload);
}

Result<size_t> encode_relay(const RelayMessage& m, uint8_t* out, size_t cap) {
  const PayloadCheck c = check_relay(m);
  const Result<size_t> r = room(c, out, cap, kRelayFixedSize + (c == PayloadCheck::ok ? m.length : 0));
  if (!r.ok()) return r;
  out[0] = m.origin;
  out[1] = m.hop_limit;
  out[2] = m.kind;
  store_be64(out + 3, m.message_id);
  for (size_t i = 0; i < m.length; ++i) out[kRelayFixedSize + i] = m.payload[i];
  return r;
}

PayloadCheck decode_relay(const uint8_t* in, size_t len, RelayMessage& m) {
  if (in == nullptr || len <= kRelayFixedSize || len > kCrosslinkMaxPayload) return PayloadCheck::bad_length;
  m.origin = in[0];
  m.hop_limit = in[1];
  m.kind = in[2];
  m.message_id = load_be64(in + 3);
  m.length = static_cast<uint8_t>(len - kRelayFixedSize);
  for (size_t i = 0; i < kRelayMaxPayload; ++i) m.payload[i] = i < m.length ? in[kRelayFixedSize + i] : 0;
  return check_relay(m);
}

// --------------------------------------------------------------------- ack

PayloadCheck check_crosslink_ack(const CrosslinkAck& a) {
  const uint8_t t = static_cast<uint8_t>(a.acked_type);
  return range(is_crosslink_type(t) && a.acked_type != CrosslinkType::ack);
}

Result<size_t> encode_crosslink_ack(const CrosslinkAck& a, uint8_t* out, size_t cap) {
  const Result<size_t> r = room(check_crosslink_ack(a), out, cap, kAckPayloadSize);
  if (!r.ok()) return r;
  out[0] = static_cast<uint8_t>(a.acked_type);
  store_be64(out + 1, a.acked_sequence);
  store_be32(out + 9, a.received);
  return r;
}

PayloadCheck decode_crosslink_ack(const uint8_t* in, size_t len, CrosslinkAck& a) {
  if (in == nullptr || len != kAckPayloadSize) return PayloadCheck::bad_length;
  if (!is_crosslink_type(in[0])) return PayloadCheck::out_of_range;  // not even an enumerator
  a.acked_type = static_cast<CrosslinkType>(in[0]);
  a.acked_sequence = load_be64(in + 1);
  a.received = load_be32(in + 9);
  return check_crosslink_ack(a);
}

// -------------------------------------------------------------------- bulk

PayloadCheck check_bulk(const BulkChunk& b) {
  return range(b.total >= 1 && b.total <= kBulkMaxTotal && b.length >= 1 && b.length <= kBulkMaxChunk &&
               uint64_t{b.offset} + b.length <= b.total);
}

Result<size_t> encode_bulk(const BulkChunk& b, uint8_t* out, size_t cap) {
  const PayloadCheck c = check_bulk(b);
  const Result<size_t> r = room(c, out, cap, kBulkFixedSize + (c == PayloadCheck::ok ? b.length : 0));
  if (!r.ok()) return r;
  store_be32(out, b.transfer_id);
  out[4] = b.kind;
  store_be32(out + 5, b.offset);
  store_be32(out + 9, b.total);
  for (size_t i = 0; i < b.length; ++i) out[kBulkFixedSize + i] = b.data[i];
  return r;
}

PayloadCheck decode_bulk(const uint8_t* in, size_t len, BulkChunk& b) {
  if (in == nullptr || len <= kBulkFixedSize || len > kCrosslinkMaxPayload) return PayloadCheck::bad_length;
  b.transfer_id = load_be32(in);
  b.kind = in[4];
  b.offset = load_be32(in + 5);
  b.total = load_be32(in + 9);
  b.length = static_cast<uint8_t>(len - kBulkFixedSize);
  for (size_t i = 0; i < kBulkMaxChunk; ++i) b.data[i] = i < b.length ? in[kBulkFixedSize + i] : 0;
  return check_bulk(b);
}

// ------------------------------------------------------- range calibration

PayloadCheck check_range_calibration(const RangeCalibration& c) {
  return range((is_satellite_id(c.peer) || c.peer == kCrosslinkBroadcast) && c.sf >= 5 && c.sf <= 10 &&
               c.bw <= kRangingBw1625 && gps_ms_ok(c.gps_ms) && c.scale_ppb >= -kCalMaxScalePpb &&
               c.scale_ppb <= kCalMaxScalePpb && c.offset_mm >= -kCalMaxOffsetMm &&
               c.offset_mm <= kCalMaxOffsetMm && c.sigma_scale >= 1 && c.sigma_offset >= 1 &&
               c.correlation >= -32766 && c.correlation <= 32766 && c.samples >= 2);
}

Result<size_t> encode_range_calibration(const RangeCalibration& c, uint8_t* out, size_t cap) {
  const Result<size_t> r = room(check_range_calibration(c), out, cap, kRangeCalibrationSize);
  if (!r.ok()) return r;
  out[0] = c.peer;
  out[1] = c.sf;
  out[2] = c.bw;
  store_be48(out + 3, c.gps_ms);
  store_be32(out + 9, static_cast<uint32_t>(c.scale_ppb));
  store_be32(out + 13, static_cast<uint32_t>(c.offset_mm));
  store_be16(out + 17, c.sigma_scale);
  store_be16(out + 19, c.sigma_offset);
  store_be16(out + 21, static_cast<uint16_t>(c.correlation));
  store_be16(out + 23, c.samples);
  return r;
}

PayloadCheck decode_range_calibration(const uint8_t* in, size_t len, RangeCalibration& c) {
  if (in == nullptr || len != kRangeCalibrationSize) return PayloadCheck::bad_length;
  c.peer = in[0];
  c.sf = in[1];
  c.bw = in[2];
  c.gps_ms = load_be48(in + 3);
  c.scale_ppb = static_cast<int32_t>(load_be32(in + 9));
  c.offset_mm = static_cast<int32_t>(load_be32(in + 13));
  c.sigma_scale = load_be16(in + 17);
  c.sigma_offset = load_be16(in + 19);
  c.correlation = static_cast<int16_t>(load_be16(in + 21));
  c.samples = load_be16(in + 23);
  return check_range_calibration(c);
}

Result<RangeCalibration> quantise_calibration(const RangeCalibrationSi& si) {
  RangeCalibration c;
  c.peer = si.peer;
  c.sf = si.sf;
  c.bw = si.bw;
  c.gps_ms = si.gps_ms;
  c.samples = si.samples;
  int64_t q = 0;
  if (!to_fixed(si.a - 1.0, 1e-9, -kCalMaxScalePpb, kCalMaxScalePpb, q)) return Status::invalid_argument;
  c.scale_ppb = static_cast<int32_t>(q);
  if (!to_fixed(si.b_m, 1e-3, -kCalMaxOffsetMm, kCalMaxOffsetMm, q)) return Status::invalid_argument;
  c.offset_mm = static_cast<int32_t>(q);
  if (!to_fixed(si.rho, 1.0 / 32767, -32766, 32766, q)) return Status::invalid_argument;
  c.correlation = static_cast<int16_t>(q);
  if (!sigma_code(si.sigma_a, 1e-8, c.sigma_scale) || !sigma_code(si.sigma_b_m, 0.01, c.sigma_offset))
    return Status::invalid_argument;
  if (check_range_calibration(c) != PayloadCheck::ok) return Status::invalid_argument;
  return c;
}

RangeCalibrationSi dequantise_calibration(const RangeCalibration& c) {
  RangeCalibrationSi si;
  si.peer = c.peer;
  si.sf = c.sf;
  si.bw = c.bw;
  si.gps_ms = c.gps_ms;
  si.a = 1.0 + c.scale_ppb * 1e-9;
  si.b_m = c.offset_mm * 1e-3;
  si.sigma_a = c.sigma_scale * 1e-8;
  si.sigma_b_m = c.sigma_offset * 0.01;
  si.rho = c.correlation / 32767.0;
  si.samples = c.samples;
  return si;
}

// ------------------------------------------------------------------ frames

namespace {

// The type's length rule, on the payload bytes (before the tag: no HMAC for
// a frame whose length already says it is not what it claims).
bool payload_length_ok(uint8_t type, const uint8_t* p, size_t n) {
  switch (static_cast<CrosslinkType>(type)) {
    case CrosslinkType::state_share:
      return n == kStateShareSize;
    case CrosslinkType::ranging_schedule:
      return n > kScheduleFixedSize && n <= kScheduleFixedSize + kScheduleMaxPeers &&
             p[15] == n - kScheduleFixedSize;
    case CrosslinkType::relay:
      return n > kRelayFixedSize;
    case CrosslinkType::ack:
      return n == kAckPayloadSize;
    case CrosslinkType::bulk:
      return n > kBulkFixedSize;
    case CrosslinkType::range_calibration:
      return n == kRangeCalibrationSize;
  }
  return false;
}

// Addressing: the source is a satellite other than the destination; the
// destination is a satellite or broadcast. With own != 0 (a receiver), the
// destination must be us or broadcast and the source not us.
bool destination_ok(uint8_t dst, uint8_t own) {
  if (own == 0) return is_satellite_id(dst) || dst == kCrosslinkBroadcast;
  return is_satellite_id(own) && (dst == own || dst == kCrosslinkBroadcast);
}
bool source_ok(uint8_t src, uint8_t dst, uint8_t own) {
  return is_satellite_id(src) && src != dst && src != own;
}

// Every check before the tag, in the documented order (bad_length twice: the
// type's own length rule needs a known type).
// NOLINTBEGIN(bugprone-branch-clone)
bool structure_ok(const uint8_t* b, size_t len, uint8_t own, CrosslinkReject& why) {
  if (b == nullptr || len < kCrosslinkOverhead || len > kCrosslinkMaxFrame) {
    why = CrosslinkReject::bad_length;
  } else if (b[0] != kCrosslinkVersion) {
    why = CrosslinkReject::bad_version;
  } else if (!is_crosslink_type(b[1])) {
    why = CrosslinkReject::unknown_type;
  } else if (!payload_length_ok(b[1], b + kCrosslinkHeaderSize, len - kCrosslinkOverhead)) {
    why = CrosslinkReject::bad_length;
  } else if (!destination_ok(b[4], own)) {
    why = CrosslinkReject::not_for_us;
  } else if (!source_ok(b[3], b[4], own)) {
    why = CrosslinkReject::bad_source;
  } else {
    return true;
  }
  return false;
}
// NOLINTEND(bugprone-branch-clone)

void parse_header(const uint8_t* b, CrosslinkHeader& h) {
  h.version = b[0];
  h.type = static_cast<CrosslinkType>(b[1]);
  h.flags = b[2];
  h.source = b[3];
  h.destination = b[4];
  h.sequence = load_be64(b + 5);
}

Result<size_t> encode_payload(CrosslinkType t, const CrosslinkMessage& m, uint8_t* out, size_t cap) {
  switch (t) {
    case CrosslinkType::state_share:
      return encode_state_share(m.state, out, cap);
    case CrosslinkType::ranging_schedule:
      return encode_ranging_schedule(m.schedule, out, cap);
    case CrosslinkType::relay:
      return encode_relay(m.relay, out, cap);
    case CrosslinkType::ack:
      return encode_crosslink_ack(m.ack, out, cap);
    case CrosslinkType::bulk:
      return encode_bulk(m.bulk, out, cap);
    case CrosslinkType::range_calibration:
      return encode_range_calibration(m.calibration, out, cap);
  }
  return Status::invalid_argument;
}

// The payload's fields and the header's, after the tag. The union member
// for the type is started first (placement new), then filled.
PayloadCheck decode_payload(const CrosslinkHeader& h, const uint8_t* p, size_t n, CrosslinkMessage& m) {
  if ((h.flags & ~kCrosslinkFlagsDefined) != 0) return PayloadCheck::out_of_range;
  switch (h.type) {
    case CrosslinkType::state_share:
      return decode_state_share(p, n, *::new (&m.state) StateShare());
    case CrosslinkType::ranging_schedule:
      return decode_ranging_schedule(p, n, *::new (&m.schedule) RangingSchedule());
    case CrosslinkType::relay:
      return decode_relay(p, n, *::new (&m.relay) RelayMessage());
    case CrosslinkType::ack:
      // An ack answers one sender: never broadcast.
      if (h.destination == kCrosslinkBroadcast) return PayloadCheck::out_of_range;
      return decode_crosslink_ack(p, n, *::new (&m.ack) CrosslinkAck());
    case CrosslinkType::bulk:
      return decode_bulk(p, n, *::new (&m.bulk) BulkChunk());
    case CrosslinkType::range_calibration:
      return decode_range_calibration(p, n, *::new (&m.calibration) RangeCalibration());
  }
  return PayloadCheck::out_of_range;
}

CrosslinkReject reject_of(PayloadCheck c) {
  return c == PayloadCheck::bad_length ? CrosslinkReject::bad_length : CrosslinkReject::out_of_range;
}

}  // namespace

Status derive_crosslink_key(KeyRef swarm_key, uint8_t out[kDerivedKeySize]) {
  return derive_frame_key(swarm_key, kCrosslinkLabel, sizeof(kCrosslinkLabel), out);
}

Result<size_t> encode_crosslink(const CrosslinkFrame& f, KeyRef crosslink_key, uint8_t* out, size_t cap) {
  const CrosslinkHeader& h = f.header;
  const uint8_t type = static_cast<uint8_t>(h.type);
  if (!frame_key_ok(crosslink_key) || h.version != kCrosslinkVersion || !is_crosslink_type(type) ||
      (h.flags & ~kCrosslinkFlagsDefined) != 0 || !destination_ok(h.destination, 0) ||
      !source_ok(h.source, h.destination, 0) ||
      (h.type == CrosslinkType::ack && h.destination == kCrosslinkBroadcast))
    return Status::invalid_argument;
  uint8_t frame[kCrosslinkMaxFrame];
  frame[0] = h.version;
  frame[1] = type;
  frame[2] = h.flags;
  frame[3] = h.source;
  frame[4] = h.destination;
  store_be64(frame + 5, h.sequence);
  const Result<size_t> n =
      encode_payload(h.type, f.message, frame + kCrosslinkHeaderSize, kCrosslinkMaxPayload);
  if (!n.ok()) return Status::invalid_argument;
  const size_t signed_len = kCrosslinkHeaderSize + n.value();
  const size_t total = signed_len + kFrameTagSize;
  if (out == nullptr || cap < total) return Status::overflow;
  const Status s = append_frame_tag(crosslink_key, frame, signed_len);
  if (s != Status::ok) return s;
  for (size_t i = 0; i < total; ++i) out[i] = frame[i];
  return total;
}

CrosslinkVerdict decode_crosslink(const uint8_t* bytes, size_t len, KeyRef crosslink_key,
                                  CrosslinkFrame& out) {
  CrosslinkVerdict v;
  if (!structure_ok(bytes, len, 0, v.reason)) return v;
  if (!frame_tag_ok(crosslink_key, bytes, len)) {
    v.reason = CrosslinkReject::bad_tag;
    return v;
  }
  v.authentic = true;
  parse_header(bytes, out.header);
  const PayloadCheck c =
      decode_payload(out.header, bytes + kCrosslinkHeaderSize, len - kCrosslinkOverhead, out.message);
  if (c != PayloadCheck::ok) {
    v.reason = reject_of(c);
    return v;
  }
  v.accepted = true;
  return v;
}

// ----------------------------------------------------------- replay window

const ReplayTable::Slot* ReplayTable::find(uint8_t peer) const {
  for (const Slot& s : slots_)
    if (s.state != kEmpty && s.peer == peer) return &s;
  return nullptr;
}

ReplayTable::Slot* ReplayTable::find(uint8_t peer) {
  return const_cast<Slot*>(static_cast<const ReplayTable*>(this)->find(peer));
}

ReplayTable::Slot* ReplayTable::find_or_add(uint8_t peer) {
  if (Slot* s = find(peer)) return s;
  for (Slot& s : slots_)
    if (s.state == kEmpty) {
      s = Slot{};
      s.peer = peer;
      return &s;
    }
  return nullptr;
}

ReplayCheck ReplayTable::check(uint8_t peer, uint64_t seq) const {
  const Slot* s = find(peer);
  if (s == nullptr) return peer_count() < kCrosslinkMaxPeers ? ReplayCheck::fresh : ReplayCheck::table_full;
  if (s->state == kFloor) return seq >= s->top ? ReplayCheck::fresh : ReplayCheck::too_old;
  if (seq > s->top) return ReplayCheck::fresh;
  const uint64_t back = s->top - seq;
  if (back >= kReplayWindow) return ReplayCheck::too_old;
  return ((s->seen >> back) & 1u) != 0 ? ReplayCheck::replay : ReplayCheck::fresh;
}

bool ReplayTable::commit(uint8_t peer, uint64_t seq) {
  Slot* s = find_or_add(peer);
  if (s == nullptr) return false;  // full: check() said table_full, nothing to record
  if (s->state == kLive && seq <= s->top) {
    const uint64_t back = s->top - seq;
    if (back < kReplayWindow) s->seen |= uint64_t{1} << back;
    return false;
  }
  const bool new_epoch = s->state == kEmpty || sequence_epoch(seq) > sequence_epoch(s->top);
  if (s->state == kLive) {
    const uint64_t shift = seq - s->top;
    s->seen = shift >= kReplayWindow ? 1u : (s->seen << shift) | 1u;
  } else {
    s->seen = 1;
  }
  s->state = kLive;
  s->top = seq;
  return new_epoch;
}

bool ReplayTable::restore_epoch(uint8_t peer, uint32_t epoch) {
  if (!is_satellite_id(peer)) return false;
  Slot* s = find_or_add(peer);
  if (s == nullptr) return false;
  const uint64_t floor = crosslink_sequence(epoch, 0);
  if (s->state == kLive && s->top >= floor) return true;  // already past it: never move back
  if (s->state == kFloor && s->top >= floor) return true;
  s->state = kFloor;
  s->top = floor;
  s->seen = 0;
  return true;
}

void ReplayTable::forget(uint8_t peer) {
  if (Slot* s = find(peer)) *s = Slot{};
}

bool ReplayTable::knows(uint8_t peer) const { return find(peer) != nullptr; }

uint64_t ReplayTable::highest(uint8_t peer) const {
  const Slot* s = find(peer);
  return s == nullptr ? 0 : s->top;
}

uint32_t ReplayTable::received_before(uint8_t peer, uint64_t seq) const {
  const Slot* s = find(peer);
  if (s == nullptr || s->state != kLive) return 0;
  uint32_t bits = 0;
  for (uint32_t i = 0; i < 32 && i < seq; ++i) {
    const uint64_t q = seq - 1 - i;
    if (q > s->top || s->top - q >= kReplayWindow) continue;
    if (((s->seen >> (s->top - q)) & 1u) != 0) bits |= 1u << i;
  }
  return bits;
}

size_t ReplayTable::peer_count() const {
  size_t n = 0;
  for (const Slot& s : slots_) n += s.state != kEmpty ? 1 : 0;
  return n;
}

// ---------------------------------------------------------------- receiver

namespace {
void saturating_inc(uint32_t& c) {
  if (c != UINT32_MAX) ++c;
}
}  // namespace

CrosslinkVerdict CrosslinkReceiver::count(CrosslinkVerdict v) {
  if (v.accepted) {
    saturating_inc(counters_.accepted);
  } else {
    saturating_inc(counters_.by_reason[static_cast<size_t>(v.reason)]);
    saturating_inc(counters_.rejected);
  }
  return v;
}

CrosslinkVerdict CrosslinkReceiver::receive(const uint8_t* bytes, size_t len, CrosslinkFrame& out) {
  CrosslinkVerdict v;
  // Own id 0 would mean "any destination" to structure_ok: never ours.
  if (!structure_ok(bytes, len, own_ == 0 ? kCrosslinkBroadcast : own_, v.reason)) return count(v);
  if (!frame_tag_ok(key_, bytes, len)) {
    v.reason = CrosslinkReject::bad_tag;
    return count(v);
  }
  v.authentic = true;
  parse_header(bytes, out.header);
  switch (peers_.check(out.header.source, out.header.sequence)) {
    case ReplayCheck::fresh:
      break;
    case ReplayCheck::table_full:
      v.reason = CrosslinkReject::peer_table_full;
      return count(v);
    case ReplayCheck::too_old:
      v.reason = CrosslinkReject::too_old;
      return count(v);
    case ReplayCheck::replay:
      v.reason = CrosslinkReject::replay;
      return count(v);
  }
  const PayloadCheck c =
      decode_payload(out.header, bytes + kCrosslinkHeaderSize, len - kCrosslinkOverhead, out.message);
  if (c != PayloadCheck::ok) {
    v.reason = reject_of(c);
    return count(v);
  }
  v.new_epoch = peers_.commit(out.header.source, out.header.sequence);
  v.accepted = true;
  return count(v);
}

// ---------------------------------------------------------------- sequencer

Result<uint64_t> CrosslinkSequencer::next() {
  if (issued_ > UINT32_MAX) return Status::overflow;
  const uint64_t s = crosslink_sequence(epoch_, static_cast<uint32_t>(issued_));
  ++issued_;
  return s;
}

}  // namespace swarmsat::comms
