// The few CPU instructions the drivers need (PRIMASK, WFI, the tail of a
// reset request), as function pointers: the board hands in the Cortex-M4
// versions (bsp_samd51/cortex_m.cpp), a host test hands in fakes that play
// the interrupt or the sleep. Drivers must compile on x86, so no asm here.
#pragma once
#include <cstdint>

namespace swarmsat::bsp {

struct CpuOps {
  // Masks interrupts and returns the previous PRIMASK; restore undoes it.
  uint32_t (*irq_save)() = nullptr;
  void (*irq_restore)(uint32_t primask) = nullptr;
  // WFI. With interrupts masked a pending interrupt still ends it; its
  // handler runs at irq_restore.
  void (*wait_for_interrupt)() = nullptr;
  // After SYSRESETREQ: let the reset happen. On the board it does not return.
  void (*after_reset_request)() = nullptr;

  uint32_t save() const { return irq_save ? irq_save() : 0; }
  void restore(uint32_t primask) const {
    if (irq_restore) irq_restore(primask);
  }
};

// Runs `fn` with interrupts masked (nests: restores the previous state).
template <typename Fn>
void with_irqs_masked(const CpuOps& cpu, Fn fn) {
  const uint32_t primask = cpu.save();
  fn();
  cpu.restore(primask);
}

}  // namespace swarmsat::bsp
