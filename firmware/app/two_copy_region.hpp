// Two copies of a small record in two erase units of a storage region: the
// mechanism shared by every record that must survive a power cut at any byte
// of its write (boot record, command sequence). A write goes over the older
// copy only and is read back, so the newer copy is never at risk. What a
// record looks like, and which valid copy is newer, is its owner's business.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "hal/storage.hpp"

namespace swarmsat::app {

class TwoCopyRegion {
 public:
  static constexpr size_t kMaxRecord = 64;

  // The copies live at `base` and `base + erase_size` (base aligned).
  TwoCopyRegion(hal::Storage& storage, uint32_t base) : storage_(storage), base_(base) {}

  Status read(int slot, uint8_t* out, size_t len);
  // Erases the copy that is not `newest` (0 or 1; -1 when neither is valid,
  // then copy 0), programs `record` there and reads it back. On ok, *written
  // is the copy written; on error nothing else changed and the error counts.
  Status write_over_older(int newest, const uint8_t* record, size_t len, int* written);
  uint32_t write_failures() const { return write_failures_; }

 private:
  uint32_t slot_addr(int slot) const;
  hal::Storage& storage_;
  uint32_t base_;
  uint32_t write_failures_ = 0;
};

}  // namespace swarmsat::app
