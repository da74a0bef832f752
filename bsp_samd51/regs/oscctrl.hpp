// SAMD51 OSCCTRL: DFLL48M and the two fractional PLLs (hardware-facts §6.5
// [hdr], checked against NuttX samd5e5 sam_oscctrl.h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Dpll {
  volatile uint8_t DPLLCTRLA;      // +0x00
  uint8_t reserved0[3];
  volatile uint32_t DPLLRATIO;     // +0x04
  volatile uint32_t DPLLCTRLB;     // +0x08
  volatile uint32_t DPLLSYNCBUSY;  // +0x0C
  volatile uint32_t DPLLSTATUS;    // +0x10
};
static_assert(offsetof(Dpll, DPLLRATIO) == 0x04);
static_assert(offsetof(Dpll, DPLLCTRLB) == 0x08);
static_assert(offsetof(Dpll, DPLLSYNCBUSY) == 0x0C);
static_assert(offsetof(Dpll, DPLLSTATUS) == 0x10);
static_assert(sizeof(Dpll) == 0x14);

struct Oscctrl {
  volatile uint32_t EVCTRL;       // 0x00
  volatile uint32_t INTENCLR;     // 0x04
  volatile uint32_t INTENSET;     // 0x08
  volatile uint32_t INTFLAG;      // 0x0C
  volatile uint32_t STATUS;       // 0x10
  volatile uint32_t XOSCCTRL[2];  // 0x14
  volatile uint8_t DFLLCTRLA;     // 0x1C
  uint8_t reserved0[3];
  volatile uint8_t DFLLCTRLB;     // 0x20
  uint8_t reserved1[3];
  volatile uint32_t DFLLVAL;      // 0x24
  volatile uint32_t DFLLMUL;      // 0x28
  volatile uint8_t DFLLSYNC;      // 0x2C
  uint8_t reserved2[3];
  Dpll DPLL[2];                   // 0x30, 0x44
};
static_assert(offsetof(Oscctrl, STATUS) == 0x10);
static_assert(offsetof(Oscctrl, XOSCCTRL) == 0x14);
static_assert(offsetof(Oscctrl, DFLLCTRLA) == 0x1C);
static_assert(offsetof(Oscctrl, DFLLCTRLB) == 0x20);
static_assert(offsetof(Oscctrl, DFLLVAL) == 0x24);
static_assert(offsetof(Oscctrl, DFLLMUL) == 0x28);
static_assert(offsetof(Oscctrl, DFLLSYNC) == 0x2C);
static_assert(offsetof(Oscctrl, DPLL) == 0x30);
static_assert(offsetof(Oscctrl, DPLL) + sizeof(Dpll) == 0x44);

inline constexpr uintptr_t kOscctrlBase = 0x40001000;

namespace oscctrl {
inline constexpr uint32_t kStatusDfllRdy = 1u << 8;

inline constexpr uint8_t kDpllctrlaEnable = 1u << 1;
inline constexpr uint8_t kDpllctrlaRunStdby = 1u << 6;
inline constexpr uint8_t kDpllctrlaOnDemand = 1u << 7;

// f_DPLL = f_ref * (LDR + 1 + LDRFRAC / 32); reference 32 kHz..3.2 MHz,
// output 96..200 MHz (hardware-facts §6.5).
inline constexpr uint32_t kLdrMask = 0x1FFFu;
inline constexpr uint32_t kLdrFracShift = 16;
inline constexpr uint32_t kLdrFracMask = 0x1Fu;
constexpr uint32_t dpllratio(uint32_t ldr, uint32_t ldrfrac) {
  return (ldr & kLdrMask) | ((ldrfrac & kLdrFracMask) << kLdrFracShift);
}

enum class DpllRef : uint32_t { gclk = 0, xosc32 = 1, xosc0 = 2, xosc1 = 3 };
inline constexpr uint32_t kDpllctrlbWuf = 1u << 4;
inline constexpr uint32_t kDpllctrlbRefclkShift = 5;
inline constexpr uint32_t kDpllctrlbLbypass = 1u << 11;
constexpr uint32_t dpllctrlb_refclk(DpllRef ref) {
  return static_cast<uint32_t>(ref) << kDpllctrlbRefclkShift;
}

inline constexpr uint32_t kDpllSyncbusyEnable = 1u << 1;
inline constexpr uint32_t kDpllSyncbusyRatio = 1u << 2;
inline constexpr uint32_t kDpllStatusLock = 1u << 0;
inline constexpr uint32_t kDpllStatusClkRdy = 1u << 1;
}  // namespace oscctrl

}  // namespace swarmsat::bsp::regs
