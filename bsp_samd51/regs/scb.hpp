// Cortex-M4 System Control Block (ARMv7-M ARM, B3.2): what bsp_samd51 uses.
// Base 0xE000ED00 (VTOR = 0xE000ED08, CPACR = 0xE000ED88; hardware-facts §6.2).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Scb {
  volatile uint32_t CPUID;    // 0x00
  volatile uint32_t ICSR;     // 0x04 interrupt control and state
  volatile uint32_t VTOR;     // 0x08 vector table offset
  volatile uint32_t AIRCR;    // 0x0C application interrupt and reset control
  volatile uint32_t SCR;      // 0x10 system control (sleep)
  volatile uint32_t CCR;      // 0x14
  volatile uint32_t SHPR[3];  // 0x18 system handler priorities (SHPR1..3)
  volatile uint32_t SHCSR;    // 0x24 system handler control and state
  volatile uint32_t CFSR;     // 0x28 configurable fault status
  volatile uint32_t HFSR;     // 0x2C hard fault status
  volatile uint32_t DFSR;     // 0x30
  volatile uint32_t MMFAR;    // 0x34 MemManage fault address
  volatile uint32_t BFAR;     // 0x38 BusFault address
  volatile uint32_t AFSR;     // 0x3C
  uint32_t reserved0[18];     // 0x40-0x87 feature registers, unused
  volatile uint32_t CPACR;    // 0x88 coprocessor access (FPU)
};
static_assert(offsetof(Scb, ICSR) == 0x04);
static_assert(offsetof(Scb, VTOR) == 0x08);
static_assert(offsetof(Scb, AIRCR) == 0x0C);
static_assert(offsetof(Scb, SCR) == 0x10);
static_assert(offsetof(Scb, SHPR) == 0x18);
static_assert(offsetof(Scb, SHCSR) == 0x24);
static_assert(offsetof(Scb, CFSR) == 0x28);
static_assert(offsetof(Scb, HFSR) == 0x2C);
static_assert(offsetof(Scb, MMFAR) == 0x34);
static_assert(offsetof(Scb, BFAR) == 0x38);
static_assert(offsetof(Scb, CPACR) == 0x88);

inline constexpr uintptr_t kScbBase = 0xE000ED00;

namespace scb {
inline constexpr uint32_t kIcsrVectActiveMask = 0x1FF;
inline constexpr uint32_t kIcsrPendStClr = 1u << 25;
inline constexpr uint32_t kIcsrPendStSet = 1u << 26;
// AIRCR writes need the key in the top half, or they are ignored.
inline constexpr uint32_t kAircrVectKey = 0x05FAu << 16;
inline constexpr uint32_t kAircrSysResetReq = 1u << 2;
inline constexpr uint32_t kAircrResetRequest = kAircrVectKey | kAircrSysResetReq;
inline constexpr uint32_t kScrSleepDeep = 1u << 2;
inline constexpr uint32_t kShcsrMemFaultEna = 1u << 16;
inline constexpr uint32_t kShcsrBusFaultEna = 1u << 17;
inline constexpr uint32_t kShcsrUsgFaultEna = 1u << 18;
inline constexpr uint32_t kCfsrMmarValid = 1u << 7;
inline constexpr uint32_t kCfsrBfarValid = 1u << 15;
inline constexpr uint32_t kCpacrCp10Cp11Full = 0xFu << 20;
}  // namespace scb

}  // namespace swarmsat::bsp::regs
