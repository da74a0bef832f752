// The telemetry snapshot (issue 4 item 5): what the telemetry_snapshot
// command returns in its reply's data, selector 0 (the only layout so far;
// selectors 1..3 are reserved and answered `refused`). Pure codec, shared by
// the firmware and the ground tools. 64 bytes, big-endian like every command
// frame; the layout is the field table below, documented byte by byte in
// docs/formats/commands.md ("Telemetry snapshot"), which
// tests/unit/test_telemetry_snapshot.cpp checks against this table.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/comms/command_auth.hpp"
#include "firmware/core/result.hpp"

namespace swarmsat::comms {

inline constexpr uint8_t kTelemetrySnapshotFormat = 1;  // byte 0 of layout 0
inline constexpr uint8_t kSnapshotSelectorFull = 0;

struct TelemetrySnapshot {
  uint8_t format = kTelemetrySnapshotFormat;
  uint8_t mode = 0;         // app::Mode
  uint8_t mode_reason = 0;  // app::ModeReason
  uint8_t reset_cause = 0;  // hal::ResetCause of this boot
  uint64_t uptime_ms = 0;   // spacecraft time
  uint32_t boot_count = 0;
  uint32_t battery_mv = 0;
  uint32_t beacons_sent = 0;
  uint32_t commands_accepted = 0;
  uint16_t rejections[kRejectReasonCount] = {};  // by comms::Reject, saturating
  uint32_t total_overruns = 0;
  int64_t time_offset_ms = 0;  // unix ms - spacecraft ms from the last time_sync, 0 if none
  uint16_t beacon_period_s = 0;
  uint16_t window_length_s = 0;
  int16_t last_uplink_rssi_dbm = 0;
  uint16_t cpu_permille = 0;
};

// One field of the table: `size` bytes at `offset`, big-endian, two's
// complement for the signed types; `index` picks the element of an array.
struct SnapshotField {
  enum class Type : uint8_t { u8, u16, u32, u64, i16, i64, u16_at };
  using S = TelemetrySnapshot;
  const char* name;
  uint8_t offset;
  uint8_t size;
  Type type;
  uint8_t index;
  union {
    uint8_t S::*u8;
    uint16_t S::*u16;
    uint32_t S::*u32;
    uint64_t S::*u64;
    int16_t S::*i16;
    int64_t S::*i64;
    uint16_t (S::*u16_array)[kRejectReasonCount];
  };
  constexpr SnapshotField(const char* n, uint8_t off, uint8_t S::*m)
      : name(n), offset(off), size(1), type(Type::u8), index(0), u8(m) {}
  constexpr SnapshotField(const char* n, uint8_t off, uint16_t S::*m)
      : name(n), offset(off), size(2), type(Type::u16), index(0), u16(m) {}
  constexpr SnapshotField(const char* n, uint8_t off, uint32_t S::*m)
      : name(n), offset(off), size(4), type(Type::u32), index(0), u32(m) {}
  constexpr SnapshotField(const char* n, uint8_t off, uint64_t S::*m)
      : name(n), offset(off), size(8), type(Type::u64), index(0), u64(m) {}
  constexpr SnapshotField(const char* n, uint8_t off, int16_t S::*m)
      : name(n), offset(off), size(2), type(Type::i16), index(0), i16(m) {}
  constexpr SnapshotField(const char* n, uint8_t off, int64_t S::*m)
      : name(n), offset(off), size(8), type(Type::i64), index(0), i64(m) {}
  constexpr SnapshotField(const char* n, uint8_t off, uint16_t (S::*m)[kRejectReasonCount],
                          uint8_t i)
      : name(n), offset(off), size(2), type(Type::u16_at), index(i), u16_array(m) {}
};

// Layout 0, in byte order. The rejection counters follow comms::Reject.
inline constexpr SnapshotField kSnapshotFields[] = {
    {"format", 0, &TelemetrySnapshot::format},
    {"mode", 1, &TelemetrySnapshot::mode},
    {"mode_reason", 2, &TelemetrySnapshot::mode_reason},
    {"reset_cause", 3, &TelemetrySnapshot::reset_cause},
    {"uptime_ms", 4, &TelemetrySnapshot::uptime_ms},
    {"boot_count", 12, &TelemetrySnapshot::boot_count},
    {"battery_mv", 16, &TelemetrySnapshot::battery_mv},
    {"beacons_sent", 20, &TelemetrySnapshot::beacons_sent},
    {"commands_accepted", 24, &TelemetrySnapshot::commands_accepted},
    {"rejected_malformed", 28, &TelemetrySnapshot::rejections, 0},
    {"rejected_wrong_satellite", 30, &TelemetrySnapshot::rejections, 1},
    {"rejected_bad_tag", 32, &TelemetrySnapshot::rejections, 2},
    {"rejected_replay", 34, &TelemetrySnapshot::rejections, 3},
    {"rejected_unknown_command", 36, &TelemetrySnapshot::rejections, 4},
    {"rejected_bad_length", 38, &TelemetrySnapshot::rejections, 5},
    {"rejected_out_of_bounds", 40, &TelemetrySnapshot::rejections, 6},
    {"rejected_storage_error", 42, &TelemetrySnapshot::rejections, 7},
    {"total_overruns", 44, &TelemetrySnapshot::total_overruns},
    {"time_offset_ms", 48, &TelemetrySnapshot::time_offset_ms},
    {"beacon_period_s", 56, &TelemetrySnapshot::beacon_period_s},
    {"window_length_s", 58, &TelemetrySnapshot::window_length_s},
    {"last_uplink_rssi_dbm", 60, &TelemetrySnapshot::last_uplink_rssi_dbm},
    {"cpu_permille", 62, &TelemetrySnapshot::cpu_permille},
};

constexpr size_t snapshot_size_of_table() {
  size_t end = 0;
  for (const SnapshotField& f : kSnapshotFields)
    if (size_t(f.offset) + f.size > end) end = size_t(f.offset) + f.size;
  return end;
}
inline constexpr size_t kTelemetrySnapshotSize = snapshot_size_of_table();  // 64
static_assert(kTelemetrySnapshotSize == 64, "layout 0 fills a reply's data exactly");
static_assert(kTelemetrySnapshotSize <= 64, "must fit a reply's 64 data bytes");

// The u16 snapshot value of a wider counter: saturates at 0xFFFF.
constexpr uint16_t saturate_u16(uint32_t v) {
  return v > 0xFFFFu ? 0xFFFF : static_cast<uint16_t>(v);
}

// Writes kTelemetrySnapshotSize bytes. invalid_argument for a null out,
// overflow when cap is smaller; out is untouched then.
Status encode_snapshot(const TelemetrySnapshot& s, uint8_t* out, size_t cap);

// invalid_argument unless len == kTelemetrySnapshotSize (and bytes is not
// null); not_supported when byte 0 is not kTelemetrySnapshotFormat (a layout
// this decoder does not know).
Result<TelemetrySnapshot> decode_snapshot(const uint8_t* bytes, size_t len);

}  // namespace swarmsat::comms
