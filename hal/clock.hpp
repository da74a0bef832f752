#pragma once
#include <cstdint>

namespace hal {

// Monotonic time since boot in microseconds. Never goes backwards, never
// wraps in a mission's life (64 bits). Reading it is cheap and never blocks.
class Clock {
 public:
  virtual uint64_t now_us() = 0;

 protected:
  ~Clock() = default;
};

}  // namespace hal
