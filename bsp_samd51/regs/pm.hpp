// SAMD51 PM, the power manager's sleep configuration (hardware-facts §6.7
// [hdr], checked against NuttX samd5e5 sam_pm.h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Pm {
  volatile uint8_t CTRLA;     // 0x00
  volatile uint8_t SLEEPCFG;  // 0x01
  uint8_t reserved0[2];
  volatile uint8_t INTENCLR;  // 0x04
  volatile uint8_t INTENSET;  // 0x05
  volatile uint8_t INTFLAG;   // 0x06 SLEEPRDY
  uint8_t reserved1;
  volatile uint8_t STDBYCFG;  // 0x08
  volatile uint8_t HIBCFG;    // 0x09
  volatile uint8_t BKUPCFG;   // 0x0A
};
static_assert(offsetof(Pm, SLEEPCFG) == 0x01);
static_assert(offsetof(Pm, INTFLAG) == 0x06);
static_assert(offsetof(Pm, STDBYCFG) == 0x08);
static_assert(offsetof(Pm, BKUPCFG) == 0x0A);

inline constexpr uintptr_t kPmBase = 0x40000400;

namespace pm {
// SLEEPCFG.SLEEPMODE. The core leaves IDLE on any enabled interrupt; STANDBY
// stops every clock not asked to run in standby but keeps all RAM.
inline constexpr uint8_t kSleepIdle = 2;
inline constexpr uint8_t kSleepStandby = 4;
inline constexpr uint8_t kSleepModeMask = 0x07;
}  // namespace pm

}  // namespace swarmsat::bsp::regs
