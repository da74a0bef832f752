#pragma once
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

// One analog input. `read_mv` returns the voltage at the chip's pin in
// millivolts (the board knows its reference and resolution); dividers in
// front of the pin are the caller's business. Returns within a conversion time.
class AdcChannel {
 public:
  virtual Status read_mv(uint32_t& millivolts) = 0;

 protected:
  ~AdcChannel() = default;
};

}  // namespace hal
