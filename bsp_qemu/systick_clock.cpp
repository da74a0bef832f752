#include "bsp_qemu/systick_clock.hpp"

#include "bsp_qemu/mmio.hpp"

namespace swarmsat::bsp_qemu {
namespace {

// The one piece of state an ISR must own: reloads since the clock started.
volatile uint32_t g_systick_wraps = 0;

}  // namespace

SysTickClock::SysTickClock() {
  reg32(systick::kCsr) = 0;
  reg32(systick::kRvr) = kReload;
  reg32(systick::kCvr) = 0;  // any write clears the counter
  g_systick_wraps = 0;
  reg32(systick::kCsr) = systick::kCsrEnable | systick::kCsrTickInt;
  // The counter loads kReload on the first reference tick (1 us). Until it
  // has, CVR reads 0, which now_us() would take for the end of a period.
  for (uint32_t i = 0; i < 1'000'000 && reg32(systick::kCvr) == 0; ++i) {
  }
}

uint64_t SysTickClock::now_us() {
  // Re-read if a reload was counted in between, so count and wraps agree.
  uint32_t wraps = 0;
  uint32_t cvr = 0;
  for (int tries = 0; tries < 4; ++tries) {
    wraps = g_systick_wraps;
    cvr = reg32(systick::kCvr) & kReload;
    if (wraps == g_systick_wraps) break;
  }
  return (uint64_t{wraps} << 24) + (kReload - cvr);
}

}  // namespace swarmsat::bsp_qemu

// Referenced from the vector table in startup.cpp.
extern "C" void SysTick_Handler() {
  swarmsat::bsp_qemu::g_systick_wraps = swarmsat::bsp_qemu::g_systick_wraps + 1;
}
