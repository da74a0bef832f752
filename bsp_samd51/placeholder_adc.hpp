// PLACEHOLDER battery ADC until the ADC0 driver (bsp_samd51 issue): every
// read reports not_supported, which the health task counts.
#pragma once
#include <cstdint>

#include "hal/adc.hpp"

namespace swarmsat::bsp {

class PlaceholderAdc final : public hal::AdcChannel {
 public:
  hal::Status read_mv(uint32_t& millivolts) override {
    millivolts = 0;
    return hal::Status::not_supported;
  }
};

}  // namespace swarmsat::bsp
