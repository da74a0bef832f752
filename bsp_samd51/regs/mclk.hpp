// SAMD51 MCLK, the main clock and bus masks (hardware-facts §6.5 [hdr],
// checked against NuttX samd5e5 sam_mclk.h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Mclk {
  volatile uint8_t CTRLA;      // 0x00
  volatile uint8_t INTENCLR;   // 0x01
  volatile uint8_t INTENSET;   // 0x02
  volatile uint8_t INTFLAG;    // 0x03 CKRDY
  volatile uint8_t HSDIV;      // 0x04 (read-only)
  volatile uint8_t CPUDIV;     // 0x05
  uint8_t reserved0[0x0A];
  volatile uint32_t AHBMASK;   // 0x10
  volatile uint32_t APBAMASK;  // 0x14
  volatile uint32_t APBBMASK;  // 0x18
  volatile uint32_t APBCMASK;  // 0x1C
  volatile uint32_t APBDMASK;  // 0x20
};
static_assert(offsetof(Mclk, INTFLAG) == 0x03);
static_assert(offsetof(Mclk, CPUDIV) == 0x05);
static_assert(offsetof(Mclk, AHBMASK) == 0x10);
static_assert(offsetof(Mclk, APBAMASK) == 0x14);
static_assert(offsetof(Mclk, APBBMASK) == 0x18);
static_assert(offsetof(Mclk, APBCMASK) == 0x1C);
static_assert(offsetof(Mclk, APBDMASK) == 0x20);

inline constexpr uintptr_t kMclkBase = 0x40000800;

namespace mclk {
inline constexpr uint8_t kIntflagCkrdy = 1u << 0;
inline constexpr uint8_t kCpudivDiv1 = 0x01;
inline constexpr uint32_t kApbaRtc = 1u << 9;
inline constexpr uint32_t kApbaWdt = 1u << 8;
inline constexpr uint32_t kApbaTc0 = 1u << 14;
inline constexpr uint32_t kApbaTc1 = 1u << 15;
inline constexpr uint32_t kApbbNvmctrl = 1u << 2;
inline constexpr uint32_t kApbcQspi = 1u << 13;
inline constexpr uint32_t kAhbQspi = 1u << 13;     // AHBMASK (reset 0x00FFFFFF: on)
}  // namespace mclk

}  // namespace swarmsat::bsp::regs
