// firmware/comms/telemetry_snapshot: the 64-byte snapshot a telemetry_snapshot
// command returns (selector 0). A golden vector written out by hand (and
// cross-checked with Python's struct.pack(">BBBBQIIII8HIqHHhH", ...)), round
// trips including the signed fields' extremes, the decoder's refusals, and
// the table in docs/formats/commands.md ("Telemetry snapshot") against the
// code's kSnapshotFields.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "firmware/comms/telemetry_snapshot.hpp"
#include "support/hex.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Status;
using Bytes = std::vector<uint8_t>;

const char* kGoldenHex =
    "01 02 07 05"              // 0 format 1, 1 mode 2 low_power, 2 reason 7 ground_command,
                               // 3 reset cause 5 software
    "00 00 00 01 02 03 04 05"  // 4..11 uptime 0x0102030405 = 4328719365 ms
    "00 00 00 07"              // 12 boot count 7
    "00 00 1d b5"              // 16 battery 7605 mV
    "00 00 01 2c"              // 20 beacons sent 300
    "00 00 00 0c"              // 24 commands accepted 12
    "00 01 00 02 00 03 00 04"  // 28..35 rejected: malformed 1, wrong satellite 2, bad tag 3, replay
                               // 4
    "00 05 00 06 00 07 ff ff"  // 36..43 unknown command 5, bad length 6, out of bounds 7,
                               //        storage error 65535 (saturated)
    "00 01 00 00"              // 44 overruns 65536
    "00 00 01 8c c2 0f e6 f1"  // 48..55 time offset 1704067200000 - 4328719 = 1704062871281 ms
    "00 3c 00 0a"              // 56 beacon period 60 s, 58 window 10 s
    "ff a4"                    // 60 last uplink RSSI -92 dBm
    "00 0c";                   // 62 cpu 12 permille

TelemetrySnapshot golden() {
  TelemetrySnapshot s;
  s.mode = 2;
  s.mode_reason = 7;
  s.reset_cause = 5;
  s.uptime_ms = 0x0102030405ull;
  s.boot_count = 7;
  s.battery_mv = 7605;
  s.beacons_sent = 300;
  s.commands_accepted = 12;
  for (uint16_t i = 0; i < 7; ++i) s.rejections[i] = static_cast<uint16_t>(i + 1);
  s.rejections[7] = saturate_u16(70000);
  s.total_overruns = 65536;
  s.time_offset_ms = 1704067200000ll - 4328719ll;
  s.beacon_period_s = 60;
  s.window_length_s = 10;
  s.last_uplink_rssi_dbm = -92;
  s.cpu_permille = 12;
  return s;
}

void expect_equal(const TelemetrySnapshot& a, const TelemetrySnapshot& b) {
  EXPECT_EQ(a.format, b.format);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.mode_reason, b.mode_reason);
  EXPECT_EQ(a.reset_cause, b.reset_cause);
  EXPECT_EQ(a.uptime_ms, b.uptime_ms);
  EXPECT_EQ(a.boot_count, b.boot_count);
  EXPECT_EQ(a.battery_mv, b.battery_mv);
  EXPECT_EQ(a.beacons_sent, b.beacons_sent);
  EXPECT_EQ(a.commands_accepted, b.commands_accepted);
  for (size_t i = 0; i < kRejectReasonCount; ++i) EXPECT_EQ(a.rejections[i], b.rejections[i]) << i;
  EXPECT_EQ(a.total_overruns, b.total_overruns);
  EXPECT_EQ(a.time_offset_ms, b.time_offset_ms);
  EXPECT_EQ(a.beacon_period_s, b.beacon_period_s);
  EXPECT_EQ(a.window_length_s, b.window_length_s);
  EXPECT_EQ(a.last_uplink_rssi_dbm, b.last_uplink_rssi_dbm);
  EXPECT_EQ(a.cpu_permille, b.cpu_permille);
}

TEST(TelemetrySnapshot, SizeFitsAReply) {
  EXPECT_EQ(kTelemetrySnapshotSize, 64u);
  EXPECT_LE(kTelemetrySnapshotSize, kReplyMaxData);
}

TEST(TelemetrySnapshot, GoldenEncode) {
  uint8_t out[kTelemetrySnapshotSize];
  ASSERT_EQ(encode_snapshot(golden(), out, sizeof(out)), Status::ok);
  EXPECT_EQ(swarmsat::test::hex(out, sizeof(out), " "),
            swarmsat::test::hex(swarmsat::test::unhex(kGoldenHex).data(), 64, " "));
}

TEST(TelemetrySnapshot, GoldenDecode) {
  const Bytes b = swarmsat::test::unhex(kGoldenHex);
  ASSERT_EQ(b.size(), kTelemetrySnapshotSize);
  auto r = decode_snapshot(b.data(), b.size());
  ASSERT_TRUE(r.ok());
  expect_equal(r.value(), golden());
}

