// SAMD51 SUPC, the supply controller: read at boot to report how the
// brown-out detector and the core regulator were left by the fuses
// (hardware-facts §6.7 [hdr], checked against NuttX samd5e5 sam_supc.h).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Supc {
  volatile uint32_t INTENCLR;  // 0x00
  volatile uint32_t INTENSET;  // 0x04
  volatile uint32_t INTFLAG;   // 0x08
  volatile uint32_t STATUS;    // 0x0C
  volatile uint32_t BOD33;     // 0x10
  uint32_t reserved0;          // 0x14 (BOD12, factory use)
  volatile uint32_t VREG;      // 0x18
};
static_assert(offsetof(Supc, STATUS) == 0x0C);
static_assert(offsetof(Supc, BOD33) == 0x10);
static_assert(offsetof(Supc, VREG) == 0x18);

inline constexpr uintptr_t kSupcBase = 0x40001800;

namespace supc {
inline constexpr uint32_t kBod33Enable = 1u << 1;
inline constexpr uint32_t kBod33ActionShift = 2;  // 0 none, 1 reset, 2 interrupt, 3 backup
inline constexpr uint32_t kBod33ActionMask = 3u << kBod33ActionShift;
inline constexpr uint32_t kBod33LevelShift = 16;
inline constexpr uint32_t kBod33LevelMask = 0xFFu << kBod33LevelShift;
inline constexpr uint32_t kVregSelBuck = 1u << 2;  // 0 = LDO (reset), 1 = buck
inline constexpr uint32_t kStatusBod33Det = 1u << 1;
}  // namespace supc

}  // namespace swarmsat::bsp::regs
