// SAMD51 RSTC, the reset controller (hardware-facts §6.7 [hdr]). RCAUSE has
// exactly one bit set after each reset.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Rstc {
  volatile uint8_t RCAUSE;    // 0x00
  uint8_t reserved0;
  volatile uint8_t BKUPEXIT;  // 0x02
};
static_assert(offsetof(Rstc, RCAUSE) == 0x00);
static_assert(offsetof(Rstc, BKUPEXIT) == 0x02);

inline constexpr uintptr_t kRstcBase = 0x40000C00;

namespace rstc {
inline constexpr uint8_t kPor = 1u << 0;
inline constexpr uint8_t kBodCore = 1u << 1;
inline constexpr uint8_t kBodVdd = 1u << 2;
inline constexpr uint8_t kNvm = 1u << 3;
inline constexpr uint8_t kExt = 1u << 4;
inline constexpr uint8_t kWdt = 1u << 5;
inline constexpr uint8_t kSyst = 1u << 6;
inline constexpr uint8_t kBackup = 1u << 7;
}  // namespace rstc

}  // namespace swarmsat::bsp::regs
