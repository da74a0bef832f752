// Which task runs at which period in each mode: the data half of the mode
// table. A period of 0 keeps the task disabled in that mode.
#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"

namespace swarmsat::app {

enum TaskIndex : uint8_t { kTaskHealth = 0, kTaskMode, kTaskHeartbeat, kTaskBeacon, kTaskCount };

// Priorities: higher runs first when several are due at once.
inline constexpr uint8_t kTaskPriority[kTaskCount] = {200, 150, 50, 100};

// Periods in milliseconds; a value of 1 means "the configured period"
// (health_period_ms, heartbeat_period_s, beacon_period_s) so AppConfig can
// tune them. The beacon is silent in deploy (the deployer's quiet time) and
// slows to 2 minutes in low power.
inline constexpr uint32_t kConfigured = 1;
inline constexpr uint32_t kTaskPeriodMs[kModeCount][kTaskCount] = {
    //               health       mode  heartbeat    beacon
    /* deploy    */ {kConfigured, 1000, kConfigured, 0},
    /* nominal   */ {kConfigured, 1000, kConfigured, kConfigured},
    /* low_power */ {kConfigured, 1000, 300000, 120000},
    /* downlink  */ {kConfigured, 1000, kConfigured, kConfigured},
    /* safe      */ {kConfigured, 1000, kConfigured, kConfigured},
};

}  // namespace swarmsat::app
