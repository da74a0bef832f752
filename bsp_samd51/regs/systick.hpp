// Cortex-M4 SysTick (ARMv7-M ARM, B3.3), base 0xE000E010. The flight image
// keeps time with TC0/TC1 (drivers/timebase); startup only makes sure a
// bootloader's SysTick is off, since an unhandled tick would be a fault.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct SysTick {
  volatile uint32_t CSR;    // 0x0 control and status
  volatile uint32_t RVR;    // 0x4 reload value (24 bit)
  volatile uint32_t CVR;    // 0x8 current value
  volatile uint32_t CALIB;  // 0xC
};
static_assert(offsetof(SysTick, CSR) == 0x0);
static_assert(offsetof(SysTick, RVR) == 0x4);
static_assert(offsetof(SysTick, CVR) == 0x8);
static_assert(offsetof(SysTick, CALIB) == 0xC);

inline constexpr uintptr_t kSysTickBase = 0xE000E010;

namespace systick {
inline constexpr uint32_t kCsrEnable = 1u << 0;
inline constexpr uint32_t kCsrTickInt = 1u << 1;
}  // namespace systick

}  // namespace swarmsat::bsp::regs
