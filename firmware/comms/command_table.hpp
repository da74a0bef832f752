// The ground commands (issue 4 item 5): one constexpr table of what exists,
// how long its arguments are and which handler acts on it; a table of the
// settable parameters with their bounds; and the pure argument validation the
// authenticator runs last. Nothing here has side effects. No command carries
// or executes code (DESIGN.md §7). Documented in docs/formats/commands.md.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::comms {

enum class CommandId : uint8_t {
  ping = 0x01,
  set_mode = 0x02,
  set_parameter = 0x03,
  time_sync = 0x04,
  telemetry_snapshot = 0x05,
  reboot_arm = 0x06,
  reboot_confirm = 0x07,
  downlink_start = 0x08,
  set_range_calibration = 0x09,
};

enum class HandlerKind : uint8_t {
  ping,
  set_mode,
  set_parameter,
  time_sync,
  telemetry_snapshot,
  reboot_arm,
  reboot_confirm,
  downlink_start,
  set_range_calibration,
};

enum class ArgRule : uint8_t { exact, at_most };

struct CommandSpec {
  const char* name;  // first: no padding on the 32-bit target
  CommandId id;
  uint8_t arg_len;  // exact length, or the maximum with ArgRule::at_most
  ArgRule rule;
  HandlerKind handler;
};

inline constexpr CommandSpec kCommandTable[] = {
    {"ping", CommandId::ping, 0, ArgRule::exact, HandlerKind::ping},
    {"set_mode", CommandId::set_mode, 1, ArgRule::exact, HandlerKind::set_mode},
    {"set_parameter", CommandId::set_parameter, 5, ArgRule::exact, HandlerKind::set_parameter},
    {"time_sync", CommandId::time_sync, 8, ArgRule::exact, HandlerKind::time_sync},
    {"telemetry_snapshot", CommandId::telemetry_snapshot, 1, ArgRule::at_most,
     HandlerKind::telemetry_snapshot},
    {"reboot_arm", CommandId::reboot_arm, 0, ArgRule::exact, HandlerKind::reboot_arm},
    {"reboot_confirm", CommandId::reboot_confirm, 0, ArgRule::exact, HandlerKind::reboot_confirm},
    // comms::DownlinkRequest (firmware/comms/downlink_frame.hpp).
    {"downlink_start", CommandId::downlink_start, 18, ArgRule::exact, HandlerKind::downlink_start},
    // RangeCalibrationArgs, below.
    {"set_range_calibration", CommandId::set_range_calibration, 17, ArgRule::exact,
     HandlerKind::set_range_calibration},
};
inline constexpr size_t kCommandCount = sizeof(kCommandTable) / sizeof(kCommandTable[0]);

// The spec of a command id, or nullptr when there is none.
constexpr const CommandSpec* find_command(uint8_t id) {
  for (size_t i = 0; i < kCommandCount; ++i)
    if (static_cast<uint8_t>(kCommandTable[i].id) == id) return &kCommandTable[i];
  return nullptr;
}

// ------------------------------------------------------------- parameters

enum class ParamId : uint8_t {
  beacon_period_s = 0x01,
  window_length_s = 0x02,
};

struct ParamSpec {
  ParamId id;
  const char* name;
  uint32_t min;
  uint32_t max;
  uint32_t default_value;
};

// Bounds are inclusive. The window must fit between two beacons at the
// shortest period, so window max (20 s) < beacon period min (30 s) minus the
// beacon's own air time.
inline constexpr ParamSpec kParamTable[] = {
    {ParamId::beacon_period_s, "beacon_period_s", 30, 600, 30},
    {ParamId::window_length_s, "window_length_s", 2, 20, 10},
};
inline constexpr size_t kParamCount = sizeof(kParamTable) / sizeof(kParamTable[0]);

constexpr const ParamSpec* find_param(uint8_t id) {
  for (size_t i = 0; i < kParamCount; ++i)
    if (static_cast<uint8_t>(kParamTable[i].id) == id) return &kParamTable[i];
  return nullptr;
}

