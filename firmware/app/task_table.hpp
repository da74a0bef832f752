// Which task runs at which period in each mode: the data half of the mode
// table. A period of 0 keeps the task disabled in that mode.
#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"

namespace swarmsat::app {

enum TaskIndex : uint8_t {
  kTaskHealth = 0,
  kTaskMode,
  kTaskHeartbeat,
  kTaskBeacon,
  kTaskPower,
  kTaskDosimeter,
  kTaskLog,
  kTaskDownlink,
  kTaskNav,
  kTaskSband,
  kTaskCount
};

// Priorities: higher runs first when several are due at once. Power before
// the mode keeper, so a battery decision and a timed one at the same instant
// are taken in that order; the dosimeter after the beacon, which then sends
// the reading finished before it.
// The log last: it records what the others measured in the same instant.
// The downlink below the beacon, whose reply hands it the radio.
// Navigation between the dosimeter and the log (its fixes feed the log).
// The S-band task just below the beacon: its slots are timed to a few ms.
inline constexpr uint8_t kTaskPriority[kTaskCount] = {200, 150, 50, 100, 175, 60, 40, 90, 55, 95};

// Periods in milliseconds; a value of 1 means "the configured period"
// (health_period_ms, heartbeat_period_s, beacon_period_s, battery_sample_s,
// dosimeter_period_s, log_period_s) so AppConfig can tune them. The beacon is silent in
// deploy (the deployer's quiet time) and slows to 2 minutes in low power.
// The power task runs in every mode (it is what leaves low power). The
// dosimeter keeps its 30 s everywhere, low power included: one reading costs
// about 150 ms of an ADC drawing well under a milliamp, and V-R3x read its
// dosimeter every 30 s; its data are the mission's. The downlink task runs
// only in downlink mode: a 1 s tick to start bursts and watch its session,
// the rest on the radio's events. The beacon task keeps its grid there but
// sends nothing (the downlink has the radio). Navigation runs at the GPS
// rate wherever the GPS is powered (nominal, downlink). The S-band task is
// not periodic (each run arms its own radio-or-deadline wait): a non-zero
// entry (kEventDriven) only enables it, in nominal and downlink.
inline constexpr uint32_t kConfigured = 1;
inline constexpr uint32_t kEventDriven = 2;
inline constexpr uint32_t kTaskPeriodMs[kModeCount][kTaskCount] = {
    //               health       mode  heartbeat    beacon       power        dosimeter    log          downlink nav   sband
    /* deploy    */ {kConfigured, 1000, kConfigured, 0,           kConfigured, kConfigured, kConfigured, 0,       0,    0},
    /* nominal   */ {kConfigured, 1000, kConfigured, kConfigured, kConfigured, kConfigured, kConfigured, 0,       1000, kEventDriven},
    /* low_power */ {kConfigured, 1000, 300000,      120000,      kConfigured, kConfigured, kConfigured, 0,       0,    0},
    /* downlink  */ {kConfigured, 1000, kConfigured, kConfigured, kConfigured, kConfigured, kConfigured, 1000,    1000, kEventDriven},
    /* safe      */ {kConfigured, 1000, kConfigured, kConfigured, kConfigured, kConfigured, kConfigured, 0,       0,    0},
};

}  // namespace swarmsat::app
