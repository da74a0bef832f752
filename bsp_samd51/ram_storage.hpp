// PLACEHOLDER for the NVMCTRL flash driver (bsp_samd51 issue): a hal::Storage
// over a RAM array with the SAMD51 flash's NOR rules (512 B pages, 8 KiB erase
// blocks; program only clears bits). The board keeps the array in .noinit,
// so the boot record survives software, fault and watchdog resets but not a
// power cycle; real persistence comes with the driver, which will use the
// flash at __nvm_boot_record_start (linker/samd51j19a.ld).
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/storage.hpp"

namespace swarmsat::bsp {

class RamStorage final : public hal::Storage {
 public:
  static constexpr uint32_t kPageSize = 512;
  static constexpr uint32_t kEraseSize = 8192;

  // `mem` holds `size` bytes (a multiple of kEraseSize). When `erase_first`
  // (RAM contents undefined, e.g. after power-on) the whole region starts
  // erased, as fresh flash would.
  RamStorage(uint8_t* mem, uint32_t size, bool erase_first);

  hal::StorageGeometry geometry() const override { return {size_, kPageSize, kEraseSize}; }
  hal::Status read(uint32_t addr, uint8_t* out, size_t len) override;
  hal::Status program(uint32_t addr, const uint8_t* data, size_t len) override;
  hal::Status erase(uint32_t addr) override;

 private:
  bool in_range(uint32_t addr, size_t len) const { return addr <= size_ && len <= size_ - addr; }

  uint8_t* mem_;
  uint32_t size_;
};

}  // namespace swarmsat::bsp
