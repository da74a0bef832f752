// The last accepted ground-command sequence number (DESIGN.md §7): persisted
// before a command acts, so a replay is refused even across resets. Two
// copies in two erase units of the board's storage, each with a CRC-32, as the
// boot record does: a persist overwrites only the older copy and reads it
// back, so a power cut at any byte leaves either the old or the new value.
// Layout: docs/formats/commands.md ("Sequence store").
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "firmware/app/two_copy_region.hpp"
#include "hal/storage.hpp"

namespace swarmsat::app {

inline constexpr uint32_t kSequenceRecordMagic = 0x51535753u;  // "SWSQ" little-endian
inline constexpr uint8_t kSequenceRecordVersion = 1;
inline constexpr size_t kSequenceRecordSize = 16;

// Pure codec. The copy's order is the sequence itself: it only ever grows
// (no wrap-around; a u32 lasts 136 years at one command a second).
void encode_sequence_record(uint32_t last_accepted, uint8_t out[kSequenceRecordSize]);
bool decode_sequence_record(const uint8_t in[kSequenceRecordSize], uint32_t& last_accepted);

class SequenceStore {
 public:
  // Uses two erase units starting at `base` (aligned to the erase size).
  SequenceStore(hal::Storage& storage, uint32_t base) : region_(storage, base) {}

  // Reads both copies and keeps the larger valid value. ok when a copy was
  // valid; no_device when neither was (a first boot: last_accepted() is 0
  // and the store is ready); a storage error otherwise, and the store stays
  // not ready, so the authenticator refuses every command with storage_error
  // rather than forget which sequences were used.
  Status load();
  bool ready() const { return ready_; }
  uint32_t last_accepted() const { return last_; }

  // Writes `sequence` over the older copy and reads it back. invalid_argument
  // unless ready() and sequence > last_accepted(), or when the region cannot
  // hold two copies. last_accepted() changes only on ok.
  Status persist(uint32_t sequence);

  uint32_t write_failures() const { return region_.write_failures(); }

 private:
  TwoCopyRegion region_;
  uint32_t last_ = 0;
  int newest_slot_ = -1;
  bool ready_ = false;
};

}  // namespace swarmsat::app
