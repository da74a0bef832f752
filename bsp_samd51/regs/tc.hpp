// SAMD51 TC in 32-bit mode (COUNT32: TC0 is the master, TC1 its slave and
// then unusable on its own). Offsets from NuttX samd5e5 sam_tc.h, which
// matches hardware-facts §6.1 for the bases.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct TcCount32 {
  volatile uint32_t CTRLA;     // 0x00
  volatile uint8_t CTRLBCLR;   // 0x04
  volatile uint8_t CTRLBSET;   // 0x05
  volatile uint16_t EVCTRL;    // 0x06
  volatile uint8_t INTENCLR;   // 0x08
  volatile uint8_t INTENSET;   // 0x09
  volatile uint8_t INTFLAG;    // 0x0A
  volatile uint8_t STATUS;     // 0x0B
  volatile uint8_t WAVE;       // 0x0C
  volatile uint8_t DRVCTRL;    // 0x0D
  uint8_t reserved0;
  volatile uint8_t DBGCTRL;    // 0x0F
  volatile uint32_t SYNCBUSY;  // 0x10
  volatile uint32_t COUNT;     // 0x14
  uint32_t reserved1;
  volatile uint32_t CC[2];     // 0x1C, 0x20
};
static_assert(offsetof(TcCount32, CTRLBCLR) == 0x04);
static_assert(offsetof(TcCount32, CTRLBSET) == 0x05);
static_assert(offsetof(TcCount32, INTENSET) == 0x09);
static_assert(offsetof(TcCount32, INTFLAG) == 0x0A);
static_assert(offsetof(TcCount32, WAVE) == 0x0C);
static_assert(offsetof(TcCount32, DBGCTRL) == 0x0F);
static_assert(offsetof(TcCount32, SYNCBUSY) == 0x10);
static_assert(offsetof(TcCount32, COUNT) == 0x14);
static_assert(offsetof(TcCount32, CC) == 0x1C);

inline constexpr uintptr_t kTc0Base = 0x40003800;

namespace tc {
inline constexpr uint32_t kCtrlaSwrst = 1u << 0;
inline constexpr uint32_t kCtrlaEnable = 1u << 1;
inline constexpr uint32_t kCtrlaModeCount32 = 2u << 2;
inline constexpr uint32_t kCtrlaPrescalerShift = 8;
inline constexpr uint32_t kCtrlaPrescalerMask = 7u << kCtrlaPrescalerShift;
// CTRLA.PRESCALER codes 0..7 divide by these.
inline constexpr uint32_t kPrescalerDivs[8] = {1, 2, 4, 8, 16, 64, 256, 1024};

inline constexpr uint8_t kCmdShift = 5;
inline constexpr uint8_t kCmdMask = 7u << kCmdShift;
inline constexpr uint8_t kCmdReadSync = 4u << kCmdShift;  // latch COUNT for reading

inline constexpr uint8_t kIntOvf = 1u << 0;
inline constexpr uint8_t kIntAll = 0x33;

inline constexpr uint32_t kSyncSwrst = 1u << 0;
inline constexpr uint32_t kSyncEnable = 1u << 1;
inline constexpr uint32_t kSyncCtrlb = 1u << 2;
inline constexpr uint32_t kSyncCount = 1u << 4;
}  // namespace tc

}  // namespace swarmsat::bsp::regs
