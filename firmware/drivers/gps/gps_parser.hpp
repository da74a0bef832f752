// Byte-stream parser for the SkyTraq S1216 (hardware-facts §4): NMEA 0183
// sentences (GGA, RMC, GSA decoded; others counted and ignored) and SkyTraq
// binary frames (0xA8 navigation data, 0x83 ACK, 0x84 NACK decoded) in any
// interleaving, one byte at a time, exactly as the UART delivers them.
//
// Framing. Outside a frame, '$' starts a sentence and A0 A1 a binary frame;
// every other byte is garbage (counted). A sentence is printable ASCII up to
// '*', two hex digits and CR LF, at most kMaxSentence bytes; a binary frame
// has a length of 1..kMaxBinaryPayload, its XOR checksum and 0D 0A. The
// bytes of a candidate frame are kept; when it fails (bad byte, too long,
// checksum, trailer) they are scanned again from the byte after its start,
// so a frame that a truncated one had swallowed is still found. Each failure
// moves the start on by at least one byte: the work per input byte is
// bounded by the longest frame.
//
// Commit rule. A frame is decoded into a scratch record; the fix is committed
// (last_fix(), the listener's on_fix) only when the whole frame is valid and
// every field is in range (bounds below and in docs/formats/gps.md). A
// checksum-valid frame with an absurd field commits nothing and raises
// a range counter. NMEA sentences are gathered per epoch (same UTC time):
// an epoch is committed once it has both GGA and RMC (with the latest GSA),
// or when a sentence of a new time starts the next epoch, or at finish().
// One rejected sentence spoils its whole epoch.
//
// time_valid and fix_valid are separate: a receiver without a position
// still reports time (binary: GPS week and time of week; NMEA: RMC's date
// and time), committed as a time-only record (fix_valid false, no position).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::drivers {

enum class GpsSource : uint8_t { binary = 0, nmea = 1 };
enum class GpsFixMode : uint8_t { none = 0, fix_2d = 1, fix_3d = 2, fix_3d_dgps = 3 };
const char* to_string(GpsFixMode m);

// Bounds of a committed record (docs/formats/gps.md says why).
namespace gps_limits {
inline constexpr int64_t kMinRadiusCm = 600000000;    // |ECEF| >= 6000 km
inline constexpr int64_t kMaxRadiusCm = 800000000;    // |ECEF| <= 8000 km (LEO up to ~1600 km)
inline constexpr int64_t kMaxSpeedCmS = 1000000;      // |v| <= 10 km/s
inline constexpr int32_t kMinAltitudeCm = -100000;    // -1 km
inline constexpr int32_t kMaxAltitudeCm = 170000000;  // 1700 km
// |ECEF| minus ellipsoid height lies between the polar and equatorial
// radii (6356.752 and 6378.137 km), give or take the tilt of the normal.
inline constexpr int64_t kMinSurfaceRadiusCm = 635600000;
inline constexpr int64_t kMaxSurfaceRadiusCm = 637900000;
inline constexpr uint16_t kMinWeek = 1700;     // 2012-08: older than any Venus8 capture
inline constexpr uint16_t kMaxWeek = 4095;     // 2058
inline constexpr uint32_t kWeekCs = 60480000;  // time of week < 604800 s
inline constexpr uint16_t kMaxDop = 9999;      // 99.99: receivers' "no DOP"
inline constexpr uint8_t kMaxSatellites = 99;
inline constexpr uint32_t kMaxCourseCdeg = 36000;
}  // namespace gps_limits

// One committed record. Integer fields in the units the receiver gives.
struct GpsFix {
  GpsSource source = GpsSource::binary;
  bool time_valid = false;  // binary: week + TOW; NMEA: RMC date + time
  bool fix_valid = false;   // position (and velocity, binary) below are meaningful
  GpsFixMode mode = GpsFixMode::none;
  uint8_t satellites = 0;  // used in the fix (binary: SVs in fix; NMEA: GGA)

