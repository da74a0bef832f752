// hal::Clock from SysTick for the standalone modes: 1 tick = 1 us on the
// an386's 1 MHz SysTick reference clock (CLKSOURCE=0), extended to 64 bits by
// counting reloads in SysTick_Handler.
//
// Without -icount QEMU's virtual time follows the host's wall clock, so these
// microseconds are real but not repeatable. Sim mode uses the simulator's
// virtual time (hal::wire::WireClock) instead. One instance per image: it
// owns the SysTick peripheral.
#pragma once
#include <cstdint>

#include "hal/clock.hpp"

namespace swarmsat::bsp_qemu {

class SysTickClock final : public hal::Clock {
 public:
  SysTickClock();
  uint64_t now_us() override;

  static constexpr uint32_t kReload = 0x00FFFFFF;  // the full 24 bits: one wrap per 16.8 s
};

}  // namespace swarmsat::bsp_qemu
