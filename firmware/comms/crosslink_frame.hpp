// The S-band crosslink frames between the satellites of a swarm (issue 7 item
// 3, DESIGN.md §7): one authenticated frame layout, six typed messages, the
// receive path with its replay window per peer and a counter for every
// rejection reason. No heap, no exceptions, no global state: the receiver and
// the sequencer are objects the App owns. Byte by byte, with the reasoning
// and golden vectors: docs/formats/crosslink.md. Tests:
// tests/unit/test_crosslink_frame.cpp, tests/fuzz/fuzz_crosslink_frame.cpp.
//
// Frame (29 + n bytes, n <= 226, at most one 255-byte SX1280 LoRa packet;
// multi-byte fields big-endian, as in every air frame of the project):
//   0      protocol version (1)
//   1      message type (CrosslinkType)
//   2      flags (bit 0: ack requested; the others reserved, 0)
//   3      source satellite id (1..254)
//   4      destination satellite id (1..254), or 0xFF broadcast
//   5..8   sequence, high half: the sender's epoch (its boot count)
//   9..12  sequence, low half: frames numbered since that boot
//   13..   n payload bytes, the type's layout
//   13+n.. tag: leftmost 16 bytes of HMAC-SHA-256(crosslink_key, bytes 0..12+n),
//          crosslink_key = HMAC-SHA-256(swarm key, "swarmsat crosslink v1")
#pragma once
#include <cstddef>
#include <cstdint>
#include <new>

#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/frame_tag.hpp"
#include "firmware/core/result.hpp"

