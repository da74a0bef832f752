// Fuzz target: the crosslink receive path (firmware/comms/crosslink_frame,
// docs/formats/crosslink.md), which faces anyone with an S-band transmitter.
//
// Input: one control byte, then the frame (or, with bit 4, a program for the
// replay table). Control bits steer the fuzzer past what it cannot forge:
// bit 0 re-signs the bytes with the test crosslink key, bit 1 addresses them
// to us, bit 2 makes a schedule's count agree with its length, bit 3 preloads
// the receiver's window for the source (accepted at its sequence + 5, so
// replays and too-old frames are reached). Checked, for every input:
// - the receiver's verdict is the one the documented order predicts from the
//   stateless decode_crosslink, the addressing rules and the table's check;
//   it is counted exactly once; a rejection leaves the window as it was;
// - an accepted frame is canonical (re-encoding what was decoded gives its
//   bytes, into a buffer of exactly that size), and the same bytes again
//   are an authentic replay;
// - every payload decoder on the raw bytes: what it accepts re-encodes to the
//   same bytes, and the state share and calibration survive dequantise and
//   quantise unchanged;
// - bit 4: ReplayTable against a model (a set of accepted sequences per peer
//   and the 64-wide window rule), over a program of check/commit steps.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "firmware/comms/crosslink_frame.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat;
using namespace swarmsat::comms;

