// Cortex-M4 NVIC (ARMv7-M ARM, B3.4), base 0xE000E100. The SAMD51 has 137
// peripheral interrupts (hardware-facts §6.2) and 3 priority bits (the top
// three of each IPR byte).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Nvic {
  volatile uint32_t ISER[8];  // 0x000 set-enable
  uint32_t reserved0[24];
  volatile uint32_t ICER[8];  // 0x080 clear-enable
  uint32_t reserved1[24];
  volatile uint32_t ISPR[8];  // 0x100 set-pending
  uint32_t reserved2[24];
  volatile uint32_t ICPR[8];  // 0x180 clear-pending
  uint32_t reserved3[24];
  volatile uint32_t IABR[8];  // 0x200 active
  uint32_t reserved4[56];
  volatile uint8_t IPR[240];  // 0x300 priority, one byte per interrupt
};
static_assert(offsetof(Nvic, ISER) == 0x000);
static_assert(offsetof(Nvic, ICER) == 0x080);
static_assert(offsetof(Nvic, ISPR) == 0x100);
static_assert(offsetof(Nvic, ICPR) == 0x180);
static_assert(offsetof(Nvic, IABR) == 0x200);
static_assert(offsetof(Nvic, IPR) == 0x300);

inline constexpr uintptr_t kNvicBase = 0xE000E100;

namespace nvic {
inline constexpr uint32_t kPeripheralIrqs = 137;
inline constexpr uint32_t kPriorityBits = 3;
// Peripheral interrupt numbers used by bsp_samd51 (DFP numbering, §6.2).
inline constexpr uint32_t kIrqRtc = 11;
inline constexpr uint32_t kIrqTc0 = 107;

constexpr uint32_t word(uint32_t irq) { return irq / 32; }
constexpr uint32_t bit(uint32_t irq) { return 1u << (irq % 32); }
// Priority 0 (highest) .. 7 (lowest) into the implemented top bits.
constexpr uint8_t priority_byte(uint32_t level) {
  return static_cast<uint8_t>((level & 7u) << (8 - kPriorityBits));
}
}  // namespace nvic

inline void nvic_enable(Nvic& n, uint32_t irq, uint32_t level) {
  n.IPR[irq] = nvic::priority_byte(level);
  n.ICPR[nvic::word(irq)] = nvic::bit(irq);
  n.ISER[nvic::word(irq)] = nvic::bit(irq);
}

// Several interrupts at one level, each word's lines in one ICPR and one
// ISER write (so they are enabled together, and a RAM block in a host test
// keeps every line's bit). IRQs past the last peripheral are skipped.
inline void nvic_enable_all(Nvic& n, const uint32_t* irqs, size_t count, uint32_t level) {
  uint32_t words[8] = {};
  for (size_t i = 0; i < count; ++i) {
    if (irqs[i] >= nvic::kPeripheralIrqs) continue;
    n.IPR[irqs[i]] = nvic::priority_byte(level);
    words[nvic::word(irqs[i])] |= nvic::bit(irqs[i]);
  }
  for (uint32_t w = 0; w < 8; ++w) {
    if (words[w] == 0) continue;
    n.ICPR[w] = words[w];
    n.ISER[w] = words[w];
  }
}

}  // namespace swarmsat::bsp::regs
