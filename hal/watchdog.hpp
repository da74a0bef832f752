#pragma once
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

// The hardware watchdog(s). Once started it cannot be stopped; missing a kick
// for `timeout_ms` resets the processor. On PyCubed `kick` also toggles the
// external watchdog line.
class Watchdog {
 public:
  virtual Status start(uint32_t timeout_ms) = 0;
  virtual void kick() = 0;

 protected:
  ~Watchdog() = default;
};

}  // namespace hal
