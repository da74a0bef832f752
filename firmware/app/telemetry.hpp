// Counters the health task publishes for heartbeat lines and, later, beacons.
#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"

namespace swarmsat::app {

struct Telemetry {
  uint32_t battery_mv = 0;
  uint32_t battery_read_errors = 0;
  uint32_t watchdog_kicks = 0;
  uint32_t total_overruns = 0;
  uint32_t worst_run_us = 0;  // over all tasks
  uint32_t cpu_permille = 0;  // busy time / uptime since boot
  uint32_t boot_record_failures = 0;
  uint32_t console_dropped = 0;
  uint32_t mode_entries[kModeCount] = {};
  uint32_t mode_exits[kModeCount] = {};
};

}  // namespace swarmsat::app
