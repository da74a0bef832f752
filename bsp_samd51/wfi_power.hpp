// hal::Power by WFI in IDLE sleep (PM.SLEEPCFG reset value): the 1 ms
// SysTick, or any interrupt a driver enables, wakes the core, which then
// checks the deadline and the pending events. Standby with the RTC as wake
// source comes with the bsp_samd51 issue.
#pragma once
#include <cstdint>

#include "hal/clock.hpp"
#include "hal/power.hpp"

namespace swarmsat::bsp {

class WfiPower final : public hal::Power {
 public:
  // One call sleeps at most this long, so a caller with no deadline (nothing
  // scheduled) still gets control back and every wait stays bounded.
  static constexpr uint64_t kMaxSleepUs = 1000000;

  explicit WfiPower(hal::Clock& clock) : clock_(clock) {}

  hal::EventMask sleep_until(uint64_t deadline_us, hal::EventMask wake_mask) override;

  // For interrupt handlers: marks events pending; the next (or current)
  // sleep_until whose mask has them returns them.
  void raise(hal::EventMask events);

  uint32_t wakeups() const { return wakeups_; }

 private:
  hal::Clock& clock_;
  volatile hal::EventMask pending_ = 0;
  uint32_t wakeups_ = 0;
};

}  // namespace swarmsat::bsp
