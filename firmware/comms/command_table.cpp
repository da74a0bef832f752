#include "firmware/comms/command_table.hpp"

#include "firmware/comms/downlink_frame.hpp"
#include "firmware/core/endian.hpp"

namespace swarmsat::comms {

SetParameterArgs decode_set_parameter(const uint8_t args[5]) {
  return {args[0], (uint32_t(args[1]) << 24) | (uint32_t(args[2]) << 16) |
                       (uint32_t(args[3]) << 8) | uint32_t(args[4])};
}

uint64_t decode_time_sync(const uint8_t args[8]) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | args[i];
  return v;
}

const char* to_string(ArgCheck c) {
  switch (c) {
    case ArgCheck::ok: return "ok";
    case ArgCheck::unknown_command: return "unknown_command";
    case ArgCheck::bad_length: return "bad_length";
    case ArgCheck::out_of_bounds: return "out_of_bounds";
  }
  return "unknown";
}

ArgCheck validate_command(uint8_t command_id, const uint8_t* args, size_t arg_len) {
  const CommandSpec* spec = find_command(command_id);
  if (spec == nullptr) return ArgCheck::unknown_command;
  const bool len_ok = spec->rule == ArgRule::exact ? arg_len == spec->arg_len
                                                   : arg_len <= spec->arg_len;
  if (!len_ok || (arg_len > 0 && args == nullptr)) return ArgCheck::bad_length;
  switch (spec->handler) {
    case HandlerKind::set_mode:
      if (args[0] < kModeMinCommandable || args[0] > kModeMaxCommandable)
        return ArgCheck::out_of_bounds;
      break;
    case HandlerKind::set_parameter: {
      const SetParameterArgs p = decode_set_parameter(args);
      const ParamSpec* ps = find_param(p.param_id);
      if (ps == nullptr || p.value < ps->min || p.value > ps->max) return ArgCheck::out_of_bounds;
      break;
    }
    case HandlerKind::time_sync: {
      const uint64_t t = decode_time_sync(args);
      if (t < kTimeSyncMinMs || t >= kTimeSyncMaxMs) return ArgCheck::out_of_bounds;
      break;
    }
    case HandlerKind::telemetry_snapshot:
      if (arg_len == 1 && args[0] > kSnapshotSelectorMax) return ArgCheck::out_of_bounds;
      break;
    case HandlerKind::downlink_start:
      if (!downlink_request_valid(decode_downlink_request(args))) return ArgCheck::out_of_bounds;
      break;
    case HandlerKind::set_range_calibration:
      if (!range_calibration_valid(decode_range_calibration(args))) return ArgCheck::out_of_bounds;
      break;
    case HandlerKind::ping:
    case HandlerKind::reboot_arm:
    case HandlerKind::reboot_confirm: break;
  }
  return ArgCheck::ok;
}

RangeCalibrationArgs decode_range_calibration(const uint8_t args[17]) {
  RangeCalibrationArgs a;
  a.peer = args[0];
  a.scale_error_ppb = static_cast<int32_t>(load_be32(args + 1));
  a.offset_mm = static_cast<int32_t>(load_be32(args + 5));
  a.sigma_scale_ppb = load_be32(args + 9);
  a.sigma_offset_mm = load_be32(args + 13);
  return a;
}

void encode_range_calibration(const RangeCalibrationArgs& a, uint8_t out[17]) {
  out[0] = a.peer;
  store_be32(out + 1, static_cast<uint32_t>(a.scale_error_ppb));
  store_be32(out + 5, static_cast<uint32_t>(a.offset_mm));
  store_be32(out + 9, a.sigma_scale_ppb);
  store_be32(out + 13, a.sigma_offset_mm);
}

bool range_calibration_valid(const RangeCalibrationArgs& a) {
  // A teammate (not 0, not broadcast); the scale and offset within what a
  // ranging unit can be off by; the sigmas no wider than those bounds.
  return a.peer != 0 && a.peer != 0xFF && a.scale_error_ppb >= -kRangeScaleMaxPpb &&
         a.scale_error_ppb <= kRangeScaleMaxPpb && a.offset_mm >= -kRangeOffsetMaxMm &&
         a.offset_mm <= kRangeOffsetMaxMm && a.sigma_scale_ppb <= static_cast<uint32_t>(kRangeScaleMaxPpb) &&
         a.sigma_offset_mm <= static_cast<uint32_t>(kRangeOffsetMaxMm);
}

}  // namespace swarmsat::comms