  // Binary: GPS time.
  bool has_gps_time = false;
  uint16_t gps_week = 0;
  uint32_t tow_cs = 0;  // time of week, 0.01 s
  // NMEA: UTC (date from RMC, time of day from GGA/RMC).
  bool has_utc_date = false;
  uint16_t utc_year = 0;
  uint8_t utc_month = 0, utc_day = 0;
  bool has_utc_time = false;
  uint32_t utc_ms_of_day = 0;

  bool has_ecef = false;  // binary only
  int32_t ecef_cm[3] = {};
  int32_t ecef_vel_cm_s[3] = {};
  bool has_geodetic = false;
  int32_t lat_e7 = 0, lon_e7 = 0;  // 1e-7 degree
  bool has_alt_ellipsoid = false;
  int32_t alt_ellipsoid_cm = 0;
  bool has_alt_msl = false;
  int32_t alt_msl_cm = 0;
  bool has_ground_track = false;  // NMEA RMC
  uint32_t speed_cm_s = 0;
  uint32_t course_cdeg = 0;  // 0.01 degree
  // Dilutions of precision x100; 0 = not in the stream.
  uint16_t gdop = 0, pdop = 0, hdop = 0, vdop = 0, tdop = 0;
};

// Why a frame or sentence was thrown away.
enum class GpsReject : uint8_t {
  nmea_framing = 0,   // bad byte in a sentence, missing '*' hex or CR LF, cut short
  nmea_too_long,      // no end within kMaxSentence bytes
  nmea_checksum,      // '*hh' does not match
  nmea_syntax,        // checksum fine, a field is malformed or missing
  nmea_range,         // checksum fine, a field is out of range
  nmea_inconsistent,  // the sentences of one epoch disagree, or one of them was rejected
  bin_length,         // payload length 0 or above kMaxBinaryPayload
  bin_checksum,
  bin_trailer,       // no 0D 0A after the checksum
  bin_field_length,  // a known message with the wrong length
  bin_range,         // checksum fine, a field is out of range
  truncated,         // a frame still open at finish() (end of stream, power off)
  count_
};
inline constexpr size_t kGpsRejectCount = static_cast<size_t>(GpsReject::count_);
const char* to_string(GpsReject r);

struct GpsCounters {
  uint64_t bytes = 0;
  uint64_t garbage_bytes = 0;   // outside any frame (noise, a lost sync)
  uint32_t sentences = 0;       // NMEA sentences with a good checksum
  uint32_t binary_frames = 0;   // binary frames with a good checksum and trailer
  uint32_t ignored = 0;         // good frames of a type not decoded (GSV, 0x80, ...)
  uint32_t fixes = 0;           // records committed (fix or time only)
  uint32_t position_fixes = 0;  // ... of which fix_valid
  uint32_t empty_epochs = 0;    // valid but neither time nor fix: nothing committed
  uint32_t acks = 0;
  uint32_t nacks = 0;
  uint32_t rejected[kGpsRejectCount] = {};
  uint32_t total_rejected() const {
    uint32_t n = 0;
    for (uint32_t r : rejected) n += r;  // cppcheck-suppress useStlAlgorithm
    return n;
  }
};

// Told of every commit and every configuration reply, in stream order.
class GpsListener {
 public:
  virtual void on_fix(const GpsFix& fix) = 0;
  virtual void on_reply(uint8_t msg_id, bool ack) = 0;

 protected:
  ~GpsListener() = default;
};

// What one NMEA sentence says, between decoding and its epoch's commit.
namespace gps_detail {
struct Gga {
  uint8_t quality = 0, satellites = 0;
  uint16_t hdop = 0;
  bool has_position = false, has_alt = false, has_sep = false;
  int32_t lat_e7 = 0, lon_e7 = 0, alt_msl_cm = 0, sep_cm = 0;
};
struct Rmc {
  bool active = false;  // status A and mode not N
  bool has_position = false, has_date = false, has_track = false;
  int32_t lat_e7 = 0, lon_e7 = 0;
  uint16_t year = 0;
  uint8_t month = 0, day = 0;
  uint32_t speed_cm_s = 0, course_cdeg = 0;
};
struct Gsa {
  uint8_t fix_type = 1;  // 1 none, 2 2D, 3 3D
  uint16_t pdop = 0, hdop = 0, vdop = 0;
};
}  // namespace gps_detail

