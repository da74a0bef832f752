// The boot record: what must survive any reset (DESIGN.md §4). Two copies in
// two erase units of the storage region, each with a sequence number and a
// CRC-32; a save overwrites only the older copy, so a power cut at any byte of
// an erase or a program leaves the newer copy intact. Layout:
// docs/formats/boot-record.md.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/modes.hpp"
#include "firmware/app/two_copy_region.hpp"
#include "firmware/core/result.hpp"
#include "hal/reset_info.hpp"
#include "hal/storage.hpp"

namespace swarmsat::app {

struct BootRecord {
  uint32_t boot_count = 0;
  hal::ResetCause reset_cause = hal::ResetCause::unknown;
  Mode last_mode = Mode::deploy;
  ModeReason last_reason = ModeReason::first_boot;
  bool clean_shutdown = false;
};

inline constexpr uint32_t kBootRecordMagic = 0x52425753u;  // "SWBR" little-endian
inline constexpr uint8_t kBootRecordVersion = 1;
inline constexpr size_t kBootRecordSize = 20;

// Pure codec, used by the store, the tests and ground tools.
void encode_boot_record(const BootRecord& r, uint32_t seq, uint8_t out[kBootRecordSize]);
// Returns false unless magic, version, CRC and every field's range check out.
bool decode_boot_record(const uint8_t in[kBootRecordSize], BootRecord& r, uint32_t& seq);

class BootRecordStore {
 public:
  // Uses two erase units starting at `base` (aligned to the erase size).
  BootRecordStore(hal::Storage& storage, uint32_t base) : region_(storage, base) {}

  // The newest valid copy, or no_device (when none is valid: a first boot)
  // or the storage's error.
  Result<BootRecord> load();
  // Writes `r` over the older copy and reads it back.
  Status save(const BootRecord& r);

  uint32_t sequence() const { return seq_; }
  uint32_t write_failures() const { return region_.write_failures(); }

 private:
  TwoCopyRegion region_;
  uint32_t seq_ = 0;
  int newest_slot_ = -1;
};

}  // namespace swarmsat::app
