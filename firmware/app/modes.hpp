// Mission modes and the data table of allowed transitions (DESIGN.md §4).
#pragma once
#include <cstdint>

namespace swarmsat::app {

enum class Mode : uint8_t { deploy = 0, nominal, low_power, downlink, safe };
inline constexpr uint8_t kModeCount = 5;

// Why a mode was entered; recorded in the boot record and telemetry.
enum class ModeReason : uint8_t {
  boot = 0,            // resumed after a clean reset
  first_boot,          // no boot record: fresh from the deployer
  deploy_timer,        // post-separation wait elapsed
  unexpected_reset,    // reset without a clean shutdown
  selftest_failed,
  battery_low,
  battery_recovered,
  ground_command,
  safe_dwell_elapsed,  // safe mode left by itself after its dwell
  downlink_done,       // the session's range is on the ground (or was empty)
  downlink_timeout,    // no ack for too long, or the session's time ran out
};

const char* to_string(Mode m);
const char* to_string(ModeReason r);

constexpr uint8_t bit(Mode m) { return static_cast<uint8_t>(1u << static_cast<uint8_t>(m)); }

struct ModeSpec {
  Mode mode;
  uint8_t allowed_next;  // bit(mode) of each mode this one may change to
};

// Every transition the flight software may make. Anything absent is refused.
inline constexpr ModeSpec kModeTable[kModeCount] = {
    {Mode::deploy, bit(Mode::nominal) | bit(Mode::low_power) | bit(Mode::safe)},
    {Mode::nominal, bit(Mode::low_power) | bit(Mode::downlink) | bit(Mode::safe)},
    {Mode::low_power, bit(Mode::nominal) | bit(Mode::safe)},
    {Mode::downlink, bit(Mode::nominal) | bit(Mode::low_power) | bit(Mode::safe)},
    {Mode::safe, bit(Mode::nominal) | bit(Mode::low_power)},
};

constexpr bool transition_allowed(Mode from, Mode to) {
  const auto f = static_cast<uint8_t>(from);
  const auto t = static_cast<uint8_t>(to);
  if (f >= kModeCount || t >= kModeCount) return false;
  return (kModeTable[f].allowed_next & bit(to)) != 0;
}

}  // namespace swarmsat::app