namespace swarmsat::comms {

inline constexpr uint8_t kCrosslinkVersion = 1;
inline constexpr size_t kCrosslinkMaxFrame = 255;  // one SX1280 LoRa packet
inline constexpr size_t kCrosslinkHeaderSize = 13;
inline constexpr size_t kCrosslinkOverhead = kCrosslinkHeaderSize + kFrameTagSize;       // 29
inline constexpr size_t kCrosslinkMaxPayload = kCrosslinkMaxFrame - kCrosslinkOverhead;  // 226
inline constexpr uint8_t kCrosslinkBroadcast = 0xFF;

// Satellite ids are 1..254: 0 is nobody, 0xFF everybody.
constexpr bool is_satellite_id(uint8_t id) { return id != 0 && id != kCrosslinkBroadcast; }

enum class CrosslinkType : uint8_t {
  state_share = 1,        // the sender's orbit estimate (StateShare)
  ranging_schedule = 2,   // who ranges with whom, when (RangingSchedule)
  relay = 3,              // something for the ground, carried by a teammate (RelayMessage)
  ack = 4,                // "I accepted your frame type/sequence" (CrosslinkAck)
  bulk = 5,               // one chunk of a larger transfer (BulkChunk)
  range_calibration = 6,  // the affine correction of a ranging pair (RangeCalibration)
};
inline constexpr uint8_t kCrosslinkTypeMax = 6;
constexpr bool is_crosslink_type(uint8_t t) { return t >= 1 && t <= kCrosslinkTypeMax; }
const char* to_string(CrosslinkType t);

inline constexpr uint8_t kCrosslinkAckRequested = 0x01;  // header flag
inline constexpr uint8_t kCrosslinkFlagsDefined = 0x01;

// The 64-bit sequence: the sender's epoch (its boot count, persisted by the
// boot record before any task runs) above a counter that starts at 0 each
// boot. Compared as one number, so a new boot always moves forward.
constexpr uint64_t crosslink_sequence(uint32_t epoch, uint32_t counter) {
  return (uint64_t{epoch} << 32) | counter;
}
constexpr uint32_t sequence_epoch(uint64_t s) { return static_cast<uint32_t>(s >> 32); }
constexpr uint32_t sequence_counter(uint64_t s) { return static_cast<uint32_t>(s); }

struct CrosslinkHeader {
  uint8_t version = kCrosslinkVersion;
  CrosslinkType type = CrosslinkType::state_share;
  uint8_t flags = 0;
  uint8_t source = 0;
  uint8_t destination = kCrosslinkBroadcast;
  uint64_t sequence = 0;
};

// Bounds shared by the messages that carry a GPS time (ms since 1980-01-06,
// GPS time scale): 2024-01-01 00:00 UTC <= t < 2100-01-01 00:00 UTC, with
// today's 18 leap seconds (the bounds of the command time_sync).
inline constexpr uint64_t kCrosslinkGpsMsMin = 1388102418000ull;
inline constexpr uint64_t kCrosslinkGpsMsEnd = 3786480018000ull;
constexpr bool gps_ms_ok(uint64_t t) { return t >= kCrosslinkGpsMsMin && t < kCrosslinkGpsMsEnd; }

// What a payload decoder or range check finds.
enum class PayloadCheck : uint8_t {
  ok = 0,
  bad_length,    // the payload's length does not fit the type's layout
  out_of_range,  // a field outside its documented bounds
};

// ------------------------------------------------------------- state share
// The sender's EKF estimate at one epoch (51 bytes), in the filter's inertial
// frame (firmware/nav/time_frames: ECEF rotated by GMST). Fixed-point: the
// resolutions are 1 cm and 10 um/s, three orders below the 10 m sharing
// tolerance and far below the filter's ~2 m (docs/formats/crosslink.md).
inline constexpr size_t kStateShareSize = 51;
inline constexpr double kStatePosUnit = 0.01;   // m
inline constexpr double kStateVelUnit = 1e-5;   // m/s
inline constexpr double kStateDragUnit = 1e-5;  // m^2/kg
inline constexpr double kStateSrpUnit = 1e-11;  // m/s^2
// Units of sigma[8]: x y z (m), vx vy vz (m/s), B (m^2/kg), C_srp (m/s^2).
inline constexpr double kStateSigmaUnit[8] = {0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4, 1e-6, 1e-11};
inline constexpr uint16_t kStateSigmaSaturated = 0xFFFF;  // "at least this"
// Plausible-orbit bounds (norms): above 6300 km from the centre (below every
// point of the surface), under 20 000 km; under 12 km/s (escape speed there
// is 11.2 km/s).
inline constexpr double kStateMinRadiusM = 6.3e6;
inline constexpr double kStateMaxRadiusM = 2.0e7;
inline constexpr double kStateMaxSpeedMps = 1.2e4;

inline constexpr uint8_t kStateNoRecentFix = 0x01;      // no GPS fix went in for 60 s (coasting)
inline constexpr uint8_t kStateFilterRestarted = 0x02;  // (re)initialised since the previous share
inline constexpr uint8_t kStateFlagsDefined = 0x03;

struct StateShare {
  uint64_t gps_ms = 0;     // epoch of the estimate, GPS ms (48 bits on the air)
  int32_t pos_cm[3] = {};  // inertial position, cm
  int32_t vel[3] = {};     // inertial velocity, 1e-5 m/s
  uint16_t drag_b = 0;     // B = c_D A / m, 1e-5 m^2/kg (the filter keeps B >= 0)
  int16_t srp_c = 0;       // C_srp, 1e-11 m/s^2
  uint16_t sigma[8] = {};  // 1-sigma, kStateSigmaUnit; >= 1, 0xFFFF saturated
  uint8_t flags = 0;       // kState* bits
};
PayloadCheck check_state_share(const StateShare& s);
Result<size_t> encode_state_share(const StateShare& s, uint8_t* out, size_t cap);
PayloadCheck decode_state_share(const uint8_t* in, size_t len, StateShare& s);

// The same estimate in SI units and double, as the filter holds it.
struct StateEstimate {
  uint64_t gps_ms = 0;
  double r_m[3] = {};
  double v_mps[3] = {};
  double drag_b = 0;
  double srp_c = 0;
  double sigma[8] = {};  // square roots of the covariance diagonal
  uint8_t flags = 0;
};
// Rounds each value to the nearest step and each sigma up (never claiming
// better than the filter has; at least one step, saturating at 0xFFFF).
// invalid_argument for a value that is not finite or outside the message's
// bounds (epoch, radius, speed, B in 0..0.65535, |C_srp| <= 3.2767e-7), a
// negative sigma or undefined flags.
Result<StateShare> quantise_state(const StateEstimate& e);
StateEstimate dequantise_state(const StateShare& s);

// -------------------------------------------------------- ranging schedule
// The leader ranges with each listed peer in turn, one slot each, starting at
// start_gps_ms, for `rounds` passes over the list (16 + n bytes). Leadership
// passes on when next_leader differs from leader: the next leader issues the
// following schedule, with schedule_seq + 1.
inline constexpr size_t kScheduleFixedSize = 16;
inline constexpr size_t kScheduleMaxPeers = 32;
inline constexpr uint16_t kScheduleMinSlotMs = 10;
inline constexpr uint16_t kScheduleMaxSlotMs = 60000;

struct RangingSchedule {
  uint8_t leader = 0;                     // the satellite that runs this schedule (1..254)
  uint8_t next_leader = 0;                // who issues the next one (== leader: no handover)
  uint32_t schedule_seq = 0;              // increases by one per schedule, across handovers
  uint64_t start_gps_ms = 0;              // first slot's start, GPS ms (48 bits)
  uint16_t slot_ms = 0;                   // 10 .. 60000
  uint8_t rounds = 0;                     // passes over the list, >= 1
  uint8_t count = 0;                      // peers listed, 1 .. 32
  uint8_t peers[kScheduleMaxPeers] = {};  // in ranging order: distinct, none the leader
};
PayloadCheck check_ranging_schedule(const RangingSchedule& s);
Result<size_t> encode_ranging_schedule(const RangingSchedule& s, uint8_t* out, size_t cap);
PayloadCheck decode_ranging_schedule(const uint8_t* in, size_t len, RangingSchedule& s);

// ------------------------------------------------------------------- relay
// Bytes for the ground that a teammate carries (11 + n bytes, 1 <= n <= 215).
// (origin, message_id) identifies the message along every hop: message_id is
// the origin's crosslink sequence when it first sent the message, unique
// across the origin's boots without any other state.
inline constexpr size_t kRelayFixedSize = 11;
inline constexpr size_t kRelayMaxPayload = kCrosslinkMaxPayload - kRelayFixedSize;  // 215
inline constexpr uint8_t kRelayMaxHops = 7;

struct RelayMessage {
  uint8_t origin = 0;       // who wrote the payload (1..254)
  uint8_t hop_limit = 0;    // further crosslink hops allowed, 0 .. 7 (0: ground only)
  uint8_t kind = 0;         // what the payload is, for the ground (not checked here)
  uint64_t message_id = 0;  // duplicate suppression, with origin
  uint8_t length = 0;       // 1 .. 215
  uint8_t payload[kRelayMaxPayload] = {};
};
PayloadCheck check_relay(const RelayMessage& r);
Result<size_t> encode_relay(const RelayMessage& r, uint8_t* out, size_t cap);
PayloadCheck decode_relay(const uint8_t* in, size_t len, RelayMessage& r);

// --------------------------------------------------------------------- ack
// "I accepted your frame of this type and sequence" (13 bytes), sent to that
// frame's source (never broadcast); `received` bit i: the frame numbered
// acked_sequence - 1 - i from you was accepted too (any type), which is the
// acker's replay window (ReplayTable::received_before), so one ack reports a
// burst of bulk chunks.
inline constexpr size_t kAckPayloadSize = 13;

struct CrosslinkAck {
  CrosslinkType acked_type = CrosslinkType::state_share;  // never ack
  uint64_t acked_sequence = 0;
  uint32_t received = 0;
};
// (Named apart from command_frame's encode_ack, the command reply.)
PayloadCheck check_crosslink_ack(const CrosslinkAck& a);
Result<size_t> encode_crosslink_ack(const CrosslinkAck& a, uint8_t* out, size_t cap);
PayloadCheck decode_crosslink_ack(const uint8_t* in, size_t len, CrosslinkAck& a);

// -------------------------------------------------------------------- bulk
// One chunk of a transfer of `total` bytes (13 + n bytes, 1 <= n <= 213):
// bytes offset .. offset + n - 1 of it. (source, transfer_id) names the
// transfer; chunks may differ in length and come in any order.
inline constexpr size_t kBulkFixedSize = 13;
inline constexpr size_t kBulkMaxChunk = kCrosslinkMaxPayload - kBulkFixedSize;  // 213
inline constexpr uint32_t kBulkMaxTotal = 1u << 24;                             // 16 MiB, the log flash

struct BulkChunk {
  uint32_t transfer_id = 0;
  uint8_t kind = 0;     // what is transferred, for the receiver (not checked here)
  uint32_t offset = 0;  // offset + length <= total
  uint32_t total = 0;   // 1 .. 16 MiB
  uint8_t length = 0;   // 1 .. 213
  uint8_t data[kBulkMaxChunk] = {};
};
PayloadCheck check_bulk(const BulkChunk& b);
Result<size_t> encode_bulk(const BulkChunk& b, uint8_t* out, size_t cap);
PayloadCheck decode_bulk(const uint8_t* in, size_t len, BulkChunk& b);

// ------------------------------------------------------- range calibration
// The sender's affine correction of its SX1280 ranging results with a peer,
// true = a * raw + b, with the fit's uncertainty (25 bytes).
inline constexpr size_t kRangeCalibrationSize = 25;
inline constexpr uint8_t kRangingBw406 = 0;            // 406.25 kHz
inline constexpr uint8_t kRangingBw812 = 1;            // 812.5 kHz
inline constexpr uint8_t kRangingBw1625 = 2;           // 1625 kHz
inline constexpr int32_t kCalMaxScalePpb = 100000000;  // |a - 1| <= 10 %
inline constexpr int32_t kCalMaxOffsetMm = 10000000;   // |b| <= 10 km

struct RangeCalibration {
  uint8_t peer = 0;           // the other unit of the pair (1..254), 0xFF: this unit alone
  uint8_t sf = 0;             // ranging spreading factor, 5 .. 10
  uint8_t bw = 0;             // kRangingBw*
  uint64_t gps_ms = 0;        // when the fit was made, GPS ms (48 bits)
  int32_t scale_ppb = 0;      // (a - 1) in 1e-9
  int32_t offset_mm = 0;      // b, mm
  uint16_t sigma_scale = 0;   // sigma of a, 1e-8, >= 1
  uint16_t sigma_offset = 0;  // sigma of b, cm, >= 1
  int16_t correlation = 0;    // corr(a, b) in 1/32767, |.| <= 32766 (|rho| < 1)
  uint16_t samples = 0;       // ranges in the fit, >= 2
};
PayloadCheck check_range_calibration(const RangeCalibration& c);
Result<size_t> encode_range_calibration(const RangeCalibration& c, uint8_t* out, size_t cap);
PayloadCheck decode_range_calibration(const uint8_t* in, size_t len, RangeCalibration& c);

struct RangeCalibrationSi {
  uint8_t peer = 0, sf = 0, bw = 0;
  uint64_t gps_ms = 0;
  double a = 1, b_m = 0, sigma_a = 0, sigma_b_m = 0, rho = 0;
  uint16_t samples = 0;
};
// Rounds a, b and rho to nearest, the sigmas up (at least one step, 0xFFFF
// saturated); invalid_argument for a non-finite or out-of-bounds value.
Result<RangeCalibration> quantise_calibration(const RangeCalibrationSi& c);
RangeCalibrationSi dequantise_calibration(const RangeCalibration& c);

// ------------------------------------------------------------------ frames

// The payload of a frame, by header.type: a union, so a frame is 248 bytes
// whatever its type. The members have default member initialisers, so one
// that is not in use is started with set() (placement new), not assigned.
struct CrosslinkMessage {
  CrosslinkMessage() : state{} {}
  void set(const StateShare& v) { ::new (&state) StateShare(v); }
  void set(const RangingSchedule& v) { ::new (&schedule) RangingSchedule(v); }
  void set(const RelayMessage& v) { ::new (&relay) RelayMessage(v); }
  void set(const CrosslinkAck& v) { ::new (&ack) CrosslinkAck(v); }
  void set(const BulkChunk& v) { ::new (&bulk) BulkChunk(v); }
  void set(const RangeCalibration& v) { ::new (&calibration) RangeCalibration(v); }
  union {
    StateShare state;
    RangingSchedule schedule;
    RelayMessage relay;
    CrosslinkAck ack;
    BulkChunk bulk;
    RangeCalibration calibration;
  };
};

struct CrosslinkFrame {
  CrosslinkHeader header;
  CrosslinkMessage message;
};

// crosslink_key = HMAC-SHA-256(swarm_key, "swarmsat crosslink v1"), 32 bytes.
// invalid_argument (out zeroed) for a swarm key shorter than 16 bytes.
Status derive_crosslink_key(KeyRef swarm_key, uint8_t out[kDerivedKeySize]);

// Builds and signs a frame (pass the derived crosslink key). Returns its
// length; invalid_argument for a header that breaks the rules (version,
// type, reserved flags, a source that is not a satellite id, a destination
// that is neither one nor broadcast, source == destination, an ack to
// broadcast), a message failing its type's check, or a short key; overflow
// when cap is too small. out is untouched on failure.
Result<size_t> encode_crosslink(const CrosslinkFrame& f, KeyRef crosslink_key, uint8_t* out, size_t cap);

// Why a frame is refused; one counter each. The receive path checks in this
// order and stops at the first failure (the first five reasons before the tag is
// computed, so junk costs no HMAC):
enum class CrosslinkReject : uint8_t {
  bad_length = 0,   // < 29 or > 255 bytes, or a payload length the type's layout does not allow
  bad_version,      // byte 0 is not kCrosslinkVersion
  unknown_type,     // byte 1 is not a CrosslinkType
  not_for_us,       // destination neither our id nor broadcast
  bad_source,       // source not a satellite id, or our own id (our frame reflected)
  bad_tag,          // the tag does not verify (or the key is short)
  peer_table_full,  // authentic, from a new peer, and no room left in the table
  too_old,          // authentic, sequence behind the peer's replay window
  replay,           // authentic, sequence already accepted (a duplicate)
  out_of_range,     // authentic, a field outside its bounds (reserved flags included)
};
inline constexpr size_t kCrosslinkRejectCount = 10;
const char* to_string(CrosslinkReject r);

struct CrosslinkVerdict {
  bool accepted = false;
  CrosslinkReject reason = CrosslinkReject::bad_length;  // when !accepted
  // The tag verified: the header is the sender's (accepted, and the four
  // reasons after bad_tag). A replay is authentic: the sender may have
  // missed our ack, so it may be acknowledged again, never acted on again.
  bool authentic = false;
  // Accepted, and the peer's first frame or its first of a higher epoch:
  // the moment to persist the peer's epoch (ReplayTable::restore_epoch).
  bool new_epoch = false;
};

// Every check of the receive path except the replay window and "is it for
// us" (the ground's or a monitor's decode): length, version, type, the
// type's length rule, addressing in itself (source a satellite id, not the
// destination; destination a satellite id or broadcast), tag, field ranges.
// `out` holds the header when verdict.authentic, the message when accepted.
CrosslinkVerdict decode_crosslink(const uint8_t* bytes, size_t len, KeyRef crosslink_key,
                                  CrosslinkFrame& out);

// ----------------------------------------------------------- replay window

inline constexpr size_t kCrosslinkMaxPeers = 16;
inline constexpr uint64_t kReplayWindow = 64;  // sequences per peer, one bitmap word

enum class ReplayCheck : uint8_t { fresh, replay, too_old, table_full };

// Per peer: the highest accepted sequence and a 64-bit map of which of the
// 64 sequences ending there were accepted. New peers take a free slot; a full
// table refuses new peers (evicting one would forget its window). In RAM;
// after this satellite reboots, restore_epoch() puts back persisted floors.
class ReplayTable {
 public:
  ReplayCheck check(uint8_t peer, uint64_t seq) const;
  // Records an accepted sequence (check() said fresh). True when it is the
  // peer's first or starts a higher epoch.
  bool commit(uint8_t peer, uint64_t seq);
  // After our own reboot: nothing of the peer before `epoch` is accepted
  // (too_old). False when the table is full or peer is not a satellite id.
  bool restore_epoch(uint8_t peer, uint32_t epoch);
  // Drops the peer (e.g. by ground command after it lost its boot record and
  // numbers from a lower epoch, which is refused as too_old until then).
  void forget(uint8_t peer);
  bool knows(uint8_t peer) const;
  // The peer's highest accepted sequence, or its restored floor; 0 if unknown.
  uint64_t highest(uint8_t peer) const;
  // Bit i: sequence seq - 1 - i from the peer was accepted (the ack's map).
  uint32_t received_before(uint8_t peer, uint64_t seq) const;
  size_t peer_count() const;

