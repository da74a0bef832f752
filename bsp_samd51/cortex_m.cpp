#include "bsp_samd51/cortex_m.hpp"

#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/scb.hpp"

namespace swarmsat::bsp::cortex_m {
namespace {

uint32_t save() { return irq_save(); }
void restore(uint32_t primask) { irq_restore(primask); }
void sleep() {
  dsb();
  wfi();
  isb();
}

// The reset follows a SYSRESETREQ within a few cycles; should it never come,
// fault, so the watchdogs (or a lockup) end this instead of a silent hang.
[[noreturn]] void await_reset() {
  dsb();
  for (uint32_t i = 0; i < 100000u; ++i) asm volatile("" ::: "memory");
  __builtin_trap();
}
void await_reset_hook() { await_reset(); }

constexpr CpuOps kOps{save, restore, sleep, await_reset_hook};

}  // namespace

const CpuOps& ops() { return kOps; }

void system_reset() {
  dsb();  // let outstanding writes (a fault record) finish first
  block_at<regs::Scb>(regs::kScbBase).AIRCR = regs::scb::kAircrResetRequest;
  await_reset();
}

}  // namespace swarmsat::bsp::cortex_m
