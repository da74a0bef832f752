// What the tasks publish for heartbeat lines, the beacon and the snapshot:
// the health task's scheduler counters, the power task's battery and solar
// readings and low-power decisions.
#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"

namespace swarmsat::app {

struct Telemetry {
  // Power task (every battery_sample_s).
  uint32_t battery_mv = 0;           // the latest sample at the battery (divider applied)
  uint32_t battery_read_errors = 0;
  uint32_t battery_filtered_mv = 0;  // the policy's median, 0 until a sample
  uint32_t solar_ma = 0;             // the latest charger current (0 without a solar ADC)
  uint32_t solar_filtered_ma = 0;    // median of the last five
  uint32_t solar_read_errors = 0;
  bool solar_charging = false;       // solar_ma at or above PowerTask::kChargingMinMa
  bool battery_low = false;          // the policy's latch (the beacon's low_battery flag)
  uint32_t low_power_entries_battery = 0;  // low_power entered by the policy (battery_low)
  uint32_t low_power_exits_recovered = 0;  // low_power left by the policy (battery_recovered)
  uint32_t ground_exits_refused = 0;       // ground commands out of low power refused: battery low
  // Health task (every health_period_ms).
  uint32_t watchdog_kicks = 0;
  uint32_t total_overruns = 0;
  uint32_t worst_run_us = 0;  // over all tasks
  uint32_t cpu_permille = 0;  // busy time / uptime since boot
  uint32_t boot_record_failures = 0;
  uint8_t reset_cause = 0;    // hal::ResetCause of this boot (the beacon's 'H' summary)
  uint32_t console_dropped = 0;
  uint32_t mode_entries[kModeCount] = {};
  uint32_t mode_exits[kModeCount] = {};
};

}  // namespace swarmsat::app