 private:
  enum : uint8_t { kEmpty = 0, kFloor, kLive };
  struct Slot {
    uint8_t peer = 0;
    uint8_t state = kEmpty;
    uint64_t top = 0;   // kLive: highest accepted; kFloor: lowest acceptable
    uint64_t seen = 0;  // kLive: bit i = top - i accepted
  };
  const Slot* find(uint8_t peer) const;
  Slot* find(uint8_t peer);
  Slot* find_or_add(uint8_t peer);
  Slot slots_[kCrosslinkMaxPeers];
};

// ---------------------------------------------------------------- receiver

struct CrosslinkCounters {
  uint32_t by_reason[kCrosslinkRejectCount] = {};
  uint32_t rejected = 0;  // all reasons
  uint32_t accepted = 0;
  uint32_t of(CrosslinkReject r) const { return by_reason[static_cast<size_t>(r)]; }
};

class CrosslinkReceiver {
 public:
  // crosslink_key: the derived key (derive_crosslink_key), owned by the
  // caller and outliving the receiver. own_id: this satellite (1..254; any
  // other value makes every frame not_for_us).
  CrosslinkReceiver(KeyRef crosslink_key, uint8_t own_id) : key_(crosslink_key), own_(own_id) {}

  // The whole receive path, counted once (one reason, or accepted). The
  // window moves only for an accepted frame.
  CrosslinkVerdict receive(const uint8_t* bytes, size_t len, CrosslinkFrame& out);

