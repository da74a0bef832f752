// SAMD51 GCLK, the generic clock controller (hardware-facts §6.5 [hdr],
// checked against NuttX samd5e5 sam_gclk.h). 12 generators, 48 peripheral
// channels.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Gclk {
  volatile uint8_t CTRLA;         // 0x00 SWRST
  uint8_t reserved0[3];
  volatile uint32_t SYNCBUSY;     // 0x04
  uint8_t reserved1[0x18];
  volatile uint32_t GENCTRL[12];  // 0x20 + 4n
  uint8_t reserved2[0x30];
  volatile uint32_t PCHCTRL[48];  // 0x80 + 4m
};
static_assert(offsetof(Gclk, CTRLA) == 0x00);
static_assert(offsetof(Gclk, SYNCBUSY) == 0x04);
static_assert(offsetof(Gclk, GENCTRL) == 0x20);
static_assert(offsetof(Gclk, PCHCTRL) == 0x80);
static_assert(sizeof(Gclk) == 0x140);

inline constexpr uintptr_t kGclkBase = 0x40001C00;

namespace gclk {
// GENCTRL.SRC values.
enum class Source : uint32_t {
  xosc0 = 0,
  xosc1 = 1,
  gclk_in = 2,
  gclk_gen1 = 3,
  osculp32k = 4,
  xosc32k = 5,
  dfll = 6,
  dpll0 = 7,
  dpll1 = 8,
};
inline constexpr uint32_t kGenctrlSrcMask = 0x1Fu;
inline constexpr uint32_t kGenctrlGenen = 1u << 8;
inline constexpr uint32_t kGenctrlIdc = 1u << 9;
inline constexpr uint32_t kGenctrlRunStdby = 1u << 13;
inline constexpr uint32_t kGenctrlDivShift = 16;
// Generators 0 and 2-11 have an 8-bit divider; generator 1 has 16 bits.
inline constexpr uint32_t kMaxDiv = 255;

constexpr uint32_t syncbusy_genctrl(uint32_t gen) { return 1u << (2 + gen); }

// An enabled generator dividing `src` by `div` (0 and 1 both mean /1).
// IDC keeps an odd division at a 50 % duty cycle.
constexpr uint32_t genctrl(Source src, uint32_t div) {
  const bool odd = (div & 1u) != 0 && div > 1;
  return static_cast<uint32_t>(src) | kGenctrlGenen | (odd ? kGenctrlIdc : 0u) |
         (div << kGenctrlDivShift);
}
constexpr Source genctrl_source(uint32_t value) {
  return static_cast<Source>(value & kGenctrlSrcMask);
}

inline constexpr uint32_t kPchctrlGenMask = 0xFu;
inline constexpr uint32_t kPchctrlChen = 1u << 6;
inline constexpr uint32_t kPchctrlWrtlock = 1u << 7;
constexpr uint32_t pchctrl(uint32_t gen) { return (gen & kPchctrlGenMask) | kPchctrlChen; }

// Peripheral channel indices used by bsp_samd51.
inline constexpr uint32_t kChannelFdpll0 = 1;
inline constexpr uint32_t kChannelSlow32k = 3;  // DPLL lock timer and SERCOMx_SLOW
inline constexpr uint32_t kChannelEic = 4;
inline constexpr uint32_t kChannelTc0Tc1 = 9;
}  // namespace gclk

}  // namespace swarmsat::bsp::regs
