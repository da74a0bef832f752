// The flight log's byte formats (issue 5 item 4): the record (16-byte header
// + payload, CRC-32 over both), the 16-byte sector header, and the payloads
// of the record types the firmware defines. Pure codecs, shared by the store
// (firmware/log/log_store), the tests and ground tools. Layouts, byte by
// byte, and golden vectors: docs/formats/log-records.md.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::flight_log {

// --- records -----------------------------------------------------------------

// The type is the low nibble of a record's first byte, whose high nibble is
// the tag 0xA: a first byte of 0xFF (erased) or 0x00 is never a record.
// 7..15 are reserved for later types; the store carries them like the others.
enum class RecordType : uint8_t {
  gps_fix = 1,          // opaque for now (the GPS driver defines it)
  ranging = 2,          // RangeRecord: one SX1280 ranging exchange (firmware/tasks/sband_task)
  crosslink_stats = 3,  // opaque for now (the crosslink task defines it)
  dosimeter = 4,        // DosimeterSample
  power_sample = 5,     // PowerSample
  event = 6,            // EventRecord
  nav_state = 7,        // NavStateRecord: the orbit EKF's estimate
};
inline constexpr uint8_t kRecordTag = 0xA0;
inline constexpr uint8_t kMaxRecordType = 15;
inline constexpr size_t kRecordHeaderSize = 16;
inline constexpr size_t kMaxPayload = 200;
inline constexpr size_t kMaxRecordSize = kRecordHeaderSize + kMaxPayload;
inline constexpr uint64_t kMaxTimestampMs = (uint64_t{1} << 48) - 1;  // 48-bit field: 8900 years

constexpr uint16_t type_bit(RecordType t) { return static_cast<uint16_t>(1u << static_cast<uint8_t>(t)); }
constexpr uint16_t type_bit(uint8_t t) { return static_cast<uint16_t>(1u << (t & 15)); }
inline constexpr uint16_t kAllTypes = 0xFFFE;  // types 1..15

struct RecordHeader {
  uint8_t type = 0;          // 1..15
  uint8_t length = 0;        // payload bytes, 0..kMaxPayload
  uint32_t seq = 0;          // strictly increasing along the log
  uint64_t timestamp_ms = 0; // spacecraft time, 48 bits
  uint32_t crc = 0;          // CRC-32 of header bytes 0..11 and the payload
  size_t size() const { return kRecordHeaderSize + length; }
};

// Writes the record into out[0 .. 16 + len) and returns its size; 0 (and
// nothing written) for a type outside 1..15, len > kMaxPayload, a timestamp
// past 48 bits or cap too small. payload may be null only when len is 0.
size_t encode_record(uint8_t type, uint32_t seq, uint64_t timestamp_ms, const uint8_t* payload,
                     size_t len, uint8_t* out, size_t cap);
// The 16 header bytes: false unless the tag, type and length are well formed.
// The CRC is not checked (it needs the payload).
bool parse_record_header(const uint8_t* in, RecordHeader& h);
// The CRC of a parsed header with its payload (h.length bytes).
bool record_crc_ok(const RecordHeader& h, const uint8_t* header_bytes, const uint8_t* payload);
// A whole record at in[0 .. avail): header, length within avail, CRC. On
// success *payload points at in + 16.
bool decode_record(const uint8_t* in, size_t avail, RecordHeader& h, const uint8_t** payload);

// --- sector header -------------------------------------------------------------

inline constexpr uint32_t kSectorMagic = 0x474C5753u;  // "SWLG" little-endian
inline constexpr uint8_t kLogFormatVersion = 1;
inline constexpr size_t kSectorHeaderSize = 16;

// `epoch` numbers the sector's preparation (erase + header) along the ring:
// each prepared sector gets the previous one's epoch + 1. sector_log2 is the
// erase unit (12 for 4 KiB).
void encode_sector_header(uint32_t epoch, uint8_t sector_log2, uint8_t out[kSectorHeaderSize]);
// False unless magic, version, sector size, reserved bytes and CRC check out.
bool decode_sector_header(const uint8_t in[kSectorHeaderSize], uint8_t sector_log2, uint32_t& epoch);

// --- payloads ------------------------------------------------------------------
// Decoders accept payloads longer than their layout (a later version may
// append fields) and refuse shorter ones.

// power_sample: the power system at one instant (14 bytes).
struct PowerSample {
  uint16_t battery_mv = 0;
  int16_t battery_ma = 0;       // + charging, - discharging
  uint16_t solar_mv = 0;
  uint16_t solar_ma = 0;
  uint16_t bus_mv = 0;          // regulated system rail
  int16_t battery_temp_cc = 0;  // centi-degrees Celsius
  uint8_t mode = 0;             // app::Mode at the sample
  uint8_t flags = 0;            // kPower* bits
};
inline constexpr size_t kPowerSampleSize = 14;
inline constexpr uint8_t kPowerCharging = 0x01;
inline constexpr uint8_t kPowerSunlit = 0x02;
inline constexpr uint8_t kPowerLowBattery = 0x04;
inline constexpr uint8_t kPowerHeaterOn = 0x08;
void encode_power_sample(const PowerSample& p, uint8_t out[kPowerSampleSize]);
bool decode_power_sample(const uint8_t* in, size_t len, PowerSample& p);

