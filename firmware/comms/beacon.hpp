// The V-R3x beacon: 45 bytes, big-endian, byte-compatible with the flown
// V-R3x beacon (reference: ../shared/reference/vr3x-beacon.md). The schema is
// docs/formats/beacon.md; in code it exists once, as the field tables below
// (kBeaconFields and one table per rotating summary). encode_beacon() and
// decode_beacon() are loops over those tables, and tests/unit/test_beacon.cpp
// checks that the tables tile the packet bit for bit and that the doc's
// tables list exactly these fields.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/core/result.hpp"

namespace swarmsat::comms {

inline constexpr size_t kBeaconSize = 45;
inline constexpr size_t kBeaconHeaderSize = 4;      // RadioHead header: packet bytes 0..3
inline constexpr size_t kBeaconSummaryOffset = 32;  // packet byte of the rotating summary
inline constexpr size_t kBeaconSummarySize = 9;
inline constexpr size_t kBeaconCheckOffset = 44;  // XOR of packet bytes 4..43 (body 0..39)
inline constexpr uint8_t kBeaconBroadcast = 0xFF;

// A beacon as heard in a listening slot (a teammate's, or any satellite's):
// beacon-sized and broadcast. Never a command, which is addressed to one
// satellite id (never 0xFF).
constexpr bool is_broadcast_beacon(const uint8_t* p, size_t len) {
  return len == kBeaconSize && p != nullptr && p[0] == kBeaconBroadcast;
}

// The flown satellite ids (littlefoot, petrie, cera). Ours are configured;
// decode_beacon() takes the list it accepts.
inline constexpr uint8_t kVr3xSatelliteIds[] = {0x3A, 0x3B, 0x3C};

inline constexpr uint8_t kSelectorRadiation = 0x52;  // 'R'
inline constexpr uint8_t kSelectorRangeFirst = 0x3A;
inline constexpr uint8_t kSelectorRangeLast = 0x3C;
inline constexpr uint8_t kSelectorCrosslinkFirst = 0xFA;
inline constexpr uint8_t kSelectorCrosslinkLast = 0xFC;
inline constexpr uint8_t kSelectorGps = 0xA8;
// Ours (selectors the flown layout leaves free), alternating beacon by beacon.
inline constexpr uint8_t kSelectorHealth = 0x48;    // 'H'
inline constexpr uint8_t kSelectorCommands = 0x43;  // 'C'
inline constexpr uint8_t kSelectorNav = 0x4E;       // 'N'

// Packet byte 20, bits 7..5. Values 4, 5 and 7 are not named by the flown
// layout; they decode to the numeric value and re-encode unchanged.
enum class MissionPhase : uint8_t { init = 0, cruise = 1, late = 2, experimental = 3, shutdown = 6 };

// Rotating summaries (packet bytes 32..40). Engineering units in the names.
struct RadiationSummary {  // selector 0x52 'R'
  double dosimeter1_v = 0;
  double temperature_c = 0;
  double dosimeter2_v = 0;
};
struct RangeSummary {  // selector 0x3A..0x3C: ranging with that satellite
  uint32_t good_exchanges = 0;  // u16
  uint32_t bad_exchanges = 0;   // u8
  uint32_t last_range_raw = 0;  // u24, units not stated by the flown layout
  uint32_t freq_error_raw = 0;  // u24, units not stated by the flown layout
};
struct CrosslinkSummary {  // selector 0xFA..0xFC: crosslink with (selector & 0x0F) | 0x30
  uint32_t good_uhf = 0;    // u8
  uint32_t good_sband = 0;  // u8
  uint64_t last_time_ms = 0;  // u40
  double uhf_rssi_dbm = 0;    // raw - 137
  double sband_rssi_dbm = 0;  // -raw / 2
};
struct GpsSummary {  // selector 0xA8
  uint32_t time_of_week_s = 0;  // u24
  double ecef_x_km = 0;         // (raw - 32768) * 8000 / 32768
  double ecef_y_km = 0;
  double ecef_z_km = 0;
};

// Ours: the scheduler's health, so a ground station sees overruns and load.
struct HealthSummary {  // selector 0x48 'H'
  uint32_t overruns = 0;      // u16, saturates: every task's missed slots since boot
  uint32_t cpu_permille = 0;  // u16, saturates: busy time / uptime
  uint32_t worst_run_us = 0;  // u24, saturates (16.7 s): the longest run of any task
  uint32_t reset_cause = 0;   // u8: hal::ResetCause of this boot
  uint32_t mode = 0;          // u8: app::Mode
};
// Ours: the ground-command path (DESIGN.md §7: rejections are beaconed),
// counts since boot by comms::Reject, each a u8 that saturates.
struct CommandSummary {  // selector 0x43 'C'
  uint32_t malformed = 0;
  uint32_t wrong_satellite = 0;
  uint32_t bad_tag = 0;
  uint32_t replay = 0;
  uint32_t unknown_command = 0;
  uint32_t bad_length = 0;
  uint32_t out_of_bounds = 0;
  uint32_t storage_error = 0;
  uint32_t accepted = 0;
};

// Ours: the on-board orbit filter (firmware/tasks/nav_task, issue 6).
struct NavSummary {  // selector 0x4E 'N'
  uint32_t status = 0;        // u8: 0 no estimate, 1 converging, 2 tracking, 3 coasting
  uint32_t fixes = 0;         // u16, saturates: fixes used since boot
  uint32_t pos_sigma_dm = 0;  // u16, saturates: sqrt of the position variances' sum, 0.1 m
  uint32_t vel_sigma_mm_s = 0;  // u16, saturates: likewise for the velocity, mm/s
  uint32_t age_s = 0;         // u8, saturates: since the last fix used
  uint32_t rejected = 0;      // u8, saturates: measurements gated out since boot
};

enum class SummaryKind : uint8_t { radiation, range, crosslink, gps, raw, health, commands, nav };

// Which summary a selector announces; raw for selectors we do not know.
constexpr SummaryKind summary_kind_for(uint8_t selector) {
  if (selector == kSelectorRadiation) return SummaryKind::radiation;
  if (selector >= kSelectorRangeFirst && selector <= kSelectorRangeLast) return SummaryKind::range;
  if (selector >= kSelectorCrosslinkFirst && selector <= kSelectorCrosslinkLast)
    return SummaryKind::crosslink;
  if (selector == kSelectorGps) return SummaryKind::gps;
  if (selector == kSelectorHealth) return SummaryKind::health;
  if (selector == kSelectorCommands) return SummaryKind::commands;
  if (selector == kSelectorNav) return SummaryKind::nav;
  return SummaryKind::raw;
}

// A tagged struct: `kind` says which member is meaningful, and must agree
// with summary_kind_for(selector). On decode `raw` always holds the nine
// bytes as received, whatever the kind; on encode it is used only for kind
// raw (a selector we do not know).
struct Summary {
  SummaryKind kind = SummaryKind::raw;
  uint8_t selector = 0;
  RadiationSummary radiation{};
  RangeSummary range{};
  CrosslinkSummary crosslink{};
  GpsSummary gps{};
  HealthSummary health{};
  CommandSummary commands{};
  NavSummary nav{};
  uint8_t raw[kBeaconSummarySize] = {};

