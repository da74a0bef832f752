#include "firmware/app/modes.hpp"

namespace swarmsat::app {

const char* to_string(Mode m) {
  switch (m) {
    case Mode::deploy: return "deploy";
    case Mode::nominal: return "nominal";
    case Mode::low_power: return "low_power";
    case Mode::downlink: return "downlink";
    case Mode::safe: return "safe";
  }
  return "unknown";
}

const char* to_string(ModeReason r) {
  switch (r) {
    case ModeReason::boot: return "boot";
    case ModeReason::first_boot: return "first_boot";
    case ModeReason::deploy_timer: return "deploy_timer";
    case ModeReason::unexpected_reset: return "unexpected_reset";
    case ModeReason::selftest_failed: return "selftest_failed";
    case ModeReason::battery_low: return "battery_low";
    case ModeReason::battery_recovered: return "battery_recovered";
    case ModeReason::ground_command: return "ground_command";
    case ModeReason::safe_dwell_elapsed: return "safe_dwell_elapsed";
    case ModeReason::downlink_done: return "downlink_done";
    case ModeReason::downlink_timeout: return "downlink_timeout";
  }
  return "unknown";
}

}  // namespace swarmsat::app
