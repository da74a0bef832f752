#include "firmware/comms/command_table.hpp"

#include "firmware/comms/downlink_frame.hpp"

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
    case HandlerKind::ping:
    case HandlerKind::reboot_arm:
    case HandlerKind::reboot_confirm: break;
  }
  return ArgCheck::ok;
}

}  // namespace swarmsat::comms
