#pragma once
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

// Sleep control. `sleep_until` returns when the clock reaches deadline_us or
// when any event in `wake_mask` is pending, whichever comes first (at once if
// either already holds). It returns the pending events of the mask and clears
// them; kEventShutdown is always in the mask. On the board this is WFI or
// standby with the RTC/EIC as wake sources; on the simulator bus it is WAIT.
class Power {
 public:
  virtual EventMask sleep_until(uint64_t deadline_us, EventMask wake_mask) = 0;

 protected:
  ~Power() = default;
};

}  // namespace hal