  // The other satellite of a range or crosslink summary, else 0.
  constexpr uint8_t peer() const {
    if (kind == SummaryKind::range) return selector;
    if (kind == SummaryKind::crosslink) return static_cast<uint8_t>((selector & 0x0F) | 0x30);
    return 0;
  }
  static Summary of(const RadiationSummary& r);
  static Summary ranging_with(uint8_t peer_id, const RangeSummary& r);  // peer 0x3A..0x3C
  static Summary crosslink_with(uint8_t peer_id, const CrosslinkSummary& c);  // peer 0x3A..0x3C
  static Summary of(const GpsSummary& g);
  static Summary of(const HealthSummary& h);
  static Summary of(const CommandSummary& c);
  static Summary of(const NavSummary& n);
  static Summary unknown(uint8_t selector, const uint8_t bytes[kBeaconSummarySize]);
};

// Engineering values. Integer counters are wider than on the wire: the
// encoder saturates them at the field's maximum (boot count and packet id
// wrap instead, as flown). Scaled values are doubles (the beacon is built once
// per 30 s, so the SAMD51's software doubles cost nothing that matters, and
// the 24-bit summaries need more than a float's mantissa).
struct Beacon {
  // Header (RadioHead).
  uint8_t destination = kBeaconBroadcast;
  uint8_t satellite_id = kVr3xSatelliteIds[0];
  uint32_t packet_id = 0;  // wraps mod 256
  uint8_t header_flags = 0;
  // Body.
  uint32_t boot_count = 0;  // wraps mod 256
  uint64_t time_ms = 0;     // u40, saturates
  uint32_t vbus_resets = 0;
  uint32_t state_errors = 0;
  uint32_t time_rollovers = 0;
  uint32_t timeouts = 0;
  uint32_t gs_messages_received = 0;
  double solar_current_ma = 0;  // 2 mA per count; meaningful only when solar_charging
  uint32_t err_discovery = 0;   // task error nibbles: 0..15, saturate
  uint32_t err_crosslink = 0;
  uint32_t err_idle = 0;
  uint32_t err_beacon = 0;
  uint32_t err_radiation = 0;
  uint32_t err_downlink = 0;
  uint32_t ranging_errors = 0;  // nibble
  uint8_t flags2_reserved = 0;  // packet byte 19 bits 3..1, unassigned, kept as received
  bool gps_fix = false;
  MissionPhase phase = MissionPhase::init;
  bool low_battery_timeout = false;
  bool mesh_leader = false;
  bool gps_on = false;
  bool solar_charging = false;
  bool low_battery = false;
  double gyro_x_dps = 0;  // (raw - 128) * 0.234375
  double gyro_y_dps = 0;
  double gyro_z_dps = 0;
  double battery_percent = 0;
  uint32_t radiation_file = 0;  // u16 data file numbers
  uint32_t range_file = 0;
  uint32_t gps_file = 0;
  Summary summary{};
  double last_gs_rssi_dbm = -137;  // raw - 137
  uint32_t downlink_count = 0;
  uint32_t crc_errors = 0;
};

// ---------------------------------------------------------------------------
// The field table.

// What a table entry is. `value` fields convert to and from one member;
// the other kinds are handled by the codec itself.
enum class FieldKind : uint8_t {
  value,     // an integer, flag, phase or scaled member
  selector,  // Beacon::summary.selector
  summary,   // the nine summary bytes, laid out by the selector's own table
  check,     // XOR of packet bytes 4..43
};
enum class Overflow : uint8_t { saturate, wrap };

// A pointer to one member of S, of one of the types the codec converts.
template <class S>
struct MemberRef {
  enum class Type : uint8_t { none, u8, u32, u64, boolean, phase, f64 };
  Type type;
  union {
    uint8_t S::*u8;
    uint32_t S::*u32;
    uint64_t S::*u64;
    bool S::*boolean;
    MissionPhase S::*phase;
    double S::*f64;
  };
  constexpr MemberRef() : type(Type::none), u8(nullptr) {}
  constexpr MemberRef(uint8_t S::*m) : type(Type::u8), u8(m) {}           // NOLINT
  constexpr MemberRef(uint32_t S::*m) : type(Type::u32), u32(m) {}        // NOLINT
  constexpr MemberRef(uint64_t S::*m) : type(Type::u64), u64(m) {}        // NOLINT
  constexpr MemberRef(bool S::*m) : type(Type::boolean), boolean(m) {}    // NOLINT
  constexpr MemberRef(MissionPhase S::*m) : type(Type::phase), phase(m) {}  // NOLINT
  constexpr MemberRef(double S::*m) : type(Type::f64), f64(m) {}          // NOLINT
};

// One field: `size` bytes at `offset` (from the start of the packet, or of
// the summary for summary tables) read as a big-endian integer; the field is
// its bits [shift, shift + width). Scaled (double) members are
// engineering = raw * scale + add.
template <class S>
struct FieldSpec {
  const char* name;
  uint8_t offset;
  uint8_t size;
  uint8_t shift;
  uint8_t width;
  FieldKind kind;
  Overflow overflow;
  double scale;
  double add;
  MemberRef<S> member;
};

namespace schema {
// Whole bytes, integer or flag member.
template <class S, class M>
constexpr FieldSpec<S> bytes(const char* name, uint8_t off, uint8_t size, M S::*m,
                             Overflow ov = Overflow::saturate) {
  return {name, off, size, 0, static_cast<uint8_t>(size * 8), FieldKind::value, ov, 1.0, 0.0, m};
}
// Bits [shift, shift + width) of the byte at `off`.
template <class S, class M>
constexpr FieldSpec<S> bits(const char* name, uint8_t off, uint8_t shift, uint8_t width, M S::*m,
                            Overflow ov = Overflow::saturate) {
  return {name, off, 1, shift, width, FieldKind::value, ov, 1.0, 0.0, m};
}
// Whole bytes, engineering = raw * scale + add.
template <class S>
constexpr FieldSpec<S> scaled(const char* name, uint8_t off, uint8_t size, double S::*m,
                              double scale, double add) {
  return {name, off, size, 0, static_cast<uint8_t>(size * 8), FieldKind::value, Overflow::saturate,
          scale, add, m};
}
template <class S>
constexpr FieldSpec<S> special(const char* name, uint8_t off, uint8_t size, FieldKind k) {
  return {name, off, size, 0, static_cast<uint8_t>(size * 8), k, Overflow::saturate, 1.0, 0.0, {}};
}

// Scalings of the flown layout, written as the reference states them.
inline constexpr double kGyroScale = 0.234375;             // deg/s per count
inline constexpr double kGyroAdd = -128 * kGyroScale;       // (raw - 128) * 0.234375
inline constexpr double kAdcVoltsPerCount = 1.49012e-7;     // radiation board ADC
inline constexpr double kTempScale = kAdcVoltsPerCount * 1000.0 * 0.403;  // °C per count
inline constexpr double kTempAdd = -129.00 * 0.403 + 25.0;                // -(129 - mV) * 0.403 + 25
inline constexpr double kEcefScale = 8000.0 / 32768.0;      // km per count
inline constexpr double kEcefAdd = -32768 * kEcefScale;     // (raw - 32768) * 8000 / 32768
}  // namespace schema

// Packet bytes 0..44, in order (within a byte, high bits first).
inline constexpr FieldSpec<Beacon> kBeaconFields[] = {
    schema::bytes("destination", 0, 1, &Beacon::destination),
    schema::bytes("satellite_id", 1, 1, &Beacon::satellite_id),
    schema::bytes("packet_id", 2, 1, &Beacon::packet_id, Overflow::wrap),
    schema::bytes("header_flags", 3, 1, &Beacon::header_flags),
    schema::bytes("boot_count", 4, 1, &Beacon::boot_count, Overflow::wrap),
    schema::bytes("time_ms", 5, 5, &Beacon::time_ms),
    schema::bytes("vbus_resets", 10, 1, &Beacon::vbus_resets),
    schema::bytes("state_errors", 11, 1, &Beacon::state_errors),
    schema::bytes("time_rollovers", 12, 1, &Beacon::time_rollovers),
    schema::bytes("timeouts", 13, 1, &Beacon::timeouts),
    schema::bytes("gs_messages_received", 14, 1, &Beacon::gs_messages_received),
    schema::scaled("solar_current_ma", 15, 1, &Beacon::solar_current_ma, 2.0, 0.0),
    schema::bits("err_discovery", 16, 4, 4, &Beacon::err_discovery),
    schema::bits("err_crosslink", 16, 0, 4, &Beacon::err_crosslink),
    schema::bits("err_idle", 17, 4, 4, &Beacon::err_idle),
    schema::bits("err_beacon", 17, 0, 4, &Beacon::err_beacon),
    schema::bits("err_radiation", 18, 4, 4, &Beacon::err_radiation),
    schema::bits("err_downlink", 18, 0, 4, &Beacon::err_downlink),
    schema::bits("ranging_errors", 19, 4, 4, &Beacon::ranging_errors),
    schema::bits("flags2_reserved", 19, 1, 3, &Beacon::flags2_reserved, Overflow::wrap),
    schema::bits("gps_fix", 19, 0, 1, &Beacon::gps_fix),
    schema::bits("phase", 20, 5, 3, &Beacon::phase),
    schema::bits("low_battery_timeout", 20, 4, 1, &Beacon::low_battery_timeout),
    schema::bits("mesh_leader", 20, 3, 1, &Beacon::mesh_leader),
    schema::bits("gps_on", 20, 2, 1, &Beacon::gps_on),
    schema::bits("solar_charging", 20, 1, 1, &Beacon::solar_charging),
    schema::bits("low_battery", 20, 0, 1, &Beacon::low_battery),
    schema::scaled("gyro_x_dps", 21, 1, &Beacon::gyro_x_dps, schema::kGyroScale, schema::kGyroAdd),
    schema::scaled("gyro_y_dps", 22, 1, &Beacon::gyro_y_dps, schema::kGyroScale, schema::kGyroAdd),
    schema::scaled("gyro_z_dps", 23, 1, &Beacon::gyro_z_dps, schema::kGyroScale, schema::kGyroAdd),
    schema::scaled("battery_percent", 24, 1, &Beacon::battery_percent, 1.0, 0.0),
    schema::bytes("radiation_file", 25, 2, &Beacon::radiation_file),
    schema::bytes("range_file", 27, 2, &Beacon::range_file),
    schema::bytes("gps_file", 29, 2, &Beacon::gps_file),
    schema::special<Beacon>("summary_selector", 31, 1, FieldKind::selector),
    schema::special<Beacon>("summary", 32, 9, FieldKind::summary),
    schema::scaled("last_gs_rssi_dbm", 41, 1, &Beacon::last_gs_rssi_dbm, 1.0, -137.0),
    schema::bytes("downlink_count", 42, 1, &Beacon::downlink_count),
    schema::bytes("crc_errors", 43, 1, &Beacon::crc_errors),
    schema::special<Beacon>("check", 44, 1, FieldKind::check),
};

// Summary tables: offsets from the start of the summary (packet byte 32).
inline constexpr FieldSpec<RadiationSummary> kRadiationFields[] = {
    schema::scaled("radiation.dosimeter1_v", 0, 3, &RadiationSummary::dosimeter1_v,
                   -schema::kAdcVoltsPerCount, 2.5),
    schema::scaled("radiation.temperature_c", 3, 3, &RadiationSummary::temperature_c,
                   schema::kTempScale, schema::kTempAdd),
    schema::scaled("radiation.dosimeter2_v", 6, 3, &RadiationSummary::dosimeter2_v,
                   -schema::kAdcVoltsPerCount, 2.5),
};
inline constexpr FieldSpec<RangeSummary> kRangeFields[] = {
    schema::bytes("range.good_exchanges", 0, 2, &RangeSummary::good_exchanges),
    schema::bytes("range.bad_exchanges", 2, 1, &RangeSummary::bad_exchanges),
    schema::bytes("range.last_range_raw", 3, 3, &RangeSummary::last_range_raw),
    schema::bytes("range.freq_error_raw", 6, 3, &RangeSummary::freq_error_raw),
};
inline constexpr FieldSpec<CrosslinkSummary> kCrosslinkFields[] = {
    schema::bytes("crosslink.good_uhf", 0, 1, &CrosslinkSummary::good_uhf),
    schema::bytes("crosslink.good_sband", 1, 1, &CrosslinkSummary::good_sband),
    schema::bytes("crosslink.last_time_ms", 2, 5, &CrosslinkSummary::last_time_ms),
    schema::scaled("crosslink.uhf_rssi_dbm", 7, 1, &CrosslinkSummary::uhf_rssi_dbm, 1.0, -137.0),
    schema::scaled("crosslink.sband_rssi_dbm", 8, 1, &CrosslinkSummary::sband_rssi_dbm, -0.5, 0.0),
};
inline constexpr FieldSpec<GpsSummary> kGpsFields[] = {
    schema::bytes("gps.time_of_week_s", 0, 3, &GpsSummary::time_of_week_s),
    schema::scaled("gps.ecef_x_km", 3, 2, &GpsSummary::ecef_x_km, schema::kEcefScale, schema::kEcefAdd),
    schema::scaled("gps.ecef_y_km", 5, 2, &GpsSummary::ecef_y_km, schema::kEcefScale, schema::kEcefAdd),
    schema::scaled("gps.ecef_z_km", 7, 2, &GpsSummary::ecef_z_km, schema::kEcefScale, schema::kEcefAdd),
};

inline constexpr FieldSpec<HealthSummary> kHealthFields[] = {
    schema::bytes("health.overruns", 0, 2, &HealthSummary::overruns),
    schema::bytes("health.cpu_permille", 2, 2, &HealthSummary::cpu_permille),
    schema::bytes("health.worst_run_us", 4, 3, &HealthSummary::worst_run_us),
    schema::bytes("health.reset_cause", 7, 1, &HealthSummary::reset_cause),
    schema::bytes("health.mode", 8, 1, &HealthSummary::mode),
};
inline constexpr FieldSpec<CommandSummary> kCommandFields[] = {
    schema::bytes("commands.malformed", 0, 1, &CommandSummary::malformed),
    schema::bytes("commands.wrong_satellite", 1, 1, &CommandSummary::wrong_satellite),
    schema::bytes("commands.bad_tag", 2, 1, &CommandSummary::bad_tag),
    schema::bytes("commands.replay", 3, 1, &CommandSummary::replay),
    schema::bytes("commands.unknown_command", 4, 1, &CommandSummary::unknown_command),
    schema::bytes("commands.bad_length", 5, 1, &CommandSummary::bad_length),
    schema::bytes("commands.out_of_bounds", 6, 1, &CommandSummary::out_of_bounds),
    schema::bytes("commands.storage_error", 7, 1, &CommandSummary::storage_error),
    schema::bytes("commands.accepted", 8, 1, &CommandSummary::accepted),
};
inline constexpr FieldSpec<NavSummary> kNavFields[] = {
    schema::bytes("nav.status", 0, 1, &NavSummary::status),
    schema::bytes("nav.fixes", 1, 2, &NavSummary::fixes),
    schema::bytes("nav.pos_sigma_dm", 3, 2, &NavSummary::pos_sigma_dm),
    schema::bytes("nav.vel_sigma_mm_s", 5, 2, &NavSummary::vel_sigma_mm_s),
    schema::bytes("nav.age_s", 7, 1, &NavSummary::age_s),
    schema::bytes("nav.rejected", 8, 1, &NavSummary::rejected),
};

// ---------------------------------------------------------------------------
// The codec.

// Writes the 45 bytes. Conversions (docs/formats/beacon.md, "Conversions"):
// integers saturate at the field's maximum (boot count, packet id and the
// reserved bits wrap); scaled values become round((v - add) / scale), halves
// away from zero, clamped to [0, field max], NaN to 0; flags are 0/1. Returns
// invalid_argument (and leaves out untouched) when summary.kind does not
// match summary_kind_for(summary.selector).
Status encode_beacon(const Beacon& b, uint8_t out[kBeaconSize]);

// XOR of packet bytes 4..43 (body bytes 0..39), the value of byte 44.
uint8_t beacon_check_byte(const uint8_t packet[kBeaconSize]);

// Checks, in this order: len == 45 (else invalid_argument); byte 1 is one of
// known_ids (else no_device: the packet is not from a satellite we know);
// byte 44 is the XOR of bytes 4..43 (else crc_error). A selector not in the
// flown layout decodes as SummaryKind::raw with the nine bytes kept.
Result<Beacon> decode_beacon(const uint8_t* p, size_t len,
                             std::span<const uint8_t> known_ids = kVr3xSatelliteIds);

}  // namespace swarmsat::comms