namespace {

constexpr uint8_t kTestKey[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't', '-', 't', 'e',
                                's', 't', '-', 'k', 'e', 'y', '-', 'n', 'o', 't', '-',
                                'f', 'o', 'r', '-', 'f', 'l', 'i', 'g', 'h', 't'};
constexpr uint8_t kUs = 0x3B;

struct Key {
  uint8_t k[kDerivedKeySize] = {};
  Key() { FUZZ_CHECK(derive_crosslink_key({kTestKey, sizeof(kTestKey)}, k) == Status::ok); }
};

bool same_window(const ReplayTable& a, const ReplayTable& b, uint8_t peer) {
  return a.knows(peer) == b.knows(peer) && a.highest(peer) == b.highest(peer) &&
         a.peer_count() == b.peer_count();
}

// What the receiver must say, from the stateless decode, the addressing and
// the table (docs/formats/crosslink.md, "Receive path").
CrosslinkReject predict(const CrosslinkVerdict& s, const uint8_t* p, size_t n, const ReplayTable& t,
                        bool& accept) {
  accept = false;
  const bool pre_tag_structure =
      !s.authentic && (s.reason == CrosslinkReject::bad_length || s.reason == CrosslinkReject::bad_version ||
                       s.reason == CrosslinkReject::unknown_type);
  if (pre_tag_structure) return s.reason;
  FUZZ_CHECK(n >= kCrosslinkOverhead);
  const uint8_t src = p[3], dst = p[4];
  if (dst != kUs && dst != kCrosslinkBroadcast) return CrosslinkReject::not_for_us;
  if (!is_satellite_id(src) || src == kUs) return CrosslinkReject::bad_source;
  // Addressed to us from a satellite: the stateless checks of addressing pass.
  FUZZ_CHECK(s.reason != CrosslinkReject::not_for_us || s.authentic);
  FUZZ_CHECK(s.reason != CrosslinkReject::bad_source || s.authentic);
  if (!s.authentic) {
    FUZZ_CHECK(s.reason == CrosslinkReject::bad_tag);
    return CrosslinkReject::bad_tag;
  }
  uint64_t seq = 0;
  for (int i = 0; i < 8; ++i) seq = (seq << 8) | p[5 + i];
  switch (t.check(src, seq)) {
    case ReplayCheck::table_full:
      return CrosslinkReject::peer_table_full;
    case ReplayCheck::too_old:
      return CrosslinkReject::too_old;
    case ReplayCheck::replay:
      return CrosslinkReject::replay;
    case ReplayCheck::fresh:
      break;
  }
  if (s.accepted) {
    accept = true;
    return CrosslinkReject::bad_length;  // unused
  }
  FUZZ_CHECK(s.reason == CrosslinkReject::out_of_range);
  return CrosslinkReject::out_of_range;
}

void check_receive(const std::vector<uint8_t>& frame, bool preload, KeyRef key) {
  const uint8_t* p = frame.empty() ? nullptr : frame.data();
  const size_t n = frame.size();
  CrosslinkFrame stateless;
  const CrosslinkVerdict s = decode_crosslink(p, n, key, stateless);

  CrosslinkReceiver rx(key, kUs);
  if (preload && n >= kCrosslinkHeaderSize && is_satellite_id(p[3])) {
    uint64_t seq = 0;
    for (int i = 0; i < 8; ++i) seq = (seq << 8) | p[5 + i];
    if (seq < ~uint64_t{0} - 5) FUZZ_CHECK(rx.peers().commit(p[3], seq + 5));
  }
  const ReplayTable before = rx.peers();
  bool accept = false;
  const CrosslinkReject want = predict(s, p, n, before, accept);

  CrosslinkFrame out;
  const CrosslinkVerdict v = rx.receive(p, n, out);
  FUZZ_CHECK(v.accepted == accept);
  const CrosslinkCounters& c = rx.counters();
  if (!accept) {
    FUZZ_CHECK(v.reason == want);
    FUZZ_CHECK(c.rejected == 1 && c.of(want) == 1 && c.accepted == 0);
    FUZZ_CHECK(!v.new_epoch);
    if (n >= kCrosslinkHeaderSize) FUZZ_CHECK(same_window(before, rx.peers(), p[3]));
    return;
  }
  FUZZ_CHECK(s.accepted && v.authentic);
  FUZZ_CHECK(c.accepted == 1 && c.rejected == 0);
  // Canonical: what was decoded encodes to exactly these bytes.
  std::vector<uint8_t> again(n);
  const Result<size_t> m = encode_crosslink(out, key, again.data(), again.size());
  FUZZ_CHECK(m.ok() && m.value() == n && again == frame);
  FUZZ_CHECK(encode_crosslink(out, key, again.data(), n - 1).status() == Status::overflow);
  FUZZ_CHECK(rx.peers().highest(out.header.source) >= out.header.sequence);
  FUZZ_CHECK(v.new_epoch ==
             (!before.knows(out.header.source) ||
              sequence_epoch(out.header.sequence) > sequence_epoch(before.highest(out.header.source))));
  // The same bytes again: authentic, a replay, the header given back.
  CrosslinkFrame dup;
  const CrosslinkVerdict r = rx.receive(p, n, dup);
  FUZZ_CHECK(!r.accepted && r.reason == CrosslinkReject::replay && r.authentic);
  FUZZ_CHECK(dup.header.sequence == out.header.sequence && dup.header.source == out.header.source);
  FUZZ_CHECK(rx.counters().of(CrosslinkReject::replay) == 1);
}

// Each payload decoder on raw bytes: accepted means canonical.
template <class T, class Dec, class Enc>
void check_payload(const uint8_t* p, size_t n, Dec dec, Enc enc) {
  T m{};
  const PayloadCheck c = dec(p, n, m);
  if (c != PayloadCheck::ok) return;
  std::vector<uint8_t> out(n);
  const Result<size_t> r = enc(m, out.data(), out.size());
  FUZZ_CHECK(r.ok() && r.value() == n && std::memcmp(out.data(), p, n) == 0);
}

void check_payloads(const uint8_t* p, size_t n) {
  check_payload<StateShare>(p, n, decode_state_share, encode_state_share);
  check_payload<RangingSchedule>(p, n, decode_ranging_schedule, encode_ranging_schedule);
  check_payload<RelayMessage>(p, n, decode_relay, encode_relay);
  check_payload<CrosslinkAck>(p, n, decode_crosslink_ack, encode_crosslink_ack);
  check_payload<BulkChunk>(p, n, decode_bulk, encode_bulk);
  check_payload<RangeCalibration>(p, n, decode_range_calibration, encode_range_calibration);
  StateShare s;
  if (decode_state_share(p, n, s) == PayloadCheck::ok) {
    // Field by field (the structs' padding is not theirs to compare).
    const Result<StateShare> q = quantise_state(dequantise_state(s));
    FUZZ_CHECK(q.ok());
    const StateShare& d = q.value();
    bool same = d.gps_ms == s.gps_ms && d.drag_b == s.drag_b && d.srp_c == s.srp_c && d.flags == s.flags;
    for (int i = 0; i < 3; ++i) same = same && d.pos_cm[i] == s.pos_cm[i] && d.vel[i] == s.vel[i];
    for (int i = 0; i < 8; ++i) same = same && d.sigma[i] == s.sigma[i];
    FUZZ_CHECK(same);
  }
  RangeCalibration c;
  if (decode_range_calibration(p, n, c) == PayloadCheck::ok) {
    const Result<RangeCalibration> q = quantise_calibration(dequantise_calibration(c));
    FUZZ_CHECK(q.ok());
    const RangeCalibration& d = q.value();
    FUZZ_CHECK(d.peer == c.peer && d.sf == c.sf && d.bw == c.bw && d.gps_ms == c.gps_ms &&
               d.scale_ppb == c.scale_ppb && d.offset_mm == c.offset_mm && d.sigma_scale == c.sigma_scale &&
               d.sigma_offset == c.sigma_offset && d.correlation == c.correlation && d.samples == c.samples);
  }
}

// ReplayTable against a model, over 3-byte steps: peer (low 5 bits: 20
// peers, more than the table holds), a signed 16-bit move from the peer's
// newest sequence (or, with the peer byte's top bit, to the next epoch).
void check_table_program(const uint8_t* p, size_t n) {
  ReplayTable t;
  std::map<uint8_t, std::set<uint64_t>> accepted;
  for (size_t i = 0; i + 3 <= n; i += 3) {
    const uint8_t peer = static_cast<uint8_t>(1 + (p[i] & 31) % 20);
    const int16_t move = static_cast<int16_t>((p[i + 1] << 8) | p[i + 2]);
    auto it = accepted.find(peer);
    const uint64_t top = it == accepted.end() ? crosslink_sequence(5, 1000) : *it->second.rbegin();
    uint64_t seq = top + static_cast<uint64_t>(static_cast<int64_t>(move));
    if (p[i] & 0x80) seq = crosslink_sequence(sequence_epoch(top) + 1, static_cast<uint16_t>(move));
    ReplayCheck want;
    if (it == accepted.end()) {
      want = accepted.size() < kCrosslinkMaxPeers ? ReplayCheck::fresh : ReplayCheck::table_full;
    } else if (seq > top) {
      want = ReplayCheck::fresh;
    } else if (top - seq >= kReplayWindow) {
      want = ReplayCheck::too_old;
    } else {
      want = it->second.count(seq) != 0 ? ReplayCheck::replay : ReplayCheck::fresh;
    }
    FUZZ_CHECK(t.check(peer, seq) == want);
    if (want != ReplayCheck::fresh) continue;
    const bool first = it == accepted.end();
    const bool new_epoch = t.commit(peer, seq);
    FUZZ_CHECK(new_epoch == (first || sequence_epoch(seq) > sequence_epoch(top)));
    accepted[peer].insert(seq);
    FUZZ_CHECK(t.highest(peer) == *accepted[peer].rbegin());
    FUZZ_CHECK(t.check(peer, seq) == ReplayCheck::replay);
    // The ack's map agrees with the model.
    const uint64_t hi = t.highest(peer);
    const uint32_t bits = t.received_before(peer, hi + 1);
    for (uint32_t b = 0; b < 32 && b <= hi; ++b)
      FUZZ_CHECK(((bits >> b) & 1u) == (accepted[peer].count(hi - b) != 0 ? 1u : 0u));
  }
  FUZZ_CHECK(t.peer_count() == accepted.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Key key;  // derived once; constant afterwards
  const KeyRef k{key.k, sizeof(key.k)};
  if (size == 0) return 0;
  const uint8_t control = data[0];
  if (control & 0x10) {
    check_table_program(data + 1, size - 1);
    return 0;
  }
  std::vector<uint8_t> frame(data + 1, data + size);  // exact size: ASan sees any overread
  const size_t n = frame.size();
  if ((control & 0x02) && n > 4) frame[4] = kUs;
  if ((control & 0x04) && n > kCrosslinkOverhead + kScheduleFixedSize && frame[1] == 2)
    frame[kCrosslinkHeaderSize + 15] = static_cast<uint8_t>(n - kCrosslinkOverhead - kScheduleFixedSize);
  if ((control & 0x01) && n >= kFrameTagSize)
    FUZZ_CHECK(append_frame_tag(k, frame.data(), n - kFrameTagSize) == Status::ok);

  check_receive(frame, (control & 0x08) != 0, k);
  check_payloads(frame.empty() ? nullptr : frame.data(), n);
  if (n > kCrosslinkHeaderSize) check_payloads(frame.data() + kCrosslinkHeaderSize, n - kCrosslinkHeaderSize);
  return 0;
}
