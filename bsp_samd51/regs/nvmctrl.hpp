// SAMD51 NVMCTRL, the flash controller (hardware-facts §6.5 [hdr], checked
// against NuttX samd5e5 sam_nvmctrl.h), and the geometry of the J19A's flash:
// 512 B pages (the program unit), 8 KiB blocks of 16 pages (the erase unit),
// 16 B quad-words (the ECC unit).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Nvmctrl {
  volatile uint16_t CTRLA;     // 0x00
  uint8_t reserved0[2];
  volatile uint16_t CTRLB;     // 0x04 command
  uint8_t reserved1[2];
  volatile uint32_t PARAM;     // 0x08
  volatile uint16_t INTENCLR;  // 0x0C
  volatile uint16_t INTENSET;  // 0x0E
  volatile uint16_t INTFLAG;   // 0x10
  volatile uint16_t STATUS;    // 0x12
  volatile uint32_t ADDR;      // 0x14
  volatile uint32_t RUNLOCK;   // 0x18
  volatile uint32_t PBLDATA[2];  // 0x1C
  volatile uint32_t ECCERR;    // 0x24
  volatile uint8_t DBGCTRL;    // 0x28
  uint8_t reserved2;
  volatile uint8_t SEECFG;     // 0x2A
  uint8_t reserved3;
  volatile uint32_t SEESTAT;   // 0x2C
};
static_assert(offsetof(Nvmctrl, CTRLA) == 0x00);
static_assert(offsetof(Nvmctrl, CTRLB) == 0x04);
static_assert(offsetof(Nvmctrl, PARAM) == 0x08);
static_assert(offsetof(Nvmctrl, INTENCLR) == 0x0C);
static_assert(offsetof(Nvmctrl, INTFLAG) == 0x10);
static_assert(offsetof(Nvmctrl, STATUS) == 0x12);
static_assert(offsetof(Nvmctrl, ADDR) == 0x14);
static_assert(offsetof(Nvmctrl, RUNLOCK) == 0x18);
static_assert(offsetof(Nvmctrl, ECCERR) == 0x24);
static_assert(offsetof(Nvmctrl, SEECFG) == 0x2A);
static_assert(offsetof(Nvmctrl, SEESTAT) == 0x2C);

inline constexpr uintptr_t kNvmctrlBase = 0x41004000;

namespace nvm {
inline constexpr uint32_t kFlashBase = 0x00000000;
inline constexpr uint32_t kFlashSize = 512u * 1024u;
inline constexpr uint32_t kPageSize = 512;
inline constexpr uint32_t kBlockSize = 8192;
inline constexpr uint32_t kQuadWordSize = 16;
static_assert(kBlockSize == 16 * kPageSize);

// CTRLA
inline constexpr uint16_t kCtrlaAutoWs = 1u << 2;
inline constexpr uint16_t kCtrlaWmodeMask = 3u << 4;  // 0 = manual: WP/WQW commands only
inline constexpr uint32_t kCtrlaRwsShift = 8;
inline constexpr uint16_t kCtrlaRwsMask = 0xFu << kCtrlaRwsShift;
inline constexpr uint16_t kCtrlaCacheDis0 = 1u << 14;
inline constexpr uint16_t kCtrlaCacheDis1 = 1u << 15;
constexpr uint16_t ctrla_rws(uint32_t ws) {
  return static_cast<uint16_t>((ws & 0xFu) << kCtrlaRwsShift);
}
// Read wait states for 120 MHz: 5 in both the VDD >= 2.7 V and the 1.71 V
// tables (hardware-facts §6.5: 4 WS only up to 119 MHz).
inline constexpr uint32_t kRwsFor120MHz = 5;

// CTRLB: the command with its execution key.
inline constexpr uint16_t kCmdexKey = 0xA5u << 8;
enum class Cmd : uint16_t {
  erase_page = 0x00,  // EP, user page only
  erase_block = 0x01, // EB
  write_page = 0x03,  // WP
  write_quad_word = 0x04,  // WQW
  page_buffer_clear = 0x15,  // PBC
};
constexpr uint16_t ctrlb(Cmd cmd) { return static_cast<uint16_t>(kCmdexKey | static_cast<uint16_t>(cmd)); }

// INTFLAG (write 1 to clear)
inline constexpr uint16_t kIntDone = 1u << 0;
inline constexpr uint16_t kIntAddre = 1u << 1;
inline constexpr uint16_t kIntProge = 1u << 2;
inline constexpr uint16_t kIntLocke = 1u << 3;
inline constexpr uint16_t kIntEccse = 1u << 4;
inline constexpr uint16_t kIntEccde = 1u << 5;
inline constexpr uint16_t kIntNvme = 1u << 6;
inline constexpr uint16_t kIntErrors = kIntAddre | kIntProge | kIntLocke | kIntNvme;
inline constexpr uint16_t kIntAll = 0x07FF;

// STATUS
inline constexpr uint16_t kStatusReady = 1u << 0;

// SEESTAT.SBLK: flash blocks per SmartEEPROM sector (from the user-row
// fuses; 0 = no SmartEEPROM). Its two sectors sit at the end of the flash.
inline constexpr uint32_t kSeestatSblkShift = 8;
inline constexpr uint32_t kSeestatSblkMask = 0xFu << kSeestatSblkShift;
}  // namespace nvm

}  // namespace swarmsat::bsp::regs
