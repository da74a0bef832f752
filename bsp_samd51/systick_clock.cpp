#include "bsp_samd51/systick_clock.hpp"

#include "bsp_samd51/regs.hpp"
#include "firmware/core/invariant.hpp"

namespace swarmsat::bsp {
namespace {

// Written only by SysTick_Handler; the hardware has one SysTick, so its
// count lives here rather than in an object the ISR cannot reach.
volatile uint64_t g_systick_periods = 0;

}  // namespace

SysTickClock::SysTickClock(uint32_t core_hz)
    : cycles_per_us_(core_hz / 1000000u), reload_(core_hz / 1000000u * kPeriodUs - 1) {
  SWARMSAT_INVARIANT(core_hz % 1000000u == 0 && cycles_per_us_ > 0);
  SWARMSAT_INVARIANT(reload_ <= reg::kSystMaxReload);
  reg::r32(reg::kSystCsr) = 0;
  reg::r32(reg::kSystRvr) = reload_;
  reg::r32(reg::kSystCvr) = 0;  // any write clears the counter
  // Lowest priority (top 3 bits of the byte): time reading copes with a
  // pending tick, so the tick never needs to preempt anything.
  reg::r32(reg::kScbShpr3) = (reg::r32(reg::kScbShpr3) & 0x00FFFFFFu) | (0xE0u << 24);
  reg::r32(reg::kSystCsr) = reg::kSystCsrEnable | reg::kSystCsrTickInt | reg::kSystCsrClkSourceCpu;
}

uint64_t SysTickClock::now_us() {
  const uint32_t primask = reg::irq_save();
  uint64_t periods = g_systick_periods;
  uint32_t count = reg::r32(reg::kSystCvr);
  // A wrap whose interrupt has not run yet: count it here, and re-read the
  // counter because the first read may be from before the wrap.
  if (reg::r32(reg::kScbIcsr) & reg::kScbIcsrPendStSet) {
    count = reg::r32(reg::kSystCvr);
    ++periods;
  }
  reg::irq_restore(primask);
  return periods * kPeriodUs + (reload_ - count) / cycles_per_us_;
}

}  // namespace swarmsat::bsp

extern "C" void SysTick_Handler() {
  swarmsat::bsp::g_systick_periods = swarmsat::bsp::g_systick_periods + 1;
}
