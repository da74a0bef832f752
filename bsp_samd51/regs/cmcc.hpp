// SAMD51 CMCC, the 4 KiB cache in front of the flash (hardware-facts §6.2,
// CTRL at 0x41006008; offsets checked against NuttX sam_cmcc.h). Off after
// reset. After a flash write it must be invalidated: the cache does not see
// what NVMCTRL programs.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Cmcc {
  volatile uint32_t TYPE;    // 0x00
  volatile uint32_t CFG;     // 0x04
  volatile uint32_t CTRL;    // 0x08 CEN
  volatile uint32_t SR;      // 0x0C CSTS
  volatile uint32_t LCKWAY;  // 0x10
  uint32_t reserved0[3];
  volatile uint32_t MAINT0;  // 0x20 INVALL
  volatile uint32_t MAINT1;  // 0x24
};
static_assert(offsetof(Cmcc, CTRL) == 0x08);
static_assert(offsetof(Cmcc, SR) == 0x0C);
static_assert(offsetof(Cmcc, MAINT0) == 0x20);

inline constexpr uintptr_t kCmccBase = 0x41006000;

namespace cmcc {
inline constexpr uint32_t kCtrlCen = 1u << 0;
inline constexpr uint32_t kSrCsts = 1u << 0;
inline constexpr uint32_t kMaint0InvAll = 1u << 0;
}  // namespace cmcc

}  // namespace swarmsat::bsp::regs