class GpsParser {
 public:
  static constexpr size_t kMaxSentence = 120;       // NMEA says 82; margin for long GSA/GSV
  static constexpr size_t kMaxBinaryPayload = 128;  // 0xA8 is 59; longer messages are not ours
  static constexpr size_t kMaxFields = 24;

  explicit GpsParser(GpsListener* listener = nullptr) : listener_(listener) {}
  void set_listener(GpsListener* listener) { listener_ = listener; }

  void feed(uint8_t byte);
  void feed(const uint8_t* data, size_t len) {
    for (size_t i = 0; i < len; ++i) feed(data[i]);
  }
  // End of stream (power off, end of a capture): a frame in progress is
  // counted as cut short and the pending NMEA epoch is committed if valid.
  void finish();
  // Forget everything in flight (counters and the last fix stay).
  void reset();

  const GpsFix& last_fix() const { return last_; }
  uint32_t fix_count() const { return counters_.fixes; }
  const GpsCounters& counters() const { return counters_; }

 private:
  enum class State : uint8_t {
    hunt,
    bin_sync2,
    bin_len_hi,
    bin_len_lo,
    bin_payload,
    bin_cs,
    bin_end1,
    bin_end2,
    nmea_body,
    nmea_cs1,
    nmea_cs2,
    nmea_end1,
    nmea_end2,
  };
  struct Epoch {
    bool open = false, spoiled = false, has_time = false;
    uint32_t ms = 0;
    bool has_gga = false, has_rmc = false;
    gps_detail::Gga gga;
    gps_detail::Rmc rmc;
  };
  void step(uint8_t b);
  // The candidate frame failed: count `why` (none for a lost sync, which is
  // only garbage) and scan its bytes again from the second.
  void fail(const GpsReject* why);
  void fail(GpsReject why) { fail(&why); }
  void run_rescan();
  // A frame was accepted: back to hunting.
  void end_frame() {
    state_ = State::hunt;
    frame_len_ = 0;
  }
  void on_sentence();
  void on_binary();
  void decode_nav(const uint8_t* m, size_t len);
  // Puts a time-bearing sentence into the epoch of its time (a new time
  // closes the open epoch first).
  void join_epoch(bool has_time, uint32_t ms);
  void close_epoch();
  void commit(const GpsFix& fix);
  void reject(GpsReject why) { ++counters_.rejected[static_cast<size_t>(why)]; }

  GpsListener* listener_;
  State state_ = State::hunt;
  uint8_t frame_[kMaxBinaryPayload + 8] = {};  // the candidate frame's bytes so far
  size_t frame_len_ = 0;
  uint16_t payload_len_ = 0;
  uint8_t nmea_cs_ = 0;
  uint8_t nmea_cs_rx_ = 0;
  size_t nmea_star_ = 0;  // index of '*' in frame_
  // The bytes of a failed candidate being scanned again: frame_[1..] copied.
  uint8_t rescan_[kMaxBinaryPayload + 8] = {};
  size_t rescan_len_ = 0;
  size_t rescan_pos_ = 0;
  bool rescanning_ = false;
  bool gsa_bad_ = false;     // a rejected GSA since the last NMEA commit
  bool spoil_next_ = false;  // a rejected sentence whose time was unreadable
  Epoch epoch_;
  gps_detail::Gsa gsa_;
  bool gsa_fresh_ = false;  // a GSA since the last NMEA commit
  GpsFix scratch_;
  GpsFix last_;
  GpsCounters counters_;
};

}  // namespace swarmsat::drivers
