// SAMD51 PORT (hardware-facts §6.3 [hdr]): one 0x80-byte block per pin group;
// the J19A has groups A and B. Drivers take the whole `Port` and index the
// group, so one reference serves every pin on the board.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct PortGroup {
  volatile uint32_t DIR;       // 0x00 1 = output
  volatile uint32_t DIRCLR;    // 0x04 write 1: make input
  volatile uint32_t DIRSET;    // 0x08 write 1: make output
  volatile uint32_t DIRTGL;    // 0x0C
  volatile uint32_t OUT;       // 0x10 output level, or pull direction when PULLEN (1 up, 0 down)
  volatile uint32_t OUTCLR;    // 0x14
  volatile uint32_t OUTSET;    // 0x18
  volatile uint32_t OUTTGL;    // 0x1C
  volatile uint32_t IN;        // 0x20 pin levels (only where PINCFG.INEN)
  volatile uint32_t CTRL;      // 0x24 continuous input sampling
  volatile uint32_t WRCONFIG;  // 0x28 batch configuration (write only)
  volatile uint32_t EVCTRL;    // 0x2C
  volatile uint8_t PMUX[16];   // 0x30 pin pair: even pin bits 3:0, odd pin bits 7:4
  volatile uint8_t PINCFG[32]; // 0x40
  uint8_t reserved_60[0x20];
};
static_assert(offsetof(PortGroup, DIR) == 0x00);
static_assert(offsetof(PortGroup, DIRCLR) == 0x04);
static_assert(offsetof(PortGroup, DIRSET) == 0x08);
static_assert(offsetof(PortGroup, DIRTGL) == 0x0C);
static_assert(offsetof(PortGroup, OUT) == 0x10);
static_assert(offsetof(PortGroup, OUTCLR) == 0x14);
static_assert(offsetof(PortGroup, OUTSET) == 0x18);
static_assert(offsetof(PortGroup, OUTTGL) == 0x1C);
static_assert(offsetof(PortGroup, IN) == 0x20);
static_assert(offsetof(PortGroup, CTRL) == 0x24);
static_assert(offsetof(PortGroup, WRCONFIG) == 0x28);
static_assert(offsetof(PortGroup, EVCTRL) == 0x2C);
static_assert(offsetof(PortGroup, PMUX) == 0x30);
static_assert(offsetof(PortGroup, PINCFG) == 0x40);
static_assert(sizeof(PortGroup) == 0x80);  // group stride

inline constexpr uint32_t kPortGroups = 2;  // J19A (64 pins): PA, PB

struct Port {
  PortGroup GROUP[kPortGroups];
};
static_assert(sizeof(Port) == 0x100);

namespace port {
inline constexpr uint8_t kPincfgPmuxen = 1u << 0;  // pin driven by its PMUX peripheral
inline constexpr uint8_t kPincfgInen = 1u << 1;    // input buffer on (IN readable)
inline constexpr uint8_t kPincfgPullen = 1u << 2;  // pull resistor, direction from OUT
inline constexpr uint8_t kPincfgDrvstr = 1u << 6;
inline constexpr uint8_t kPmuxEvenMask = 0x0F;
inline constexpr uint8_t kPmuxOddShift = 4;
}  // namespace port

struct PortInstance {
  uintptr_t base;
  uint8_t apbb_bit;  // MCLK.APBBMASK (on at reset)
};
inline constexpr PortInstance kPort{0x41008000, 4};

}  // namespace swarmsat::bsp::regs