TEST(TelemetrySnapshot, RoundTripsRandomAndExtremeValues) {
  std::mt19937_64 rng(0x5A95u);
  for (int i = 0; i < 500; ++i) {
    TelemetrySnapshot s;
    s.mode = static_cast<uint8_t>(rng());
    s.mode_reason = static_cast<uint8_t>(rng());
    s.reset_cause = static_cast<uint8_t>(rng());
    s.uptime_ms = rng();
    s.boot_count = static_cast<uint32_t>(rng());
    s.battery_mv = static_cast<uint32_t>(rng());
    s.beacons_sent = static_cast<uint32_t>(rng());
    s.commands_accepted = static_cast<uint32_t>(rng());
    for (auto& r : s.rejections) r = static_cast<uint16_t>(rng());
    s.total_overruns = static_cast<uint32_t>(rng());
    s.time_offset_ms = static_cast<int64_t>(rng());
    s.beacon_period_s = static_cast<uint16_t>(rng());
    s.window_length_s = static_cast<uint16_t>(rng());
    s.last_uplink_rssi_dbm = static_cast<int16_t>(rng());
    s.cpu_permille = static_cast<uint16_t>(rng());
    if (i == 0) {
      s.time_offset_ms = std::numeric_limits<int64_t>::min();
      s.last_uplink_rssi_dbm = std::numeric_limits<int16_t>::min();
    } else if (i == 1) {
      s.time_offset_ms = -1;
      s.last_uplink_rssi_dbm = std::numeric_limits<int16_t>::max();
    }
    uint8_t out[kTelemetrySnapshotSize];
    ASSERT_EQ(encode_snapshot(s, out, sizeof(out)), Status::ok);
    auto r = decode_snapshot(out, sizeof(out));
    ASSERT_TRUE(r.ok()) << i;
    SCOPED_TRACE(i);
    expect_equal(r.value(), s);
  }
}

TEST(TelemetrySnapshot, RefusalsAndSaturation) {
  Bytes b = swarmsat::test::unhex(kGoldenHex);
  for (size_t n = 0; n < b.size(); ++n)
    EXPECT_EQ(decode_snapshot(b.data(), n).status(), Status::invalid_argument) << n;
  Bytes longer = b;
  longer.push_back(0);
  EXPECT_EQ(decode_snapshot(longer.data(), longer.size()).status(), Status::invalid_argument);
  EXPECT_EQ(decode_snapshot(nullptr, 64).status(), Status::invalid_argument);
  b[0] = 2;  // a layout this decoder does not know
  EXPECT_EQ(decode_snapshot(b.data(), b.size()).status(), Status::not_supported);

  uint8_t out[kTelemetrySnapshotSize + 1];
  std::fill(std::begin(out), std::end(out), 0xEE);
  EXPECT_EQ(encode_snapshot(golden(), out, kTelemetrySnapshotSize - 1), Status::overflow);
  for (uint8_t x : out) EXPECT_EQ(x, 0xEE);
  EXPECT_EQ(encode_snapshot(golden(), nullptr, 64), Status::invalid_argument);
  EXPECT_EQ(encode_snapshot(golden(), out, sizeof(out)), Status::ok);
  EXPECT_EQ(out[kTelemetrySnapshotSize], 0xEE);  // writes exactly 64 bytes

  EXPECT_EQ(saturate_u16(0), 0);
  EXPECT_EQ(saturate_u16(65535), 65535);
  EXPECT_EQ(saturate_u16(65536), 65535);
  EXPECT_EQ(saturate_u16(0xFFFFFFFFu), 65535);
}

// The table tiles bytes 0..63 with no gap or overlap, in order.
TEST(TelemetrySnapshotSchema, FieldsTileTheLayout) {
  size_t next = 0;
  std::set<std::string> names;
  for (const SnapshotField& f : kSnapshotFields) {
    EXPECT_EQ(f.offset, next) << f.name;
    next = f.offset + f.size;
    EXPECT_TRUE(names.insert(f.name).second) << "duplicate " << f.name;
  }
  EXPECT_EQ(next, kTelemetrySnapshotSize);
}

// Rows "| offset | size | `name` | ..." of the doc's "Telemetry snapshot"
// section are exactly the code's fields.
TEST(TelemetrySnapshotSchema, DocListsExactlyTheCodeTable) {
  std::ifstream in(SWARMSAT_COMMANDS_DOC);
  ASSERT_TRUE(in) << "cannot open " << SWARMSAT_COMMANDS_DOC;
  using Row = std::tuple<unsigned, unsigned, std::string>;
  std::multiset<Row> doc, code;
  const std::regex row(R"(^\| (\d+) \| (\d+) \| `([a-z0-9_]+)` \|)");
  bool in_section = false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_section = line.rfind("## Telemetry snapshot", 0) == 0;
    std::smatch m;
    if (in_section && std::regex_search(line, m, row))
      doc.insert(
          {static_cast<unsigned>(std::stoul(m[1])), static_cast<unsigned>(std::stoul(m[2])), m[3]});
  }
  for (const SnapshotField& f : kSnapshotFields) code.insert({f.offset, f.size, f.name});
  for (const Row& r : code)
    EXPECT_EQ(doc.count(r), 1u) << "not documented once: " << std::get<2>(r);
  for (const Row& r : doc)
    EXPECT_EQ(code.count(r), 1u) << "doc row not in code: " << std::get<2>(r);
  EXPECT_EQ(doc.size(), code.size());
}

}  // namespace
