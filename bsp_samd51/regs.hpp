// The few ATSAMD51J19A and Cortex-M4 registers this board layer touches,
// written from the datasheet facts in reference/hardware-facts.md §6 (no
// vendor header exists for this toolchain; toolchain-facts §7). Addresses
// are constexpr and every access goes through a volatile reference.
#pragma once
#include <cstdint>

namespace swarmsat::bsp::reg {

template <typename T>
inline volatile T& at(uintptr_t addr) {
  return *reinterpret_cast<volatile T*>(addr);
}
inline volatile uint32_t& r32(uintptr_t addr) { return at<uint32_t>(addr); }
inline volatile uint8_t& r8(uintptr_t addr) { return at<uint8_t>(addr); }

// --- Cortex-M4 system control space -----------------------------------------
inline constexpr uintptr_t kSystCsr = 0xE000E010;  // SysTick control and status
inline constexpr uintptr_t kSystRvr = 0xE000E014;  // reload value (24 bit)
inline constexpr uintptr_t kSystCvr = 0xE000E018;  // current value
inline constexpr uint32_t kSystCsrEnable = 1u << 0;
inline constexpr uint32_t kSystCsrTickInt = 1u << 1;
inline constexpr uint32_t kSystCsrClkSourceCpu = 1u << 2;
inline constexpr uint32_t kSystMaxReload = 0x00FFFFFF;

inline constexpr uintptr_t kScbIcsr = 0xE000ED04;
inline constexpr uint32_t kScbIcsrPendStSet = 1u << 26;  // SysTick pending
inline constexpr uint32_t kScbIcsrVectActiveMask = 0x1FF;
inline constexpr uintptr_t kScbVtor = 0xE000ED08;
inline constexpr uintptr_t kScbAircr = 0xE000ED0C;
inline constexpr uint32_t kScbAircrSysResetReq = (0x05FAu << 16) | (1u << 2);
inline constexpr uintptr_t kScbShpr3 = 0xE000ED20;  // PendSV [23:16], SysTick [31:24]
inline constexpr uintptr_t kScbShcsr = 0xE000ED24;
inline constexpr uint32_t kScbShcsrFaultsEnable = (1u << 16) | (1u << 17) | (1u << 18);  // MEM, BUS, USG
inline constexpr uintptr_t kScbCfsr = 0xE000ED28;
inline constexpr uintptr_t kScbHfsr = 0xE000ED2C;
inline constexpr uintptr_t kScbMmfar = 0xE000ED34;
inline constexpr uintptr_t kScbBfar = 0xE000ED38;
inline constexpr uintptr_t kScbCpacr = 0xE000ED88;
inline constexpr uint32_t kCpacrCp10Cp11Full = 0xFu << 20;

// --- SAMD51 peripherals (hardware-facts §6.1, §6.3, §6.7) -------------------
inline constexpr uintptr_t kRstcRcause = 0x40000C00;  // 8 bit
inline constexpr uint8_t kRcausePor = 1u << 0;
inline constexpr uint8_t kRcauseBodCore = 1u << 1;
inline constexpr uint8_t kRcauseBodVdd = 1u << 2;
inline constexpr uint8_t kRcauseNvm = 1u << 3;
inline constexpr uint8_t kRcauseExt = 1u << 4;
inline constexpr uint8_t kRcauseWdt = 1u << 5;
inline constexpr uint8_t kRcauseSyst = 1u << 6;
inline constexpr uint8_t kRcauseBackup = 1u << 7;

inline constexpr uintptr_t kPortBase = 0x41008000;
inline constexpr uintptr_t kPortGroupStride = 0x80;  // group A +0x00, group B +0x80
inline constexpr uintptr_t kPortDirClr = 0x04;
inline constexpr uintptr_t kPortDirSet = 0x08;
inline constexpr uintptr_t kPortOutClr = 0x14;
inline constexpr uintptr_t kPortOutSet = 0x18;
inline constexpr uintptr_t kPortOutTgl = 0x1C;
inline constexpr uintptr_t kPortIn = 0x20;
inline constexpr uintptr_t kPortPinCfg = 0x40;  // 32 bytes, one per pin

constexpr uintptr_t port_reg(uint32_t group, uintptr_t offset) {
  return kPortBase + group * kPortGroupStride + offset;
}

// --- core intrinsics ----------------------------------------------------------
inline void dsb() { asm volatile("dsb 0xF" ::: "memory"); }
inline void isb() { asm volatile("isb 0xF" ::: "memory"); }
inline void wfi() { asm volatile("wfi" ::: "memory"); }

// PRIMASK save/restore, so a critical section nests inside another.
inline uint32_t irq_save() {
  uint32_t primask;
  asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void irq_restore(uint32_t primask) {
  asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}
inline void irq_enable() { asm volatile("cpsie i" ::: "memory"); }

}  // namespace swarmsat::bsp::reg
