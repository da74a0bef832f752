// SAMD51 WDT, the internal watchdog (hardware-facts §6.7 [hdr], checked
// against NuttX samd5e5 sam_wdt.h). It counts the 1.024 kHz output of the
// always-on ultra-low-power oscillator; the user-row fuses may already have
// enabled it (or made it always-on) at power-up.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Wdt {
  volatile uint8_t CTRLA;      // 0x0
  volatile uint8_t CONFIG;     // 0x1 PER, WINDOW
  volatile uint8_t EWCTRL;     // 0x2
  uint8_t reserved0;
  volatile uint8_t INTENCLR;   // 0x4
  volatile uint8_t INTENSET;   // 0x5
  volatile uint8_t INTFLAG;    // 0x6
  uint8_t reserved1;
  volatile uint32_t SYNCBUSY;  // 0x8
  volatile uint8_t CLEAR;      // 0xC
};
static_assert(offsetof(Wdt, CONFIG) == 0x1);
static_assert(offsetof(Wdt, EWCTRL) == 0x2);
static_assert(offsetof(Wdt, INTFLAG) == 0x6);
static_assert(offsetof(Wdt, SYNCBUSY) == 0x8);
static_assert(offsetof(Wdt, CLEAR) == 0xC);

inline constexpr uintptr_t kWdtBase = 0x40002000;

namespace wdt {
inline constexpr uint8_t kCtrlaEnable = 1u << 1;
inline constexpr uint8_t kCtrlaWen = 1u << 2;
inline constexpr uint8_t kCtrlaAlwaysOn = 1u << 7;
inline constexpr uint8_t kConfigPerMask = 0x0F;
// PER n: 8 * 2^n cycles of 1.024 kHz, n = 0 (7.8 ms) .. 11 (16 s).
inline constexpr uint32_t kPerMax = 11;
inline constexpr uint32_t kClockHz = 1024;
inline constexpr uint32_t kSyncEnable = 1u << 1;
inline constexpr uint32_t kSyncWen = 1u << 2;
inline constexpr uint32_t kSyncAlwaysOn = 1u << 3;
inline constexpr uint32_t kSyncClear = 1u << 4;
// Any other value written to CLEAR resets the chip at once.
inline constexpr uint8_t kClearKey = 0xA5;
}  // namespace wdt

}  // namespace swarmsat::bsp::regs
