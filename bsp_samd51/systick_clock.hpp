// hal::Clock from the Cortex-M SysTick: a 1 ms interrupt counts periods in
// 64 bits and the down-counter gives the microseconds inside one, so the
// time never wraps. The chip boots on the 48 MHz DFLL (hardware-facts §6.5);
// whoever changes the core clock must construct this with the new rate.
// The RTC driver of the bsp_samd51 issue replaces it (SysTick stops in
// standby).
#pragma once
#include <cstdint>

#include "hal/clock.hpp"

namespace swarmsat::bsp {

class SysTickClock final : public hal::Clock {
 public:
  static constexpr uint32_t kPeriodUs = 1000;

  // Starts SysTick on the processor clock. core_hz must be a whole number of
  // MHz with core_hz / 1000 - 1 fitting SysTick's 24-bit reload.
  explicit SysTickClock(uint32_t core_hz);

  uint64_t now_us() override;

 private:
  uint32_t cycles_per_us_;
  uint32_t reload_;
};

}  // namespace swarmsat::bsp
