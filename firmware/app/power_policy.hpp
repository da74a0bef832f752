// The low-power policy: a pure state machine, battery samples in, mode
// decisions out (DESIGN.md §4: low_power "entered below a battery threshold
// after a debounce or by ground command, left above a higher threshold, with
// the reason recorded"). The power task feeds it and carries its decisions
// to the mode machine; the App asks it before letting a ground command take
// the satellite out of low power. Integer millivolts and microseconds only,
// so a QEMU satellite and its host twin decide at the same instants.
//
// Filter. The median of the last kMedianWindow (5) valid samples: at the
// power task's 10 s period a window of 50 s. A median rejects isolated
// spikes (a sag during a 120 mA transmission, an ADC glitch) completely, up
// to two samples in five, where an average would smear them over the window;
// a real step in the battery voltage shows after three samples (20 s), which
// is short next to the debounce and to the hours a battery takes to drain.
// Until five samples exist the median is of those there are. A failed read
// drops the oldest sample: after five failures in a row there is no filtered
// value and the policy decides nothing (the last decision stands); the ground
// may then move the satellite freely.
//
// Thresholds and hysteresis (defaults for a 2S Li-ion pack, 8.4 V full,
// 6.0 V cut-off):
//   enter: filtered < 7.2 V (3.6 V per cell, about 20-30 % charge left at the
//          light loads of a 1U) continuously for 60 s;
//   leave: filtered > 7.6 V (3.8 V per cell, about half charge) continuously
//          for 300 s.
// The 400 mV band is far wider than the filter's noise (one 12-bit step at
// the pin is 3 mV at the battery) and than the load step between low power
// and nominal (tens of mV through the pack's resistance), so leaving low
// power cannot push the battery back under the entry threshold and the
// satellite cannot chatter. 60 s to enter outlasts any transient (a beacon,
// a command reply) yet costs nothing next to hours of discharge; 300 s to
// leave waits out the first minutes of a sunlit arc, when charge current
// lifts the terminal voltage above its rest value (a 95 min orbit has ~60 min
// of sun), so the satellite leaves low power only on a charge that holds.
// A sample exactly at a threshold belongs to the band (neither condition).
// A run of samples beyond a threshold is "held" once the newest sample is at
// least the hold time after the first one; a failed read or a sample back
// inside the band breaks the run.
//
// Which modes the policy moves (decide()):
//   - nominal, downlink -> low_power (reason battery_low) once the low
//     condition is held. Not deploy (the deployer's quiet time must not end
//     early: low power beacons every 2 min) and not safe (fault handling owns
//     the satellite; a self-test failure must stay in safe): the condition
//     keeps being tracked there, so when deploy or safe hands over to
//     nominal with the battery still low, low power follows at the next
//     sample.
//   - low_power entered by the policy (reason battery_low, also after a
//     clean reboot that resumed it) -> nominal (battery_recovered) once the
//     high condition is held.
//   - low_power entered by ground command stays until the ground commands
//     otherwise, however good the battery: the policy never undoes it.
//
// Precedence of ground commands (allows_ground_exit()): a ground command
// into low power is always obeyed. A ground command out of low power (to any
// mode) is refused while the filtered battery is below the entry threshold:
// the battery protection the policy exists for cannot be commanded away,
// because a satellite that leaves low power on an empty battery browns out
// and may not come back; the ground sees the refusal in the signed ack, and
// the reading in the snapshot. Above the entry threshold the command is
// obeyed, even before the battery has recovered above the exit threshold:
// the operator may accept the band. The policy re-enters low power only after
// a new full debounce below the entry threshold (the command leaves the
// battery at or above it, which breaks any run). With no filtered value (a
// failed ADC) the command is obeyed: a dead sensor must not keep the
// satellite in low power forever.
#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"

namespace swarmsat::app {

struct PowerPolicyConfig {
  uint32_t enter_mv = 7200;
  uint32_t enter_hold_s = 60;
  uint32_t exit_mv = 7600;
  uint32_t exit_hold_s = 300;
  // The band needs exit above enter; an invalid pair is replaced by the
  // defaults (the App says so on the console).
  constexpr bool valid() const { return enter_mv < exit_mv; }
};

// The median of the last kMedianWindow values (integers, so every target
// filters bit for bit alike).
class MedianFilter {
 public:
  static constexpr uint8_t kMedianWindow = 5;
  void push(uint32_t v);
  // Drops the oldest value (a failed read: the window ages without data).
  void drop_oldest();
  bool empty() const { return count_ == 0; }
  uint8_t size() const { return count_; }
  // The median of what is there (the upper middle of an even count); 0 when empty.
  uint32_t value() const;

 private:
  uint32_t ring_[kMedianWindow] = {};
  uint8_t head_ = 0;  // oldest
  uint8_t count_ = 0;
};

enum class PowerDecision : uint8_t { none, enter_low_power, leave_low_power };

class PowerPolicy {
 public:
  explicit PowerPolicy(const PowerPolicyConfig& cfg = {});

  // One battery sample at the battery (divider applied), or a failed read.
  void sample(uint64_t now_us, uint32_t battery_mv);
  void sample_failed(uint64_t now_us);

  // What the mode machine should do now, given the mode and why it was
  // entered (see the header comment). Pure: repeated calls give the same.
  PowerDecision decide(Mode mode, ModeReason reason) const;

  // Whether a ground command may take the satellite out of low power now.
  bool allows_ground_exit() const { return !(has_filtered() && filtered_mv() < cfg_.enter_mv); }

  // A clean reboot that resumed low power for the battery starts latched low.
  void assume_low(bool low) { latched_low_ = low; }

  bool has_filtered() const { return !filter_.empty(); }
  uint32_t filtered_mv() const { return filter_.value(); }
  // The low condition held (filtered below enter for the hold time).
  bool low_held() const { return held(below_since_us_, cfg_.enter_hold_s); }
  // The high condition held (filtered above exit for the hold time).
  bool high_held() const { return held(above_since_us_, cfg_.exit_hold_s); }
  // The battery state the beacon reports as low_battery: set when the low
  // condition is held, cleared when the high condition is held.
  bool battery_low() const { return latched_low_; }
  const PowerPolicyConfig& config() const { return cfg_; }

 private:
  static constexpr uint64_t kNone = ~uint64_t{0};
  bool held(uint64_t since_us, uint32_t hold_s) const {
    return since_us != kNone && last_us_ >= since_us &&
           last_us_ - since_us >= uint64_t{hold_s} * 1000000;
  }

  PowerPolicyConfig cfg_;
  MedianFilter filter_;
  uint64_t last_us_ = 0;
  uint64_t below_since_us_ = kNone;  // first sample of the current run below enter_mv
  uint64_t above_since_us_ = kNone;  // first sample of the current run above exit_mv
  bool latched_low_ = false;
};

}  // namespace swarmsat::app
