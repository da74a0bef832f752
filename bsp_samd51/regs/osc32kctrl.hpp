// SAMD51 OSC32KCTRL: the 32.768 kHz crystal oscillator (PyCubed has the
// crystal, hardware-facts §7.1), the ultra-low-power 32 kHz RC and the RTC
// clock selection (§6.7 [hdr], checked against NuttX sam_osc32kctrl.h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Osc32kctrl {
  volatile uint32_t INTENCLR;   // 0x00
  volatile uint32_t INTENSET;   // 0x04
  volatile uint32_t INTFLAG;    // 0x08
  volatile uint32_t STATUS;     // 0x0C
  volatile uint8_t RTCCTRL;     // 0x10
  uint8_t reserved0[3];
  volatile uint16_t XOSC32K;    // 0x14
  volatile uint8_t CFDCTRL;     // 0x16
  volatile uint8_t EVCTRL;      // 0x17
  uint8_t reserved1[4];
  volatile uint32_t OSCULP32K;  // 0x1C
};
static_assert(offsetof(Osc32kctrl, STATUS) == 0x0C);
static_assert(offsetof(Osc32kctrl, RTCCTRL) == 0x10);
static_assert(offsetof(Osc32kctrl, XOSC32K) == 0x14);
static_assert(offsetof(Osc32kctrl, CFDCTRL) == 0x16);
static_assert(offsetof(Osc32kctrl, OSCULP32K) == 0x1C);

inline constexpr uintptr_t kOsc32kctrlBase = 0x40001400;

namespace osc32kctrl {
inline constexpr uint32_t kStatusXosc32kRdy = 1u << 0;

enum class RtcSource : uint8_t { ulp1k = 0, ulp32k = 1, xosc1k = 4, xosc32k = 5 };

inline constexpr uint16_t kXosc32kEnable = 1u << 1;
inline constexpr uint16_t kXosc32kXtalen = 1u << 2;
inline constexpr uint16_t kXosc32kEn32k = 1u << 3;
inline constexpr uint16_t kXosc32kEn1k = 1u << 4;
inline constexpr uint16_t kXosc32kRunStdby = 1u << 6;
inline constexpr uint16_t kXosc32kOnDemand = 1u << 7;
inline constexpr uint32_t kXosc32kStartupShift = 8;  // 0 = 62.6 ms ... 6 = 8 s; 3 = ~1 s
inline constexpr uint32_t kXosc32kCgmShift = 13;     // 1 = standard (XT) gain
constexpr uint16_t xosc32k_startup(uint32_t code) {
  return static_cast<uint16_t>((code & 7u) << kXosc32kStartupShift);
}
inline constexpr uint16_t kXosc32kCgmXt = 1u << kXosc32kCgmShift;
}  // namespace osc32kctrl

}  // namespace swarmsat::bsp::regs
