// What the ground holds of one satellite's flight log: every record received
// (the raw bytes, CRC-checked), and the sequence ranges the satellite has
// said are complete (the data packets' coverage, docs/formats/downlink.md).
// Kept in a directory so a later pass, or a restarted tool, resumes from it:
//
//   records.bin   the records back to back, exactly as on the satellite's flash
//   coverage.txt  "FROM TO" per line: inclusive sequence ranges covered
//   <type>.csv    one table per record type, sorted by sequence (written by
//                 write_csvs(); a view of records.bin, rebuilt each time)
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ground/bytes.hpp"

namespace swarmsat::ground {

// A set of inclusive uint32 ranges, merged.
class SeqRanges {
 public:
  void add(uint32_t from, uint32_t to);
  bool contains(uint32_t from, uint32_t to) const;  // all of [from, to]
  // The parts of [from, to] not in the set.
  std::vector<std::pair<uint32_t, uint32_t>> missing(uint32_t from, uint32_t to) const;
  const std::map<uint32_t, uint32_t>& ranges() const { return r_; }

 private:
  std::map<uint32_t, uint32_t> r_;  // from -> to, disjoint, not adjacent
};

class DownlinkArchive {
 public:
  // An empty directory (created when missing) or one from an earlier run:
  // records.bin and coverage.txt are read back; a torn last record (a tool
  // killed mid-write) is dropped and reported in load_note().
  explicit DownlinkArchive(std::string dir);

  // A record's bytes (header + payload) as received; false when the bytes are
  // not one whole record with a good CRC. A sequence already held is kept
  // once (true: the bytes must match; a different record under the same
  // sequence is refused and counted in conflicts()).
  bool add_record(const Bytes& record);
  void add_coverage(uint32_t from, uint32_t to);

  const std::map<uint32_t, Bytes>& records() const { return records_; }
  const SeqRanges& coverage() const { return coverage_; }
  uint32_t conflicts() const { return conflicts_; }
  const std::string& load_note() const { return load_note_; }
  const std::string& dir() const { return dir_; }

  // Appends new records to records.bin and rewrites coverage.txt (flushed).
  void save();
  // One CSV per record type present: columns per docs/formats/downlink.md.
  // Returns the file names written, with their row counts.
  std::vector<std::pair<std::string, size_t>> write_csvs() const;

 private:
  std::string dir_;
  std::map<uint32_t, Bytes> records_;
  std::vector<uint32_t> unsaved_;
  SeqRanges coverage_;
  uint32_t conflicts_ = 0;
  std::string load_note_;
};

// The CSV header of a record type's table (type 0: the opaque columns,
// seq,t_ms,type,length,payload_hex, also used by types 1..3 and 7..15).
std::string record_csv_header(uint8_t type);
// One CSV line (no newline) for a record: seq,t_ms, then the type's fields;
// *typed is false when the type's decoder refused the payload and the row
// has the opaque columns instead.
std::string record_csv_row(const Bytes& record, bool* typed = nullptr);

}  // namespace swarmsat::ground
