#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

struct StorageGeometry {
  uint32_t size;        // bytes in the region
  uint32_t page_size;   // largest program unit; a program never crosses a page
  uint32_t erase_size;  // erase unit (sector / NVM block), a multiple of page_size
};

// A region of NOR-like non-volatile memory, addressed from 0.
// - read: any range inside the region.
// - program: only clears bits (1->0) inside one page; programming a bit that
//   is 0 back to 1 is refused with not_erased and changes nothing.
// - erase: sets every byte of the erase unit containing `addr` to 0xFF;
//   addr must be aligned to erase_size.
// A power cut during program or erase leaves that unit in an undefined mix of
// old and new bits; callers that must survive it keep two copies and a CRC.
// Calls return when the operation has finished (bounded by the part's maximum
// program/erase time) or failed.
class Storage {
 public:
  virtual StorageGeometry geometry() const = 0;
  virtual Status read(uint32_t addr, uint8_t* out, size_t len) = 0;
  virtual Status program(uint32_t addr, const uint8_t* data, size_t len) = 0;
  virtual Status erase(uint32_t addr) = 0;

 protected:
  ~Storage() = default;
};

}  // namespace hal