// dosimeter: one reading of a total-ionizing-dose sensor (12 bytes).
struct DosimeterSample {
  uint8_t channel = 0;          // sensor index
  uint8_t flags = 0;            // kDose* bits
  uint16_t raw_mv = 0;          // ADC reading
  uint32_t dose_ugy = 0;        // accumulated dose estimate, micro-gray
  int16_t sensor_temp_cc = 0;   // centi-degrees Celsius
  uint16_t rate_ugy_per_h = 0;  // dose rate estimate, saturating
};
inline constexpr size_t kDosimeterSampleSize = 12;
inline constexpr uint8_t kDoseSaturated = 0x01;  // reading at the ADC's limit
inline constexpr uint8_t kDoseAdcError = 0x02;   // no reading: raw_mv is 0
void encode_dosimeter_sample(const DosimeterSample& d, uint8_t out[kDosimeterSampleSize]);
bool decode_dosimeter_sample(const uint8_t* in, size_t len, DosimeterSample& d);

// event: something that happened, with two arguments and optional text
// (12 bytes + text; the text is the rest of the payload, not terminated).
enum class EventSeverity : uint8_t { debug = 0, info = 1, warning = 2, error = 3, critical = 4 };
inline constexpr size_t kEventFixedSize = 12;
inline constexpr size_t kMaxEventText = 64;
struct EventRecord {
  uint16_t code = 0;  // what happened (the emitting subsystem's numbering)
  EventSeverity severity = EventSeverity::info;
  uint8_t source = 0;  // emitting subsystem / task id
  uint32_t arg0 = 0;
  uint32_t arg1 = 0;
  uint8_t text_len = 0;  // 0..kMaxEventText
  char text[kMaxEventText] = {};
};
// Returns the payload size (12 + text_len), or 0 when text_len is too long,
// the severity unknown or cap too small.
size_t encode_event(const EventRecord& e, uint8_t* out, size_t cap);
// False for a short payload, an unknown severity or text longer than
// kMaxEventText.
bool decode_event(const uint8_t* in, size_t len, EventRecord& e);

// nav_state: the on-board orbit estimate (firmware/tasks/nav_task) at its
// own GPS time, ECEF, with the filter's covariance diagonal (76 bytes;
// floats are IEEE 754 binary32, little-endian like the rest).
struct NavStateRecord {
  uint64_t gps_ms = 0;      // ms since the GPS epoch (1980-01-06)
  int32_t pos_cm[3] = {};   // ECEF position, cm
  int32_t vel_mm_s[3] = {}; // ECEF velocity, mm/s
  float drag_b = 0;         // B = c_D A / m, m^2/kg
  float srp_c = 0;          // C_srp, m/s^2
  float variance[8] = {};   // x y z (inertial, m^2), vx vy vz ((m/s)^2), B, C_srp
  uint16_t fixes = 0;       // fixes used since the last record (saturating)
  uint16_t rejected = 0;    // scalar measurements gated out since the last record
};
inline constexpr size_t kNavStateSize = 76;
void encode_nav_state(const NavStateRecord& n, uint8_t out[kNavStateSize]);
bool decode_nav_state(const uint8_t* in, size_t len, NavStateRecord& n);

// ranging: one SX1280 two-way ranging exchange as the master saw it
// (firmware/tasks/sband_task), raw so the ground can recalibrate, with the
// on-board calibrated range and the reference distance from both ends'
// states when known (36 bytes, little-endian; rssi a binary32).
inline constexpr uint8_t kRangeFlagReference = 0x01;  // reference_mm is valid
inline constexpr uint8_t kRangeFlagChaser = 0x02;     // fed to the own filter (relative navigation)
struct RangeRecord {
  uint64_t gps_ms = 0;        // GPS ms of the exchange, 0 when unknown (48 bits)
  uint8_t peer = 0;           // the slave
  uint8_t sf = 0;             // spreading factor
  uint8_t bw = 0;             // comms::kRangingBw*: 0 406.25, 1 812.5, 2 1625 kHz
  uint8_t flags = 0;          // kRangeFlag*
  int32_t raw = 0;            // the 24-bit raw result, sign-extended
  int32_t distance_mm = 0;    // raw converted for the bandwidth (uncalibrated)
  int32_t calibrated_mm = 0;  // after the on-board affine calibration
  int32_t reference_mm = 0;   // |own - teammate| from the two states (flag bit 0)
  float rssi_dbm = 0;
  int32_t freq_error_hz = 0;
  uint16_t calibration = 0;   // the Rx/Tx delay value programmed
};
inline constexpr size_t kRangeRecordSize = 36;
void encode_range(const RangeRecord& r, uint8_t out[kRangeRecordSize]);
bool decode_range(const uint8_t* in, size_t len, RangeRecord& r);

}  // namespace swarmsat::flight_log
