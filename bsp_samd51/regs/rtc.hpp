// SAMD51 RTC in mode 0 (one 32-bit counter with two compares; hardware-facts
// §6.7 [hdr]). The RTC counts from OSC32KCTRL's RTC clock (RTCCTRL), so it
// keeps counting in standby.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct RtcMode0 {
  volatile uint16_t CTRLA;     // 0x00
  volatile uint16_t CTRLB;     // 0x02
  volatile uint32_t EVCTRL;    // 0x04
  volatile uint16_t INTENCLR;  // 0x08
  volatile uint16_t INTENSET;  // 0x0A
  volatile uint16_t INTFLAG;   // 0x0C
  volatile uint8_t DBGCTRL;    // 0x0E
  uint8_t reserved0;
  volatile uint32_t SYNCBUSY;  // 0x10
  volatile uint8_t FREQCORR;   // 0x14
  uint8_t reserved1[3];
  volatile uint32_t COUNT;     // 0x18
  uint32_t reserved2;
  volatile uint32_t COMP[2];   // 0x20, 0x24
};
static_assert(offsetof(RtcMode0, CTRLA) == 0x00);
static_assert(offsetof(RtcMode0, INTENCLR) == 0x08);
static_assert(offsetof(RtcMode0, INTENSET) == 0x0A);
static_assert(offsetof(RtcMode0, INTFLAG) == 0x0C);
static_assert(offsetof(RtcMode0, SYNCBUSY) == 0x10);
static_assert(offsetof(RtcMode0, FREQCORR) == 0x14);
static_assert(offsetof(RtcMode0, COUNT) == 0x18);
static_assert(offsetof(RtcMode0, COMP) == 0x20);

inline constexpr uintptr_t kRtcBase = 0x40002400;

namespace rtc {
inline constexpr uint16_t kCtrlaSwrst = 1u << 0;
inline constexpr uint16_t kCtrlaEnable = 1u << 1;
inline constexpr uint16_t kCtrlaModeCount32 = 0u << 2;
inline constexpr uint16_t kCtrlaMatchClr = 1u << 7;
inline constexpr uint32_t kCtrlaPrescalerShift = 8;  // 0 off, n -> /2^(n-1)
inline constexpr uint16_t kCtrlaCountSync = 1u << 15;  // keep COUNT readable
constexpr uint16_t ctrla_prescaler(uint32_t code) {
  return static_cast<uint16_t>((code & 0xFu) << kCtrlaPrescalerShift);
}
inline constexpr uint32_t kPrescalerDiv1 = 1;

inline constexpr uint16_t kIntCmp0 = 1u << 8;
inline constexpr uint16_t kIntOvf = 1u << 15;

inline constexpr uint32_t kSyncSwrst = 1u << 0;
inline constexpr uint32_t kSyncEnable = 1u << 1;
inline constexpr uint32_t kSyncCount = 1u << 3;
inline constexpr uint32_t kSyncComp0 = 1u << 5;
inline constexpr uint32_t kSyncCountSync = 1u << 15;
}  // namespace rtc

}  // namespace swarmsat::bsp::regs
