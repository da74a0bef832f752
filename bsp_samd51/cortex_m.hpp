// Cortex-M4 instructions the board needs (target only: inline asm). Drivers
// never include this; they get these through CpuOps (drivers/cpu_ops.hpp),
// which cortex_m.cpp fills in.
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/cpu_ops.hpp"

namespace swarmsat::bsp::cortex_m {

inline void dsb() { asm volatile("dsb 0xF" ::: "memory"); }
inline void isb() { asm volatile("isb 0xF" ::: "memory"); }
inline void wfi() { asm volatile("wfi" ::: "memory"); }

// PRIMASK save/restore, so a masked section nests inside another.
inline uint32_t irq_save() {
  uint32_t primask;
  asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void irq_restore(uint32_t primask) { asm volatile("msr primask, %0" ::"r"(primask) : "memory"); }
inline void irq_enable() { asm volatile("cpsie i" ::: "memory"); }

// The CpuOps of this core: PRIMASK, WFI (after a DSB, so pending writes such
// as SLEEPCFG land first), and the wait that follows a reset request.
const CpuOps& ops();

// SYSRESETREQ through SCB.AIRCR; does not return.
[[noreturn]] void system_reset();

}  // namespace swarmsat::bsp::cortex_m
