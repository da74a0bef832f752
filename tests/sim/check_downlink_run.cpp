// Checks a downlink run (tests/sim/vr3x_downlink.json): what
// `swarmsat-ground downlink` archived against what the satellite holds.
//   check_downlink_run OUT NODE [MIN_RECORDS]
// OUT/flash/NODE.bin is the satellite's log flash at the end of the run (the
// simulator writes it); it is mounted read-only with the firmware's own log
// store. OUT/downlink is the tool's archive. Checked:
//   - the tool says COMPLETE (summary.json) for seq 1..target, target >= MIN_RECORDS;
//   - every record on the flash with seq <= target is in the archive, byte
//     for byte (so CRC-valid: the archive refuses anything else), and the
//     archive holds nothing that is not on the flash;
//   - each CSV has exactly one row per archived record of its type, in
//     sequence order, and no record type is missing a table.
// Prints the throughput and the passes for bench/README.md.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "firmware/log/log_store.hpp"
#include "ground/downlink_archive.hpp"
#include "ground/record_types.hpp"
#include "hal/storage.hpp"

namespace {

using swarmsat::ground::Bytes;

// The flash image as a read-only hal::Storage (W25Q geometry).
class ImageStorage final : public hal::Storage {
 public:
  explicit ImageStorage(std::vector<uint8_t> b) : b_(std::move(b)) {}
  hal::StorageGeometry geometry() const override { return {static_cast<uint32_t>(b_.size()), 256, 4096}; }
  hal::Status read(uint32_t addr, uint8_t* out, size_t len) override {
    if (uint64_t{addr} + len > b_.size()) return hal::Status::invalid_argument;
    std::copy(b_.begin() + addr, b_.begin() + addr + static_cast<long>(len), out);
    return hal::Status::ok;
  }
  hal::Status program(uint32_t, const uint8_t*, size_t) override { return hal::Status::not_supported; }
  hal::Status erase(uint32_t) override { return hal::Status::not_supported; }

 private:
  std::vector<uint8_t> b_;
};

int failures = 0;
void fail(const std::string& what) {
  ++failures;
  std::cerr << "FAIL: " << what << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace swarmsat;
  if (argc < 3) {
    std::cerr << "usage: check_downlink_run OUT NODE [MIN_RECORDS]\n";
    return 2;
  }
  const std::string out = argv[1], node = argv[2];
  const uint32_t min_records = argc > 3 ? static_cast<uint32_t>(std::stoul(argv[3])) : 1000;

  std::ifstream sj(out + "/downlink/summary.json");
  if (!sj) {
    std::cerr << "FAIL: no " << out << "/downlink/summary.json\n";
    return 1;
  }
  const nlohmann::json summary = nlohmann::json::parse(sj);
  if (!summary.value("complete", false)) fail("the tool reports the range as partial: " + summary["missing"].dump());
  const uint32_t target = summary.value("seq_last", 0u);
  if (target < min_records) fail("target seq " + std::to_string(target) + " < " + std::to_string(min_records));

  // The satellite's log, as its own store reads it.
  std::ifstream fin(out + "/flash/" + node + ".bin", std::ios::binary);
  if (!fin) {
    std::cerr << "FAIL: no flash image for " << node << "\n";
    return 1;
  }
  ImageStorage img{std::vector<uint8_t>((std::istreambuf_iterator<char>(fin)), std::istreambuf_iterator<char>())};
  flight_log::LogConfig lc;
  lc.format_if_blank = false;
  flight_log::LogStore store(img, lc);
  if (store.mount(flight_log::MountMode::fresh_sector) != Status::ok) {
    std::cerr << "FAIL: the flash image does not mount\n";
    return 1;
  }
  std::map<uint32_t, Bytes> onboard;
  flight_log::LogCursor cur;
  flight_log::LogRecord rec;
  for (;;) {
    const Result<bool> r = store.next(cur, rec, 1000000);
    if (!r.ok() || !r.value()) break;
    if (rec.header.seq > target) continue;
    Bytes b(flight_log::kMaxRecordSize);
    const size_t n = flight_log::encode_record(rec.header.type, rec.header.seq, rec.header.timestamp_ms,
                                               rec.payload, rec.header.length, b.data(), b.size());
    b.resize(n);
    onboard[rec.header.seq] = b;
  }

  const ground::DownlinkArchive archive(out + "/downlink");
  size_t matched = 0;
  for (const auto& [seq, b] : onboard) {
    const auto it = archive.records().find(seq);
    if (it == archive.records().end()) {
      fail("record " + std::to_string(seq) + " is on the satellite but not on the ground");
    } else if (it->second != b) {
      fail("record " + std::to_string(seq) + " differs between satellite and ground");
    } else {
      ++matched;
    }
  }
  for (const auto& [seq, b] : archive.records())
    if (seq <= target && !onboard.count(seq)) fail("record " + std::to_string(seq) + " on the ground only");

  // The CSVs: one row per record, in sequence order, per type.
  std::map<std::string, std::vector<uint32_t>> by_table;
  for (const auto& [seq, b] : archive.records()) {
    bool typed = true;
    (void)ground::record_csv_row(b, &typed);
    by_table[ground::record_type_name(b[0] & 0x0F) + (typed ? "" : "_undecoded")].push_back(seq);
  }
  for (const auto& [table, seqs] : by_table) {
    std::ifstream csv(out + "/downlink/" + table + ".csv");
    if (!csv) {
      fail("no " + table + ".csv");
      continue;
    }
    std::string line;
    std::getline(csv, line);  // header
    std::vector<uint32_t> rows;
    while (std::getline(csv, line)) rows.push_back(static_cast<uint32_t>(std::stoul(line.substr(0, line.find(',')))));
    if (rows != seqs) fail(table + ".csv: rows do not match the archive's records");
    std::cout << table << ".csv: " << rows.size() << " rows\n";
  }

  std::printf("satellite holds %zu records with seq <= %u; ground has all of them byte for byte: %s\n",
              onboard.size(), target, matched == onboard.size() ? "yes" : "NO");
  std::printf("throughput %.1f kbit/s of records, %u pass(es), %zu session(s), %llu packets (%llu bad)\n",
              summary.value("throughput_bps", 0.0) / 1000.0, summary.value("passes", 0u),
              summary["sessions"].size(), static_cast<unsigned long long>(summary.value("packets", 0ull)),
              static_cast<unsigned long long>(summary.value("bad_packets", 0ull)));
  if (onboard.size() < min_records) fail("fewer than " + std::to_string(min_records) + " records on board");
  if (failures) {
    std::cerr << failures << " check(s) failed\n";
    return 1;
  }
  std::cout << "downlink check: PASS\n";
  return 0;
}
