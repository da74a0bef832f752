// Register access and the few Cortex-M4 system registers the QEMU image
// touches. Written from the ARMv7-M ARM; no CMSIS headers exist in Debian
// (toolchain-facts §7), and we need only these.
#pragma once
#include <cstdint>

namespace swarmsat::bsp_qemu {

inline volatile uint32_t& reg32(uintptr_t addr) {
  return *reinterpret_cast<volatile uint32_t*>(addr);
}

namespace scb {
inline constexpr uintptr_t kVtor = 0xE000ED08;   // vector table offset
inline constexpr uintptr_t kCcr = 0xE000ED14;    // configuration and control
inline constexpr uintptr_t kShcsr = 0xE000ED24;  // system handler control and state
inline constexpr uintptr_t kCfsr = 0xE000ED28;   // configurable fault status
inline constexpr uintptr_t kHfsr = 0xE000ED2C;   // hard fault status
inline constexpr uintptr_t kMmfar = 0xE000ED34;  // memmanage fault address
inline constexpr uintptr_t kBfar = 0xE000ED38;   // bus fault address
inline constexpr uintptr_t kCpacr = 0xE000ED88;  // coprocessor access control

inline constexpr uint32_t kCcrDiv0Trap = 1u << 4;
inline constexpr uint32_t kShcsrMemFaultEna = 1u << 16;
inline constexpr uint32_t kShcsrBusFaultEna = 1u << 17;
inline constexpr uint32_t kShcsrUsgFaultEna = 1u << 18;
}  // namespace scb

namespace systick {
inline constexpr uintptr_t kCsr = 0xE000E010;  // control and status
inline constexpr uintptr_t kRvr = 0xE000E014;  // reload value
inline constexpr uintptr_t kCvr = 0xE000E018;  // current value

inline constexpr uint32_t kCsrEnable = 1u << 0;
inline constexpr uint32_t kCsrTickInt = 1u << 1;
inline constexpr uint32_t kCsrClkSourceCpu = 1u << 2;  // clear: the 1 MHz reference clock
}  // namespace systick

// The mps2-an386 FPGA image clocks its peripherals (and the core) at 25 MHz.
inline constexpr uint32_t kSysClkHz = 25'000'000;

}  // namespace swarmsat::bsp_qemu
