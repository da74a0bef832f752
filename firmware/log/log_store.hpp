// The flight log (issue 5 item 4): an append-only circular log of records on
// a NOR flash region (hal::Storage: the external SPI NOR through
// firmware/drivers/spi_nor, or any NOR-like region), which keeps every
// committed record through a power cut at any byte of any program or erase.
// Layout and recovery, byte by byte: docs/formats/log-records.md.
//
// The region is a ring of erase units ("sectors", 4 KiB on a W25Q). Each
// in-use sector starts with a 16-byte header carrying its epoch (the ring
// position at which it was prepared: erased, then the header programmed and
// read back); records follow it back to back. The ring runs from the tail
// (oldest) to the spare: the newest prepared sector, erased past its header
// and never programmed since. Appends go into the write sector, the one
// before the spare.
//
// - append() programs the record (split at page boundaries) and reads it
//   back; it returns ok only when the bytes on flash are the record. When the
//   record does not fit in the write sector, the spare becomes the write
//   sector and the sector after it is prepared first (erase-ahead), so no
//   program ever goes into a sector that is not known erased, and the spare
//   is always ready before it is needed. When the ring is full, preparing the
//   next sector discards the oldest sector's records (retention, not loss).
//   A failed program or verify abandons the write sector (the next append
//   starts a fresh one), so a torn area is never programmed over.
// - mount() rebuilds the state from flash, reads only:
//   N sector headers (find the highest epoch), <= N more (walk the ring back
//   while epochs count down), the first record of one sector per index group
//   (the RAM index) and of the sectors walked back to the newest with
//   records, and that one sector's records (the last valid one). A torn record
//   fails its CRC and ends that sector's records: it is never returned.
//   Mount writes nothing, except when the region holds no log sector at all
//   and format_if_blank is set (then it formats: one erase, one header).
// - MountMode::fresh_sector (use it after a power loss or when unsure):
//   appends continue in the spare; the rest of the last sector is left
//   unused, because a program interrupted by a power loss may leave cells
//   that read 1 but are not cleanly erased. resume_if_clean (after a reset
//   with the flash still powered, or a clean shutdown): appends continue after
//   the last record if everything after it in its sector reads erased.
//
// Sequence numbers start at 1 and increase by one per committed record (a
// failed append consumes its number). Timestamps are spacecraft milliseconds
// (48 bits); the time seek assumes they do not decrease along the log.
//
// RAM: about 3.5 KiB (kIndexCapacity index entries of 12 bytes, two record
// buffers). No heap; every loop is bounded by the region's sector count or
// the records of one sector, and next() by its scan budget.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "firmware/log/log_record.hpp"
#include "hal/storage.hpp"

namespace swarmsat::flight_log {

enum class MountMode : uint8_t {
  fresh_sector,     // after a power loss: continue in a new sector
  resume_if_clean,  // flash stayed powered: continue in the last sector if it is clean
};

struct LogConfig {
  uint32_t base = 0;  // first byte of the region, aligned to the erase size
  uint32_t size = 0;  // bytes, a multiple of the erase size; 0: to the end of the storage
  bool format_if_blank = true;  // mount() formats a region without any log sector
};

// Which records a cursor returns. Ranges are inclusive.
struct LogFilter {
  uint16_t types = kAllTypes;  // type_bit() of each wanted type
  uint32_t seq_min = 0;
  uint32_t seq_max = 0xFFFFFFFFu;
  uint64_t t_min_ms = 0;
  uint64_t t_max_ms = ~uint64_t{0};
};

struct LogRecord {
  RecordHeader header;
  uint8_t payload[kMaxPayload] = {};
};

// A reading position. It is positioned (by the index) on its first next();
// it stays valid while records are appended (next() then returns them), and
// if the writer recycles the sector under it, it restarts at the oldest
// record and counts an overrun.
class LogCursor {
 public:
  explicit LogCursor(const LogFilter& f = {}) : filter_(f) {}
  const LogFilter& filter() const { return filter_; }
  bool done() const { return done_; }  // past seq_max or t_max_ms
  uint32_t overruns() const { return overruns_; }

 private:
  friend class LogStore;
  LogFilter filter_;
  uint32_t sector_ = 0;  // index in the region
  uint32_t offset_ = 0;
  uint32_t epoch_ = 0;
  bool positioned_ = false;
  bool done_ = false;
  uint32_t overruns_ = 0;
};

struct LogCounters {
  uint32_t appends = 0;            // records committed
  uint32_t append_errors = 0;      // append() calls that did not commit
  uint32_t rejected = 0;           // of them: bad type, length or timestamp
  uint32_t storage_errors = 0;     // read / program / erase errors
  uint32_t verify_failures = 0;    // read-back differed from what was programmed
  uint32_t sectors_prepared = 0;   // erase + header
  uint32_t sectors_recycled = 0;   // prepared over the oldest records (ring full)
  uint32_t sectors_abandoned = 0;  // write sectors left with room (failure, fresh mount)
  uint32_t mounts = 0;
  uint32_t formats = 0;
  uint32_t cursor_overruns = 0;
  uint64_t storage_reads = 0;      // read calls, for the cost of mount and seeks
  uint64_t bytes_read = 0;
};

struct MountReport {
  uint32_t sectors = 0;         // in the region
  uint32_t valid_sectors = 0;   // with a valid header (pass 1)
  uint32_t ring_sectors = 0;    // tail .. spare
  uint32_t head_records = 0;    // valid records in the newest sector with records
  bool torn_after_head = false; // something other than erased flash after the last record
  bool resumed = false;         // appends continue in that sector
  bool formatted = false;       // the region was blank and has been formatted
  uint32_t storage_reads = 0;   // read calls mount made
  uint32_t bytes_read = 0;
};

class LogStore {
 public:
  static constexpr size_t kIndexCapacity = 256;
  static constexpr uint32_t kMaxSectors = 65535;
  static constexpr uint32_t kDefaultScanBudget = 64;