  const CrosslinkCounters& counters() const { return counters_; }
  ReplayTable& peers() { return peers_; }
  const ReplayTable& peers() const { return peers_; }
  uint8_t own_id() const { return own_; }

 private:
  CrosslinkVerdict count(CrosslinkVerdict v);

  KeyRef key_;
  uint8_t own_;
  ReplayTable peers_;
  CrosslinkCounters counters_;
};

// ---------------------------------------------------------------- sequencer

// The sender's numbering: epoch = this boot's boot count, which the boot
// record saved before any task ran (a boot whose save failed must not send:
// its epoch may repeat one already used). The counter is in RAM, from 0; it
// never wraps: after 2^32 frames in one boot next() refuses (overflow) until
// the next boot.
class CrosslinkSequencer {
 public:
  // first: where the counter starts (0 at boot; a test may start near the end).
  explicit CrosslinkSequencer(uint32_t epoch, uint32_t first = 0) : epoch_(epoch), issued_(first) {}
  Result<uint64_t> next();
  uint32_t epoch() const { return epoch_; }
  // The counter the next frame gets (2^32: exhausted).
  uint64_t next_counter() const { return issued_; }

 private:
  uint32_t epoch_;
  uint64_t issued_;  // the next counter value; 2^32 once exhausted
};

}  // namespace swarmsat::comms
