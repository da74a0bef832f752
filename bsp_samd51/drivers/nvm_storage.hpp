// hal::Storage over the SAMD51's own flash through NVMCTRL, for the boot
// record (the last two 8 KiB blocks) and the command sequence store (the two
// below them); linker/samd51j19a.ld reserves both. Erase unit: one
// 8 KiB block (EB). Program: within one 512 B page, through the page buffer
// (PBC, 32-bit loads, then WP for a whole erased page or WQW per 16 B
// quad-word otherwise). Reads are plain memory reads.
//
// Stricter than hal/storage.hpp in one way: the flash keeps an ECC per
// quad-word, so a quad-word that already holds data is never programmed a
// second time; such a program is refused with not_erased unless it would
// change nothing. Within an erased quad-word, or to clear no bits at all,
// programs behave as the HAL says (0->1 is refused with not_erased and
// changes nothing).
//
// SAMD51 errata handled here: the NVMCTRL line caches are disabled while the
// page buffer is written; the CMCC is invalidated after every change.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/regs/cmcc.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/nvmctrl.hpp"
#include "hal/storage.hpp"

namespace swarmsat::bsp {

struct NvmRegion {
  const volatile uint8_t* flash;  // the region as the CPU reads it
  volatile uint32_t* page_buffer; // page-buffer loads: the same addresses on the board
  uint32_t nvm_address;           // NVMCTRL.ADDR of the region's first byte
  uint32_t size;                  // a multiple of the 8 KiB block
};

class NvmStorage final : public hal::Storage {
 public:
  static constexpr uint32_t kPageSize = regs::nvm::kPageSize;
  static constexpr uint32_t kEraseSize = regs::nvm::kBlockSize;
  static constexpr uint32_t kQuadWord = regs::nvm::kQuadWordSize;
  static constexpr uint32_t kQuads = kPageSize / kQuadWord;
  // Bounds at 120 MHz, >= 4 cycles a poll: a block erase >= 250 ms, a page
  // or quad-word write >= 30 ms, a page-buffer clear or a wait for READY
  // between commands >= 0.3 ms.
  static constexpr uint32_t kErasePolls = 8000000;
  static constexpr uint32_t kWritePolls = 1000000;
  static constexpr uint32_t kShortPolls = 10000;

  // `cmcc` may be null (no cache to invalidate). An invalid region (null
  // pointers, size not a whole number of blocks, or SmartEEPROM configured
  // by the fuses, whose sectors take the last blocks) makes every call
  // return invalid_argument.
  NvmStorage(regs::Nvmctrl& nvm, regs::Cmcc* cmcc, const NvmRegion& region, PollHook hook = {});

  hal::StorageGeometry geometry() const override { return {size(), kPageSize, kEraseSize}; }
  hal::Status read(uint32_t addr, uint8_t* out, size_t len) override;
  hal::Status program(uint32_t addr, const uint8_t* data, size_t len) override;
  hal::Status erase(uint32_t addr) override;

  struct Stats {
    uint32_t commands = 0;
    uint32_t timeouts = 0;
    uint32_t address_errors = 0;  // INTFLAG.ADDRE
    uint32_t program_errors = 0;  // INTFLAG.PROGE
    uint32_t lock_errors = 0;     // INTFLAG.LOCKE
    uint32_t nvm_errors = 0;      // INTFLAG.NVME
    uint32_t verify_failures = 0; // read-back differs after a good status
  };
  const Stats& stats() const { return stats_; }

  // INTFLAG error bits to hal::Status (exposed for the tests).
  static hal::Status status_from_flags(uint16_t intflag);

 private:
  bool valid() const { return valid_; }
  uint32_t size() const { return valid_ ? region_.size : 0; }
  bool in_range(uint32_t addr, size_t len) const { return addr <= size() && len <= size() - addr; }
  // The page as a program will leave it, and which quad-words it changes.
  struct PagePlan {
    uint32_t page = 0;
    uint8_t image[kPageSize];
    bool change[kQuads];
    bool whole_page_erased = true;
    uint32_t changed = 0;
    const uint8_t* quad(uint32_t q) const { return image + static_cast<size_t>(q) * kQuadWord; }
  };
  hal::Status plan(uint32_t addr, const uint8_t* data, size_t len, PagePlan& p) const;
  hal::Status write_plan(const PagePlan& p);
  hal::Status command(regs::nvm::Cmd cmd, uint32_t offset, uint32_t polls);
  hal::Status write_unit(regs::nvm::Cmd cmd, uint32_t offset, const uint8_t* bytes, uint32_t len);
  void begin_write();
  void end_write();
  void invalidate_cache();

  regs::Nvmctrl& nvm_;
  regs::Cmcc* cmcc_;
  NvmRegion region_;
  PollHook hook_;
  bool valid_;
  uint16_t saved_ctrla_ = 0;
  Stats stats_{};
};

}  // namespace swarmsat::bsp