  explicit LogStore(hal::Storage& storage, const LogConfig& cfg = {}) : st_(storage), cfg_(cfg) {}

  // Rebuilds the state from flash (see above). invalid_argument for a
  // geometry the log cannot use (fewer than 3 sectors, an erase unit under
  // 256 bytes, misaligned region), no_device for a blank region without
  // format_if_blank, or the storage's error (and nothing is formatted then).
  Status mount(MountMode mode = MountMode::fresh_sector);
  // Starts a new, empty log: prepares sector 0 with an epoch above every
  // sector on flash, so old sectors never rejoin the ring. One erase.
  Status format();

  // Commits one record and returns its sequence number; ok only when it is
  // programmed and read back. May prepare a sector first (one erase: 45 ms
  // typical, bounded by the driver). invalid_argument for a type outside
  // 1..15, more than kMaxPayload bytes or a timestamp past 48 bits.
  Result<uint32_t> append(RecordType type, uint64_t timestamp_ms, const uint8_t* payload, size_t len) {
    return append(static_cast<uint8_t>(type), timestamp_ms, payload, len);
  }
  Result<uint32_t> append(uint8_t type, uint64_t timestamp_ms, const uint8_t* payload, size_t len);

  // The cursor's next matching record: true (in out), false at the end (for
  // now: later appends are found by a later call, unless the cursor is
  // done()), busy when scan_budget records or sectors were looked at without
  // a match (call again: the cursor has moved on), or the storage's error.
  Result<bool> next(LogCursor& c, LogRecord& out, uint32_t scan_budget = kDefaultScanBudget);

  bool mounted() const { return mounted_; }
  bool has_records() const { return have_records_; }
  uint32_t last_seq() const { return last_seq_; }  // newest committed (valid if has_records)
  uint64_t last_timestamp_ms() const { return last_ts_; }
  uint32_t next_seq() const { return next_seq_; }
  uint32_t sector_count() const { return n_; }
  uint32_t sector_size() const { return sector_size_; }
  uint32_t ring_sectors() const { return ring_len_; }
  uint32_t index_span() const { return span_; }  // sectors per index entry
  // Bytes left in the write sector (0 when the next append opens a new one).
  uint32_t write_room() const { return write_open_ ? sector_size_ - write_offset_ : 0; }
  const LogCounters& counters() const { return counters_; }
  const MountReport& mount_report() const { return report_; }

 private:
  enum class Rec : uint8_t { valid, invalid, error };
  struct IndexEntry {
    uint32_t seq;
    uint32_t ts_lo;
    uint16_t ts_hi;
    uint16_t sector;  // kNoSector: empty
    uint64_t ts() const { return (uint64_t{ts_hi} << 32) | ts_lo; }
  };
  static constexpr uint16_t kNoSector = 0xFFFF;

  Status configure();
  Status rd(uint32_t addr, uint8_t* out, size_t len);
  Rec read_header(uint32_t sector, uint32_t& epoch, Status& err);
  Rec read_record(uint32_t sector, uint32_t offset, RecordHeader& h, uint8_t* payload, Status& err);
  Status prepare_sector(uint32_t sector, uint32_t epoch);
  Status grow_ring();
  Status open_next_sector();
  Status program_span(uint32_t addr, const uint8_t* data, size_t len);
  Status build_index();
  void index_note(uint32_t sector, uint32_t seq, uint64_t ts);
  Status position(LogCursor& c);
  void reset_state();

  uint32_t addr_of(uint32_t sector) const { return base_ + sector * sector_size_; }
  uint32_t phys(uint32_t ring_pos) const { return (tail_ + ring_pos) % n_; }
  uint32_t ring_pos(uint32_t sector) const { return (sector + n_ - tail_) % n_; }
  bool in_ring(uint32_t sector) const { return sector < n_ && ring_pos(sector) < ring_len_; }
  uint32_t epoch_of(uint32_t sector) const { return tail_epoch_ + ring_pos(sector); }
  uint32_t spare() const { return phys(ring_len_ - 1); }

  hal::Storage& st_;
  LogConfig cfg_;
  LogCounters counters_{};
  MountReport report_{};
  // Geometry.
  uint32_t base_ = 0;
  uint32_t n_ = 0;
  uint32_t sector_size_ = 0;
  uint32_t page_size_ = 0;
  uint8_t sector_log2_ = 0;
  uint32_t span_ = 1;
  // The ring.
  bool mounted_ = false;
  uint32_t tail_ = 0;
  uint32_t tail_epoch_ = 0;
  uint32_t ring_len_ = 0;
  bool spare_clean_ = false;
  // The newest record.
  bool have_records_ = false;
  uint32_t last_seq_ = 0;
  uint64_t last_ts_ = 0;
  uint32_t next_seq_ = 1;
  // Writing.
  bool write_open_ = false;
  uint32_t write_sector_ = 0;
  uint32_t write_offset_ = 0;
  IndexEntry index_[kIndexCapacity] = {};
  uint8_t buf_[kMaxRecordSize] = {};
  uint8_t check_[kMaxRecordSize] = {};
};

}  // namespace swarmsat::flight_log
