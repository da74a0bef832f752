// SAMD51 EIC, external interrupt controller. Offsets and bits read from the
// SAMD51 DFP component header (hardware-facts §6.1 gives the base and the
// IRQs EIC_n = 12 + n). CONFIG, ASYNCH, EVCTRL, DEBOUNCEN and DPRESCALER
// are enable-protected: write them only while CTRLA.ENABLE = 0.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Eic {
  volatile uint8_t CTRLA;       // 0x00
  volatile uint8_t NMICTRL;     // 0x01
  volatile uint16_t NMIFLAG;    // 0x02
  volatile uint32_t SYNCBUSY;   // 0x04
  volatile uint32_t EVCTRL;     // 0x08
  volatile uint32_t INTENCLR;   // 0x0C
  volatile uint32_t INTENSET;   // 0x10
  volatile uint32_t INTFLAG;    // 0x14 one bit per EXTINT line, write 1 to clear
  volatile uint32_t ASYNCH;     // 0x18
  volatile uint32_t CONFIG[2];  // 0x1C lines 0-7, 0x20 lines 8-15: 4 bits per line
  uint8_t reserved_24[0x0C];
  volatile uint32_t DEBOUNCEN;  // 0x30
  volatile uint32_t DPRESCALER; // 0x34
  volatile uint32_t PINSTATE;   // 0x38
};
static_assert(offsetof(Eic, CTRLA) == 0x00);
static_assert(offsetof(Eic, NMICTRL) == 0x01);
static_assert(offsetof(Eic, NMIFLAG) == 0x02);
static_assert(offsetof(Eic, SYNCBUSY) == 0x04);
static_assert(offsetof(Eic, EVCTRL) == 0x08);
static_assert(offsetof(Eic, INTENCLR) == 0x0C);
static_assert(offsetof(Eic, INTENSET) == 0x10);
static_assert(offsetof(Eic, INTFLAG) == 0x14);
static_assert(offsetof(Eic, ASYNCH) == 0x18);
static_assert(offsetof(Eic, CONFIG) == 0x1C);
static_assert(offsetof(Eic, DEBOUNCEN) == 0x30);
static_assert(offsetof(Eic, DPRESCALER) == 0x34);
static_assert(offsetof(Eic, PINSTATE) == 0x38);

namespace eic {
inline constexpr uint8_t kCtrlaSwrst = 1u << 0;
inline constexpr uint8_t kCtrlaEnable = 1u << 1;
inline constexpr uint8_t kCtrlaCkselUlp32k = 1u << 4;  // 0: GCLK_EIC, 1: CLK_ULP32K (runs in standby)
inline constexpr uint32_t kSyncbusySwrst = 1u << 0;
inline constexpr uint32_t kSyncbusyEnable = 1u << 1;
inline constexpr uint32_t kLines = 16;
inline constexpr uint32_t kLinesPerConfig = 8;
inline constexpr uint32_t kConfigBitsPerLine = 4;
inline constexpr uint32_t kSenseMask = 0x7;  // SENSEn bits 2:0 of the line's nibble
inline constexpr uint32_t kSenseNone = 0;
inline constexpr uint32_t kSenseRise = 1;
inline constexpr uint32_t kSenseFall = 2;
inline constexpr uint32_t kSenseBoth = 3;
inline constexpr uint32_t kSenseHigh = 4;
inline constexpr uint32_t kSenseLow = 5;
inline constexpr uint32_t kFilten = 1u << 3;  // majority of 3 samples of the EIC clock
}  // namespace eic

struct EicInstance {
  uintptr_t base;
  uint8_t gclk_channel;  // GCLK PCHCTRL index (only needed when CKSEL = GCLK_EIC)
  uint8_t irq_first;     // EIC_0; line n is irq_first + n
  uint8_t apba_bit;      // MCLK.APBAMASK (on at reset)
};
inline constexpr EicInstance kEic{0x40002800, 4, 12, 10};

}  // namespace swarmsat::bsp::regs