// ---------------------------------------------------------- argument forms

// set_mode: 1 byte, an app::Mode value. deploy (0) cannot be commanded.
inline constexpr uint8_t kModeMinCommandable = 1;  // nominal
inline constexpr uint8_t kModeMaxCommandable = 4;  // safe
// telemetry_snapshot: optional selector, 0 (all, the default) .. 3.
inline constexpr uint8_t kSnapshotSelectorMax = 3;
// time_sync: u64 BE milliseconds since the Unix epoch, within these bounds
// (2024-01-01T00:00:00Z .. 2100-01-01T00:00:00Z, exclusive upper).
inline constexpr uint64_t kTimeSyncMinMs = 1704067200000ull;
inline constexpr uint64_t kTimeSyncMaxMs = 4102444800000ull;

struct SetParameterArgs {
  uint8_t param_id;
  uint32_t value;  // u32 BE on the wire
};
SetParameterArgs decode_set_parameter(const uint8_t args[5]);
uint64_t decode_time_sync(const uint8_t args[8]);

// set_range_calibration: the S-band ranging fit with one teammate
// (firmware/nav/range_calibration: true = a raw + b), as the ground fitted
// it: peer id u8, then s32 BE (a - 1) in parts per billion, s32 BE b in mm,
// u32 BE sigma of a in ppb, u32 BE sigma of b in mm (uncorrelated).
inline constexpr int32_t kRangeScaleMaxPpb = 100'000'000;  // a within 1 +- 10 %
inline constexpr int32_t kRangeOffsetMaxMm = 1'000'000;    // b within +- 1 km
struct RangeCalibrationArgs {
  uint8_t peer = 0;
  int32_t scale_error_ppb = 0;
  int32_t offset_mm = 0;
  uint32_t sigma_scale_ppb = 0;
  uint32_t sigma_offset_mm = 0;
};
RangeCalibrationArgs decode_range_calibration(const uint8_t args[17]);
void encode_range_calibration(const RangeCalibrationArgs& a, uint8_t out[17]);
bool range_calibration_valid(const RangeCalibrationArgs& a);

enum class ArgCheck : uint8_t { ok = 0, unknown_command, bad_length, out_of_bounds };
const char* to_string(ArgCheck c);

// Validates a command's arguments against the tables: the id exists, the
// length matches its rule, and every value is within its bounds (an unknown
// parameter id is out_of_bounds). Pure.
ArgCheck validate_command(uint8_t command_id, const uint8_t* args, size_t arg_len);

// ----------------------------------------------------------- reboot arming

// Two-step reboot: a confirm counts only if it carries the arm's sequence + 1
// (so no other command was accepted in between) and arrives within
// kRebootConfirmTimeoutUs of the arm. Any confirm, good or bad, disarms.
// Pure value type: the owner keeps it and feeds it accepted commands.
inline constexpr uint64_t kRebootConfirmTimeoutUs = 60'000'000ull;

class RebootArming {
 public:
  void arm(uint32_t sequence, uint64_t now_us) {
    armed_ = true;
    arm_sequence_ = sequence;
    arm_time_us_ = now_us;
  }
  // True when the reboot should happen now.
  bool confirm(uint32_t sequence, uint64_t now_us) {
    const bool ok = armed_ && sequence == arm_sequence_ + 1 && arm_sequence_ != UINT32_MAX &&
                    now_us >= arm_time_us_ && now_us - arm_time_us_ <= kRebootConfirmTimeoutUs;
    armed_ = false;
    return ok;
  }
  // Any other accepted command disarms (its sequence would break the +1 rule
  // anyway; this makes it explicit).
  void disarm() { armed_ = false; }
  bool armed() const { return armed_; }

 private:
  bool armed_ = false;
  uint32_t arm_sequence_ = 0;
  uint64_t arm_time_us_ = 0;
};

}  // namespace swarmsat::comms
