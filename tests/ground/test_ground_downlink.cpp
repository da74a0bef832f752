// The ground side of the bulk downlink: the sequence ranges and the archive
// (records.bin, coverage.txt, the CSVs), the record type names, the
// downlink-start command words, DownlinkSession against a scripted fake
// satellite whose frames are built with the firmware's own codecs, and the
// `downlink` subcommand's argument checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_auth.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/log/log_record.hpp"
#include "ground/command_spec.hpp"
#include "ground/downlink.hpp"
#include "ground/downlink_archive.hpp"
#include "ground/error.hpp"
#include "ground/record_types.hpp"
#include "support.hpp"
#include "tests/unit/support/fake_hal.hpp"

namespace {

using namespace swarmsat;
using namespace swarmsat::ground;
using swarmsat::ground::test::read_file;
using swarmsat::ground::test::run_tool;
using swarmsat::ground::test::TempDir;
using swarmsat::ground::test::test_key;
using swarmsat::ground::test::test_key_path;
using swarmsat::ground::test::write_file;
using Gaps = std::vector<std::pair<uint32_t, uint32_t>>;
namespace fl = swarmsat::flight_log;

// ------------------------------------------------------------------ helpers

Bytes record(uint8_t type, uint32_t seq, uint64_t t_ms, const Bytes& payload) {
  Bytes out(fl::kMaxRecordSize);
  const size_t n = fl::encode_record(type, seq, t_ms, payload.empty() ? nullptr : payload.data(),
                                     payload.size(), out.data(), out.size());
  EXPECT_GT(n, 0u);
  out.resize(n);
  return out;
}
// An opaque record (gps_fix) whose payload says its sequence.
Bytes gps(uint32_t seq) { return record(1, seq, uint64_t{seq} * 1000, {0xC0, uint8_t(seq)}); }

Bytes power_payload(const fl::PowerSample& s) {
  Bytes p(fl::kPowerSampleSize);
  fl::encode_power_sample(s, p.data());
  return p;
}
Bytes dose_payload(const fl::DosimeterSample& s) {
  Bytes p(fl::kDosimeterSampleSize);
  fl::encode_dosimeter_sample(s, p.data());
  return p;
}
Bytes event_payload(uint16_t code, fl::EventSeverity sev, uint8_t src, uint32_t a0, uint32_t a1,
                    const std::string& text) {
  fl::EventRecord e;
  e.code = code;
  e.severity = sev;
  e.source = src;
  e.arg0 = a0;
  e.arg1 = a1;
  e.text_len = static_cast<uint8_t>(text.size());
  std::memcpy(e.text, text.data(), text.size());
  Bytes p(fl::kEventFixedSize + fl::kMaxEventText);
  const size_t n = fl::encode_event(e, p.data(), p.size());
  EXPECT_GT(n, 0u);
  p.resize(n);
  return p;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}
std::vector<Json> json_lines(const std::string& text) {
  std::vector<Json> v;
  for (const auto& l : lines(text)) v.push_back(Json::parse(l));
  return v;
}

// ------------------------------------------------------------------ SeqRanges

Gaps ranges_of(const SeqRanges& r) { return Gaps(r.ranges().begin(), r.ranges().end()); }

TEST(GroundDownlinkRanges, AddMergesOverlappingAdjacentContainedAndOutOfOrder) {
  SeqRanges r;
  r.add(10, 20);
  r.add(30, 40);
  EXPECT_EQ(ranges_of(r), (Gaps{{10, 20}, {30, 40}}));
  r.add(15, 25);  // overlaps the first
  EXPECT_EQ(ranges_of(r), (Gaps{{10, 25}, {30, 40}}));
  r.add(12, 14);  // contained
  EXPECT_EQ(ranges_of(r), (Gaps{{10, 25}, {30, 40}}));
  r.add(41, 45);  // adjacent after
  r.add(5, 9);    // adjacent before
  EXPECT_EQ(ranges_of(r), (Gaps{{5, 25}, {30, 45}}));
  r.add(26, 29);  // fills the gap exactly: one range
  EXPECT_EQ(ranges_of(r), (Gaps{{5, 45}}));
  r.add(1, 100);  // swallows everything
  EXPECT_EQ(ranges_of(r), (Gaps{{1, 100}}));
  r.add(7, 3);  // from > to: nothing
  EXPECT_EQ(ranges_of(r), (Gaps{{1, 100}}));

  SeqRanges o;  // out of order, spanning several at once
  o.add(50, 50);
  o.add(30, 30);
  o.add(10, 10);
  o.add(20, 20);
  EXPECT_EQ(ranges_of(o), (Gaps{{10, 10}, {20, 20}, {30, 30}, {50, 50}}));
  o.add(11, 49);
  EXPECT_EQ(ranges_of(o), (Gaps{{10, 50}}));
}

TEST(GroundDownlinkRanges, EdgesAtZeroAndMax) {
  SeqRanges r;
  r.add(0, 0);
  r.add(0xFFFFFFFFu, 0xFFFFFFFFu);
  EXPECT_EQ(ranges_of(r), (Gaps{{0, 0}, {0xFFFFFFFFu, 0xFFFFFFFFu}}));
  EXPECT_TRUE(r.contains(0, 0));
  EXPECT_TRUE(r.contains(0xFFFFFFFFu, 0xFFFFFFFFu));
  EXPECT_EQ(r.missing(0, 0xFFFFFFFFu), (Gaps{{1, 0xFFFFFFFEu}}));
  r.add(1, 0xFFFFFFFEu);  // adjacent on both sides, no overflow
  EXPECT_EQ(ranges_of(r), (Gaps{{0, 0xFFFFFFFFu}}));
  EXPECT_TRUE(r.contains(0, 0xFFFFFFFFu));
  EXPECT_TRUE(r.missing(0, 0xFFFFFFFFu).empty());

  SeqRanges top;
  top.add(0xFFFFFFF0u, 0xFFFFFFFFu);
  top.add(0xFFFFFFE0u, 0xFFFFFFEFu);
  EXPECT_EQ(ranges_of(top), (Gaps{{0xFFFFFFE0u, 0xFFFFFFFFu}}));
  EXPECT_EQ(top.missing(0xFFFFFFD0u, 0xFFFFFFFFu), (Gaps{{0xFFFFFFD0u, 0xFFFFFFDFu}}));
}

TEST(GroundDownlinkRanges, ContainsAndMissing) {
  SeqRanges empty;
  EXPECT_EQ(empty.missing(1, 10), (Gaps{{1, 10}}));
  EXPECT_FALSE(empty.contains(5, 5));
  EXPECT_TRUE(empty.missing(10, 1).empty());  // an empty query

  SeqRanges r;
  r.add(5, 10);
  r.add(20, 30);
  EXPECT_TRUE(r.contains(5, 10));
  EXPECT_TRUE(r.contains(7, 8));
  EXPECT_FALSE(r.contains(5, 11));
  EXPECT_FALSE(r.contains(4, 10));
  EXPECT_FALSE(r.contains(5, 20));
  EXPECT_EQ(r.missing(1, 40), (Gaps{{1, 4}, {11, 19}, {31, 40}}));  // start, middle, end
  EXPECT_EQ(r.missing(5, 30), (Gaps{{11, 19}}));                    // middle only
  EXPECT_EQ(r.missing(8, 25), (Gaps{{11, 19}}));
  EXPECT_EQ(r.missing(12, 15), (Gaps{{12, 15}}));  // inside a gap
  EXPECT_EQ(r.missing(25, 35), (Gaps{{31, 35}}));
  EXPECT_TRUE(r.missing(21, 29).empty());  // full coverage
}

// ------------------------------------------------------------------ archive

TEST(GroundDownlinkArchive, AddRecordTakesOnlyWholeGoodRecordsOnce) {
  TempDir d;
  DownlinkArchive a(d.file("arch"));
  EXPECT_TRUE(std::filesystem::is_directory(d.file("arch")));  // created
  EXPECT_TRUE(a.load_note().empty());

  const Bytes r1 = gps(1);
  Bytes flipped = gps(2);
  flipped.back() ^= 0x10;  // a payload bit: the CRC fails
  Bytes truncated = gps(3);
  truncated.pop_back();
  Bytes longer = gps(4);
  longer.push_back(0);  // a record and one more byte is not one record
  EXPECT_TRUE(a.add_record(r1));
  EXPECT_FALSE(a.add_record(flipped));
  EXPECT_FALSE(a.add_record(truncated));
  EXPECT_FALSE(a.add_record(longer));
  EXPECT_FALSE(a.add_record({}));
  EXPECT_EQ(a.records().size(), 1u);

  EXPECT_TRUE(a.add_record(r1));  // the same again: kept once, no conflict
  EXPECT_EQ(a.records().size(), 1u);
  EXPECT_EQ(a.conflicts(), 0u);

  const Bytes other = record(1, 1, 1000, {0xEE});  // same sequence, other bytes
  EXPECT_FALSE(a.add_record(other));
  EXPECT_EQ(a.conflicts(), 1u);
  EXPECT_EQ(a.records().at(1), r1);  // what we had is kept
}

TEST(GroundDownlinkArchive, SaveThenReopenReadsRecordsAndCoverageBack) {
  TempDir d;
  const std::string dir = d.file("arch");
  {
    DownlinkArchive a(dir);
    for (uint32_t s : {3u, 1u, 2u}) ASSERT_TRUE(a.add_record(gps(s)));
    a.add_coverage(1, 3);
    a.add_coverage(7, 9);
    a.save();
    ASSERT_TRUE(a.add_record(gps(7)));  // a second save appends only the new one
    a.save();
  }
  EXPECT_EQ(read_file(dir + "/records.bin").size(), 4 * gps(1).size());
  DownlinkArchive b(dir);
  EXPECT_TRUE(b.load_note().empty());
  ASSERT_EQ(b.records().size(), 4u);
  for (uint32_t s : {1u, 2u, 3u, 7u}) EXPECT_EQ(b.records().at(s), gps(s)) << s;
  EXPECT_EQ(ranges_of(b.coverage()), (Gaps{{1, 3}, {7, 9}}));
  b.save();  // nothing new: records.bin unchanged
  EXPECT_EQ(read_file(dir + "/records.bin").size(), 4 * gps(1).size());
}

TEST(GroundDownlinkArchive, TornTailIsDroppedAndRepaired) {
  TempDir d;
  const std::string dir = d.file("arch");
  {
    DownlinkArchive a(dir);
    ASSERT_TRUE(a.add_record(gps(1)));
    ASSERT_TRUE(a.add_record(gps(2)));
    a.save();
  }
  const std::string whole = read_file(dir + "/records.bin");
  const Bytes half = gps(3);
  write_file(dir + "/records.bin",
             whole + std::string(half.begin(), half.begin() + half.size() / 2));
  {
    DownlinkArchive a(dir);
    EXPECT_NE(a.load_note().find("torn"), std::string::npos) << a.load_note();
    EXPECT_NE(a.load_note().find(std::to_string(half.size() / 2) + " bytes"), std::string::npos)
        << a.load_note();
    EXPECT_EQ(a.records().size(), 2u);
    EXPECT_EQ(read_file(dir + "/records.bin"), whole);  // repaired
    ASSERT_TRUE(a.add_record(gps(3)));
    a.save();  // appends after the whole records, not after the torn bytes
  }
  DownlinkArchive b(dir);
  EXPECT_TRUE(b.load_note().empty()) << b.load_note();
  EXPECT_EQ(b.records().size(), 3u);
}

TEST(GroundDownlinkArchive, MalformedCoverageLineIsAnInputError) {
  for (const char* bad : {"1 x\n", "5\n", "9 3\n", "1 4294967296\n", "1 5 junk\n", "1 5x\n"}) {
    TempDir d;
    std::filesystem::create_directories(d.file("arch"));
    write_file(d.file("arch/coverage.txt"), std::string("# comment\n1 2\n") + bad);
    try {
      DownlinkArchive a(d.file("arch"));
      ADD_FAILURE() << "accepted coverage line '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("coverage.txt:3"), std::string::npos) << e.what();
    }
  }
  TempDir d;  // comments, blank lines and CRLF are fine
  std::filesystem::create_directories(d.file("arch"));
  write_file(d.file("arch/coverage.txt"), "# c\n\n1 2\r\n4 4294967295\n");
  DownlinkArchive a(d.file("arch"));
  EXPECT_EQ(ranges_of(a.coverage()), (Gaps{{1, 2}, {4, 0xFFFFFFFFu}}));
}

TEST(GroundDownlinkArchive, CsvsOnePerTypeDecodedSortedAndQuoted) {
  TempDir d;
  DownlinkArchive a(d.file("arch"));
  fl::PowerSample p1;
  p1.battery_mv = 4012;
  p1.battery_ma = -350;
  p1.solar_mv = 5100;
  p1.solar_ma = 420;
  p1.bus_mv = 3300;
  p1.battery_temp_cc = -1250;
  p1.mode = 2;
  p1.flags = fl::kPowerCharging | fl::kPowerSunlit;
  fl::PowerSample p2 = p1;
  p2.battery_mv = 3900;
  p2.battery_ma = 120;
  fl::DosimeterSample ds;
  ds.channel = 1;
  ds.flags = fl::kDoseSaturated;
  ds.raw_mv = 2047;
  ds.dose_ugy = 123456789;
  ds.sensor_temp_cc = -300;
  ds.rate_ugy_per_h = 65535;
  // Inserted out of order: the tables are by sequence.
  ASSERT_TRUE(a.add_record(record(5, 9, 9000, power_payload(p2))));
  ASSERT_TRUE(a.add_record(record(5, 2, 2000, power_payload(p1))));
  ASSERT_TRUE(a.add_record(record(4, 3, 3000, dose_payload(ds))));
  ASSERT_TRUE(a.add_record(
      record(6, 4, 4000,
             event_payload(513, fl::EventSeverity::warning, 7, 1, 0xFFFFFFFFu, "say \"hi\", ok"))));
  ASSERT_TRUE(a.add_record(record(1, 5, 5000, {0xDE, 0xAD, 0xBE, 0xEF})));
  ASSERT_TRUE(a.add_record(record(9, 6, 6000, {})));               // reserved type, empty
  ASSERT_TRUE(a.add_record(record(5, 7, 7000, {1, 2, 3, 4, 5})));  // too short a power sample

  auto written = a.write_csvs();
  std::sort(written.begin(), written.end());
  EXPECT_EQ(written, (std::vector<std::pair<std::string, size_t>>{{"dosimeter.csv", 1},
                                                                  {"event.csv", 1},
                                                                  {"gps_fix.csv", 1},
                                                                  {"power_sample.csv", 2},
                                                                  {"power_sample_undecoded.csv", 1},
                                                                  {"type9.csv", 1}}));
  EXPECT_EQ(
      lines(read_file(d.file("arch/power_sample.csv"))),
      (std::vector<std::string>{
          "seq,t_ms,battery_mv,battery_ma,solar_mv,solar_ma,bus_mv,battery_temp_cc,mode,flags",
          "2,2000,4012,-350,5100,420,3300,-1250,2,3", "9,9000,3900,120,5100,420,3300,-1250,2,3"}));
  EXPECT_EQ(lines(read_file(d.file("arch/dosimeter.csv"))),
            (std::vector<std::string>{
                "seq,t_ms,channel,flags,raw_mv,dose_ugy,sensor_temp_cc,rate_ugy_per_h",
                "3,3000,1,1,2047,123456789,-300,65535"}));
  EXPECT_EQ(lines(read_file(d.file("arch/event.csv"))),
            (std::vector<std::string>{"seq,t_ms,code,severity,source,arg0,arg1,text",
                                      "4,4000,513,2,7,1,4294967295,\"say \"\"hi\"\", ok\""}));
  EXPECT_EQ(lines(read_file(d.file("arch/gps_fix.csv"))),
            (std::vector<std::string>{"seq,t_ms,type,length,payload_hex", "5,5000,1,4,deadbeef"}));
  EXPECT_EQ(lines(read_file(d.file("arch/type9.csv"))),
            (std::vector<std::string>{"seq,t_ms,type,length,payload_hex", "6,6000,9,0,"}));
  EXPECT_EQ(
      lines(read_file(d.file("arch/power_sample_undecoded.csv"))),
      (std::vector<std::string>{"seq,t_ms,type,length,payload_hex", "7,7000,5,5,0102030405"}));
  bool typed = true;
  EXPECT_EQ(record_csv_row(record(5, 7, 7000, {1, 2, 3, 4, 5}), &typed), "7,7000,5,5,0102030405");
  EXPECT_FALSE(typed);
}

// ------------------------------------------------------------------ record types

TEST(GroundDownlinkRecordTypes, NamesBothWaysListsNumbersAndErrors) {
  const std::vector<std::string> names = {"gps_fix",      "ranging", "crosslink_stats", "dosimeter",
                                          "power_sample", "event",   "nav_state"};
  for (uint8_t t = 1; t <= 7; ++t) {
    EXPECT_EQ(record_type_name(t), names[t - 1]);
    EXPECT_EQ(parse_record_types(names[t - 1]), fl::type_bit(t)) << names[t - 1];
    EXPECT_EQ(parse_record_types(std::to_string(t)), fl::type_bit(t));
  }
  for (uint8_t t = 8; t <= 15; ++t) {
    EXPECT_EQ(record_type_name(t), "type" + std::to_string(t));
    EXPECT_EQ(parse_record_types(record_type_name(t)), fl::type_bit(t));
    EXPECT_EQ(parse_record_types(std::to_string(t)), fl::type_bit(t));
  }
  EXPECT_EQ(parse_record_types("all"), fl::kAllTypes);
  EXPECT_EQ(parse_record_types("power_sample,dosimeter"),
            fl::type_bit(fl::RecordType::power_sample) | fl::type_bit(fl::RecordType::dosimeter));
  EXPECT_EQ(parse_record_types("gps_fix,6,type12"),
            fl::type_bit(uint8_t{1}) | fl::type_bit(uint8_t{6}) | fl::type_bit(uint8_t{12}));
  EXPECT_EQ(parse_record_types("event,event"), fl::type_bit(fl::RecordType::event));

  for (const char* bad : {"weather", "0", "16", "", "event,,dosimeter", "all,event", "Event"})
    EXPECT_THROW(parse_record_types(bad), InputError) << bad;
  try {
    parse_record_types("power_sample,weather");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown record type 'weather'"), std::string::npos)
        << e.what();
  }
}

// ------------------------------------------------------------------ command words

comms::DownlinkRequest request_of(const CommandRequest& r) {
  EXPECT_EQ(r.command_id, static_cast<uint8_t>(comms::CommandId::downlink_start));
  EXPECT_EQ(r.args.size(), comms::kDownlinkRequestSize);
  if (r.args.size() != comms::kDownlinkRequestSize) return {};
  return comms::decode_downlink_request(r.args.data());
}

TEST(GroundCommandWords, RangeCalEncodesTheFitAndRefusesWhatTheSatelliteWould) {
  const CommandRequest r = parse_command_words({"range-cal", "0x3B", "-12000000", "-42500", "50000", "300"}, {});
  EXPECT_EQ(r.command_id, static_cast<uint8_t>(comms::CommandId::set_range_calibration));
  ASSERT_EQ(r.args.size(), 17u);
  const comms::RangeCalibrationArgs a = comms::decode_range_calibration(r.args.data());
  EXPECT_EQ(a.peer, 0x3B);
  EXPECT_EQ(a.scale_error_ppb, -12000000);
  EXPECT_EQ(a.offset_mm, -42500);
  EXPECT_EQ(a.sigma_scale_ppb, 50000u);
  EXPECT_EQ(a.sigma_offset_mm, 300u);
  EXPECT_EQ(comms::decode_range_calibration(parse_command_words({"range-cal", "58", "0", "7"}, {}).args.data())
                .sigma_offset_mm,
            0u);
  EXPECT_THROW(parse_command_words({"range-cal", "58", "200000000", "0"}, {}), InputError);  // a off by 20 %
  EXPECT_THROW(parse_command_words({"range-cal", "0", "0", "0"}, {}), InputError);          // no teammate 0
  EXPECT_THROW(parse_command_words({"range-cal", "58", "0"}, {}), InputError);              // too few words
  EXPECT_THROW(parse_command_words({"range-cal", "58", "x", "0"}, {}), InputError);
}

TEST(GroundDownlinkCommand, DownlinkStartWordsEncodeTheRequest) {
  comms::DownlinkRequest q = request_of(parse_command_words({"downlink-start", "all"}, {}));
  EXPECT_EQ(q.types, fl::kAllTypes);
  EXPECT_EQ(q.seq_first, 0u);
  EXPECT_EQ(q.seq_last, 0xFFFFFFFFu);
  EXPECT_EQ(q.t_first_s, 0u);
  EXPECT_EQ(q.t_last_s, 0xFFFFFFFFu);

  q = request_of(parse_command_words({"downlink-start", "power_sample,event", "100", "250"}, {}));
  EXPECT_EQ(q.types,
            fl::type_bit(fl::RecordType::power_sample) | fl::type_bit(fl::RecordType::event));
  EXPECT_EQ(q.seq_first, 100u);
  EXPECT_EQ(q.seq_last, 250u);
  EXPECT_EQ(q.t_last_s, 0xFFFFFFFFu);

  q = request_of(parse_command_words({"downlink_start", "4", "7", "last", "60", "last"}, {}));
  EXPECT_EQ(q.types, fl::type_bit(fl::RecordType::dosimeter));
  EXPECT_EQ(q.seq_first, 7u);
  EXPECT_EQ(q.seq_last, 0xFFFFFFFFu);
  EXPECT_EQ(q.t_first_s, 60u);
  EXPECT_EQ(q.t_last_s, 0xFFFFFFFFu);

  q = request_of(parse_command_words({"downlink-start", "all", "1", "2", "3", "0x10"}, {}));
  EXPECT_EQ(q.t_first_s, 3u);
  EXPECT_EQ(q.t_last_s, 16u);
  EXPECT_TRUE(comms::downlink_request_valid(q));
}

TEST(GroundDownlinkCommand, DownlinkStartRefusals) {
  auto message = [](const std::vector<std::string>& w) -> std::string {
    try {
      parse_command_words(w, {});
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  std::string m = message({"downlink-start", "all", "20", "10"});
  EXPECT_NE(m.find("out of bounds"), std::string::npos) << m;
  EXPECT_NE(m.find("SEQ_FIRST <= SEQ_LAST"), std::string::npos) << m;
  m = message({"downlink-start", "all", "0", "last", "50", "10"});
  EXPECT_NE(m.find("out of bounds"), std::string::npos) << m;
  m = message({"downlink-start", "weather"});
  EXPECT_NE(m.find("unknown record type 'weather'"), std::string::npos) << m;
  m = message({"downlink-start"});
  EXPECT_NE(m.find("usage: downlink-start TYPES"), std::string::npos) << m;
  m = message({"downlink-start", "all", "1", "2", "3", "4", "5"});
  EXPECT_NE(m.find("usage"), std::string::npos) << m;
  m = message({"downlink-start", "all", "4294967296"});
  EXPECT_NE(m.find("SEQ_FIRST"), std::string::npos) << m;
  m = message({"downlink-start", "all", "x"});
  EXPECT_NE(m.find("SEQ_FIRST"), std::string::npos) << m;
}

// ------------------------------------------------------------------ the session

constexpr uint8_t kSat = 0x3A;

Json rx(uint64_t t, const Bytes& b, bool crc_ok = true) {
  return {{"type", "rx"},     {"t_us", t},           {"station", "stanford"},
          {"crc_ok", crc_ok}, {"hex", to_hex(b)},    {"rssi_dbm", -100.5},
          {"snr_db", 5.0},    {"freq_hz", 915600000}};
}

// The satellite's side: its authenticator (to check what the tool sends)
// and its frames, built with the firmware's codecs.
struct FakeSatellite {
  swarmsat::test::FakeStorage mem;
  app::SequenceStore seq{mem, 0};
  Key key = test_key();
  comms::CommandAuthenticator auth;
  uint8_t dl_key[32] = {};
  uint32_t packet_id = 0;
  FakeSatellite() : auth(key.ref(), seq, kSat) {
    EXPECT_EQ(seq.load(), Status::no_device);
    comms::derive_downlink_key(key.ref(), dl_key);
  }

  Bytes beacon() {
    comms::Beacon b;
    b.satellite_id = kSat;
    b.packet_id = packet_id++;
    uint8_t out[comms::kBeaconSize];
    EXPECT_EQ(comms::encode_beacon(b, out), Status::ok);
    EXPECT_EQ(out[0], 0xFF);
    return Bytes(out, out + sizeof(out));
  }
  Bytes reply(uint32_t sequence, comms::AckResult result, std::optional<uint32_t> newest) {
    const comms::AckFrame a{kSat, static_cast<uint8_t>(comms::CommandId::downlink_start), sequence,
                            static_cast<uint8_t>(result)};
    uint8_t data[4] = {};
    if (newest) {
      data[0] = uint8_t(*newest >> 24);
      data[1] = uint8_t(*newest >> 16);
      data[2] = uint8_t(*newest >> 8);
      data[3] = uint8_t(*newest);
    }
    uint8_t out[comms::kReplyMaxSize];
    const auto n = comms::encode_reply(a, data, newest ? 4 : 0, key.ref(), out, sizeof(out));
    EXPECT_TRUE(n.ok());
    return Bytes(out, out + (n.ok() ? n.value() : 0));
  }
  static Bytes data(uint32_t session, uint16_t burst, uint8_t index, uint8_t count, uint32_t from,
                    uint32_t to, const std::vector<Bytes>& records, uint8_t flags = 0) {
    comms::DownlinkDataHeader h;
    h.satellite_id = kSat;
    h.session = session;
    h.burst = burst;
    h.index = index;
    h.count = count;
    h.flags = flags;
    h.covers_from = from;
    h.covers_to = to;
    Bytes b(comms::kDownlinkDataHeaderSize);
    comms::encode_downlink_data_header(h, b.data());
    for (const Bytes& r : records) b.insert(b.end(), r.begin(), r.end());
    EXPECT_LE(b.size(), comms::kDownlinkMaxPacket);
    return b;
  }
  // Records from..to (gps_fix), as the satellite would pack them.
  static std::vector<Bytes> recs(uint32_t from, uint32_t to) {
    std::vector<Bytes> v;
    for (uint32_t s = from; s <= to; ++s) v.push_back(gps(s));
    return v;
  }
  static Bytes poll(uint32_t session, uint16_t burst, uint8_t count) {
    uint8_t out[comms::kDownlinkPollSize];
    comms::encode_downlink_poll({kSat, session, burst, count}, out);
    return Bytes(out, out + sizeof(out));
  }
  // The one tx in `out` (then done) as the satellite's authenticator sees it.
  comms::Verdict command(const std::vector<Json>& out) {
    EXPECT_EQ(out.size(), 2u);
    if (out.size() != 2) return {};
    EXPECT_EQ(out[0]["type"], "tx");
    EXPECT_EQ(out[1]["type"], "done");
    const Bytes b = parse_hex(out[0]["hex"].get<std::string>());
    return auth.check(b.data(), b.size());
  }
  // The one tx in `out` (then done) as a downlink ack, verified.
  comms::DownlinkAck ack(const std::vector<Json>& out) {
    EXPECT_EQ(out.size(), 2u);
    if (out.size() != 2) return {};
    EXPECT_EQ(out[0]["type"], "tx");
    const Bytes b = parse_hex(out[0]["hex"].get<std::string>());
    const auto a = comms::verify_downlink_ack(b.data(), b.size(), comms::KeyRef{dl_key, 32});
    EXPECT_TRUE(a.ok()) << to_string(a.status());
    return a.ok() ? a.value() : comms::DownlinkAck{};
  }
};

bool only_done(const std::vector<Json>& r) {
  return r.size() == 1 && r[0] == Json{{"type", "done"}};
}

class GroundDownlinkSession : public ::testing::Test {
 protected:
  DownlinkToolConfig config() {
    DownlinkToolConfig c(test_key());
    c.seq_file = dir.file("seq");
    c.satellite_id = kSat;
    c.after_s = 100;
    c.out_dir = dir.file("archive");
    return c;
  }
  void make(DownlinkToolConfig c) { s = std::make_unique<DownlinkSession>(std::move(c), log, err); }
  void make() { make(config()); }

  // A beacon at t (s) answered with a downlink_start for [first, last].
  uint32_t start(double t_s, uint32_t first, uint32_t last) {
    const comms::Verdict v = sat.command(s->handle(rx(us(t_s), sat.beacon())));
    EXPECT_TRUE(v.accepted) << int(v.reason);
    EXPECT_EQ(v.frame.command_id, static_cast<uint8_t>(comms::CommandId::downlink_start));
    EXPECT_EQ(v.frame.arg_len, comms::kDownlinkRequestSize);
    const comms::DownlinkRequest q = comms::decode_downlink_request(v.frame.args);
    EXPECT_EQ(q.types, fl::kAllTypes);
    EXPECT_EQ(q.seq_first, first);
    EXPECT_EQ(q.seq_last, last);
    EXPECT_EQ(q.t_first_s, 0u);
    EXPECT_EQ(q.t_last_s, 0xFFFFFFFFu);
    return v.frame.sequence;
  }
  static uint64_t us(double t_s) { return static_cast<uint64_t>(t_s * 1e6); }

  TempDir dir;
  FakeSatellite sat;
  std::ostringstream log, err;
  std::unique_ptr<DownlinkSession> s;
};

TEST_F(GroundDownlinkSession, BeaconBeforeAfterSStartsNothingThenOneSignedStart) {
  make();
  EXPECT_TRUE(only_done(s->handle({{"type", "hello"}, {"t_us", 0}})));
  EXPECT_TRUE(only_done(s->handle(rx(us(50), sat.beacon()))));  // before --after-s
  Bytes other = sat.beacon();
  other[1] = 0x3B;  // another satellite's beacon (check byte does not cover the header)
  EXPECT_TRUE(only_done(s->handle(rx(us(150), other))));
  EXPECT_TRUE(only_done(s->handle(rx(us(150), sat.beacon(), false))));  // LoRa CRC failed
  EXPECT_TRUE(s->sessions().empty());

  const uint32_t session = start(200, 1, 0xFFFFFFFFu);
  EXPECT_EQ(session, 1u);
  ASSERT_EQ(s->sessions().size(), 1u);
  EXPECT_EQ(s->sessions()[0].session, session);
  EXPECT_FALSE(s->target_last().has_value());
  EXPECT_TRUE(only_done(s->handle({{"type", "sent"}, {"t_us", us(200)}, {"id", 1}})));
  EXPECT_TRUE(only_done(s->handle({{"type", "tick"}, {"t_us", us(201)}})));

  // The reply: executed, newest record 40: the target.
  EXPECT_TRUE(
      only_done(s->handle(rx(us(201), sat.reply(session, comms::AckResult::executed, 40)))));
  EXPECT_EQ(s->target_last(), 40u);
  EXPECT_TRUE(s->sessions()[0].accepted);
  EXPECT_FALSE(s->complete());
}

TEST_F(GroundDownlinkSession, ExplicitRangeIsAskedForAndKeptAsTarget) {
  DownlinkToolConfig c = config();
  c.seq_first = 10;
  c.seq_last = 20;
  c.types = parse_record_types("power_sample");
  make(std::move(c));
  const comms::Verdict v = sat.command(s->handle(rx(us(200), sat.beacon())));
  ASSERT_TRUE(v.accepted);
  const comms::DownlinkRequest q = comms::decode_downlink_request(v.frame.args);
  EXPECT_EQ(q.types, fl::type_bit(fl::RecordType::power_sample));
  EXPECT_EQ(q.seq_first, 10u);
  EXPECT_EQ(q.seq_last, 20u);
  s->handle(rx(us(201), sat.reply(v.frame.sequence, comms::AckResult::executed, 99)));
  EXPECT_EQ(s->target_last(), 20u);  // the operator's, not the satellite's newest
}

TEST_F(GroundDownlinkSession, AcksCarryExactlyThePacketsReceivedWhole) {
  make();
  const uint32_t ses = start(200, 1, 0xFFFFFFFFu);
  s->handle(rx(us(201), sat.reply(ses, comms::AckResult::executed, 12)));

  // Burst 0 of three packets: packet 1 is lost; the last one calls for the ack.
  EXPECT_TRUE(only_done(s->handle(rx(us(202), sat.data(ses, 0, 0, 3, 1, 3, sat.recs(1, 3))))));
  comms::DownlinkAck a =
      sat.ack(s->handle(rx(us(203), sat.data(ses, 0, 2, 3, 7, 8, sat.recs(7, 8)))));
  EXPECT_EQ(a.satellite_id, kSat);
  EXPECT_EQ(a.session, ses);
  EXPECT_EQ(a.burst, 0u);
  EXPECT_EQ(a.bitmap, 0b101u);
  EXPECT_EQ(a.flags, 0u);
  // A poll for it: the same answer.
  a = sat.ack(s->handle(rx(us(204), sat.poll(ses, 0, 3))));
  EXPECT_EQ(a.burst, 0u);
  EXPECT_EQ(a.bitmap, 0b101u);

  // Burst 1: the lost packet again, one record's CRC broken: not acknowledged,
  // not archived; then the end of the range.
  std::vector<Bytes> broken = sat.recs(4, 6);
  broken[1].back() ^= 0x01;
  EXPECT_TRUE(only_done(s->handle(rx(us(205), sat.data(ses, 1, 0, 2, 4, 6, broken)))));
  a = sat.ack(s->handle(
      rx(us(206), sat.data(ses, 1, 1, 2, 9, 12, sat.recs(9, 12), comms::kDownlinkFlagEnd))));
  EXPECT_EQ(a.burst, 1u);
  EXPECT_EQ(a.bitmap, 0b10u);

  const DownlinkArchive& ar = s->archive();
  EXPECT_EQ(ar.records().size(), 9u);
  EXPECT_FALSE(ar.records().count(4));  // not even the good records of the bad packet
  EXPECT_FALSE(ar.records().count(5));
  EXPECT_EQ(ar.coverage().missing(1, 12), (Gaps{{4, 6}}));
  EXPECT_EQ(s->sessions()[0].packets, 4u);
  EXPECT_EQ(s->sessions()[0].bad_packets, 1u);
  EXPECT_EQ(s->sessions()[0].acks, 3u);
  EXPECT_EQ(s->sessions()[0].polls, 1u);
  EXPECT_EQ(s->sessions()[0].new_records, 9u);

  // A packet of another session, and a poll of it: ignored.
  EXPECT_TRUE(only_done(s->handle(rx(us(207), sat.data(ses + 1, 2, 0, 1, 4, 6, sat.recs(4, 6))))));
  EXPECT_TRUE(only_done(s->handle(rx(us(207), sat.poll(ses + 1, 2, 1)))));
  EXPECT_EQ(ar.records().size(), 9u);
  EXPECT_EQ(ar.coverage().missing(1, 12), (Gaps{{4, 6}}));
  // A data packet whose LoRa CRC failed: ignored.
  EXPECT_TRUE(
      only_done(s->handle(rx(us(208), sat.data(ses, 3, 0, 1, 4, 6, sat.recs(4, 6)), false))));
  EXPECT_FALSE(ar.records().count(4));
  // The records already went to disk with the acks.
  EXPECT_EQ(DownlinkArchive(dir.file("archive")).records().size(), 9u);
}

TEST_F(GroundDownlinkSession, ABeaconEndsTheSessionAndResumesAtTheFirstGap) {
  make();
  const uint32_t s1 = start(200, 1, 0xFFFFFFFFu);
  s->handle(rx(us(201), sat.reply(s1, comms::AckResult::executed, 10)));
  s->handle(rx(us(202), sat.data(s1, 0, 0, 2, 1, 3, sat.recs(1, 3))));
  sat.ack(s->handle(rx(us(203), sat.data(s1, 0, 1, 2, 7, 8, sat.recs(7, 8)))));  // 4..6 lost
  // The satellite timed out and beacons again: resume from 4, to the target.
  const uint32_t s2 = start(260, 4, 10);
  EXPECT_GT(s2, s1);
  const auto ends = json_lines(log.str());
  EXPECT_TRUE(std::any_of(ends.begin(), ends.end(), [&](const Json& j) {
    return j["type"] == "session_end" && j["session"] == s1;
  })) << log.str();
  // Data of the old session is now stale.
  EXPECT_TRUE(only_done(s->handle(rx(us(261), sat.data(s1, 1, 0, 1, 4, 6, sat.recs(4, 6))))));
  EXPECT_FALSE(s->archive().records().count(4));
  // The reply was lost; the data says the session started.
  const auto a = sat.ack(s->handle(
      rx(us(262), sat.data(s2, 0, 0, 1, 4, 10, sat.recs(4, 10), comms::kDownlinkFlagEnd))));
  EXPECT_EQ(a.session, s2);
  EXPECT_EQ(a.bitmap, 1u);
  EXPECT_TRUE(s->sessions().back().accepted);
  EXPECT_TRUE(s->complete());
  // Complete: the next beacon starts nothing.
  EXPECT_TRUE(only_done(s->handle(rx(us(320), sat.beacon()))));
  EXPECT_EQ(s->sessions().size(), 2u);
  EXPECT_EQ(s->archive().records().at(7), gps(7));  // resent duplicates kept once
  EXPECT_EQ(s->archive().conflicts(), 0u);
}

TEST_F(GroundDownlinkSession, EndWritesCompleteSummary) {
  make();
  const uint32_t ses = start(200, 1, 0xFFFFFFFFu);
  s->handle(rx(us(201), sat.reply(ses, comms::AckResult::executed, 5)));
  sat.ack(s->handle(
      rx(us(202), sat.data(ses, 0, 0, 1, 1, 5, sat.recs(1, 5), comms::kDownlinkFlagEnd))));
  EXPECT_TRUE(s->handle({{"type", "end"}, {"t_us", us(400)}}).empty());
  EXPECT_TRUE(s->finished());
  EXPECT_TRUE(s->complete());
  EXPECT_EQ(s->action_errors(), 0);
  EXPECT_NE(s->summary().find("COMPLETE seq 1..5: 5 records"), std::string::npos) << s->summary();
  const Json j = Json::parse(read_file(dir.file("archive/summary.json")));
  EXPECT_EQ(j["complete"], true);
  EXPECT_EQ(j["seq_first"], 1);
  EXPECT_EQ(j["seq_last"], 5);
  EXPECT_EQ(j["missing"], Json::array());
  EXPECT_EQ(j["records"], 5);
  EXPECT_EQ(j["records_by_type"]["gps_fix"], 5);
  EXPECT_TRUE(std::filesystem::exists(dir.file("archive/gps_fix.csv")));
  EXPECT_EQ(lines(read_file(dir.file("archive/gps_fix.csv"))).size(), 6u);
}

TEST_F(GroundDownlinkSession, EndWritesPartialSummaryWithTheMissingRanges) {
  make();
  const uint32_t ses = start(200, 1, 0xFFFFFFFFu);
  s->handle(rx(us(201), sat.reply(ses, comms::AckResult::executed, 20)));
  s->handle(rx(us(202), sat.data(ses, 0, 0, 3, 1, 3, sat.recs(1, 3))));
  s->handle(rx(us(203), sat.data(ses, 0, 1, 3, 7, 9, sat.recs(7, 9))));
  sat.ack(s->handle(rx(us(204), sat.data(ses, 0, 2, 3, 10, 15, sat.recs(10, 15)))));
  s->handle({{"type", "end"}, {"t_us", us(400)}});
  EXPECT_TRUE(s->finished());
  EXPECT_FALSE(s->complete());
  const std::string sum = s->summary();
  EXPECT_NE(sum.find("PARTIAL seq 1..20"), std::string::npos) << sum;
  EXPECT_NE(sum.find("missing seq 4-6, 16-20"), std::string::npos) << sum;
  const Json j = Json::parse(read_file(dir.file("archive/summary.json")));
  EXPECT_EQ(j["complete"], false);
  EXPECT_EQ(j["missing"], Json::parse("[[4,6],[16,20]]"));
  EXPECT_EQ(j["records"], 12);

  // A restarted tool resumes from the archive: asks for 4 on.
  std::ostringstream log2, err2;
  DownlinkSession again(config(), log2, err2);
  EXPECT_EQ(again.archive().records().size(), 12u);
  const comms::Verdict v = sat.command(again.handle(rx(us(5000), sat.beacon())));
  ASSERT_TRUE(v.accepted);
  EXPECT_EQ(comms::decode_downlink_request(v.frame.args).seq_first, 4u);
}

TEST_F(GroundDownlinkSession, RefusedReplyGoesBackToWaiting) {
  make();
  const uint32_t s1 = start(200, 1, 0xFFFFFFFFu);
  EXPECT_TRUE(only_done(s->handle(rx(us(201), sat.reply(s1, comms::AckResult::refused, {})))));
  EXPECT_TRUE(s->sessions()[0].refused);
  EXPECT_FALSE(s->sessions()[0].accepted);
  EXPECT_FALSE(s->target_last().has_value());
  EXPECT_NE(err.str().find("refused downlink_start"), std::string::npos) << err.str();
  // Waiting: data under that session is not taken, and nothing is acknowledged.
  EXPECT_TRUE(only_done(s->handle(rx(us(202), sat.data(s1, 0, 0, 1, 1, 3, sat.recs(1, 3))))));
  EXPECT_TRUE(s->archive().records().empty());
  // The next beacon tries again.
  const uint32_t s2 = start(260, 1, 0xFFFFFFFFu);
  EXPECT_EQ(s2, s1 + 1);
  s->handle({{"type", "end"}, {"t_us", us(400)}});
  EXPECT_NE(s->summary().find("no session was accepted"), std::string::npos) << s->summary();
}

TEST_F(GroundDownlinkSession, MaxSessionsBoundsTheStarts) {
  DownlinkToolConfig c = config();
  c.max_sessions = 2;
  make(std::move(c));
  start(200, 1, 0xFFFFFFFFu);
  start(300, 1, 0xFFFFFFFFu);
  EXPECT_TRUE(only_done(s->handle(rx(us(400), sat.beacon()))));
  EXPECT_EQ(s->sessions().size(), 2u);
}

TEST_F(GroundDownlinkSession, BadRecordsConflictsAndALostReply) {
  make();
  const uint32_t ses = start(200, 1, 0xFFFFFFFFu);
  // The reply is lost; a poll says the session started: acknowledged (nothing yet).
  comms::DownlinkAck a = sat.ack(s->handle(rx(us(201), sat.poll(ses, 0, 2))));
  EXPECT_EQ(a.session, ses);
  EXPECT_EQ(a.bitmap, 0u);
  EXPECT_TRUE(s->sessions()[0].accepted);

  // A record outside the packet's coverage makes the packet bad.
  EXPECT_TRUE(only_done(s->handle(rx(us(202), sat.data(ses, 1, 0, 2, 1, 2, sat.recs(1, 3))))));
  // Trailing bytes that are not a record: bad too.
  Bytes tail = sat.data(ses, 1, 1, 2, 1, 3, sat.recs(1, 3));
  tail.insert(tail.end(), {0xA1, 0x00});
  a = sat.ack(s->handle(rx(us(203), tail)));
  EXPECT_EQ(a.bitmap, 0u);
  EXPECT_TRUE(s->archive().records().empty());
  EXPECT_EQ(s->sessions()[0].bad_packets, 2u);

  // Records 1..3 whole; then a packet with another record under sequence 3:
  // refused, counted, not acknowledged, what we had kept.
  a = sat.ack(s->handle(rx(us(204), sat.data(ses, 2, 0, 1, 1, 3, sat.recs(1, 3)))));
  EXPECT_EQ(a.bitmap, 1u);
  a = sat.ack(s->handle(rx(us(205), sat.data(ses, 3, 0, 1, 3, 4, {record(1, 3, 1, {}), gps(4)}))));
  EXPECT_EQ(a.bitmap, 0u);
  EXPECT_EQ(s->archive().conflicts(), 1u);
  EXPECT_EQ(s->archive().records().at(3), gps(3));
  // The packet's other, CRC-good record is kept (unlike a packet with a bad
  // CRC, nothing of which is taken), but not its coverage.
  EXPECT_EQ(s->archive().records().at(4), gps(4));
  EXPECT_EQ(s->archive().coverage().missing(1, 4), (Gaps{{4, 4}}));

  // The station refusing a frame: no answer, an action error.
  EXPECT_TRUE(s->handle({{"type", "refused"}, {"id", 2}, {"reason", "queue_full"}}).empty());
  EXPECT_EQ(s->action_errors(), 1);
  EXPECT_NE(err.str().find("queue_full"), std::string::npos) << err.str();
  s->handle({{"type", "end"}, {"t_us", us(400)}});
  // The reply was never heard and no end of range came: the target is unknown,
  // which the summary says instead of "nothing received".
  EXPECT_FALSE(s->target_last().has_value());
  EXPECT_FALSE(s->complete());
  const std::string sum = s->summary();
  EXPECT_NE(sum.find("PARTIAL seq 1..?: 4 records"), std::string::npos) << sum;
  EXPECT_NE(sum.find("last sequence is unknown"), std::string::npos) << sum;
  EXPECT_NE(sum.find("1 conflicting records refused"), std::string::npos) << sum;
}

TEST_F(GroundDownlinkSession, WithoutTheReplyTheEndOfRangeSetsTheTarget) {
  make();
  const uint32_t ses = start(200, 1, 0xFFFFFFFFu);
  s->handle(rx(us(202), sat.data(ses, 0, 0, 2, 1, 3, sat.recs(1, 3))));
  sat.ack(s->handle(
      rx(us(203), sat.data(ses, 0, 1, 2, 4, 6, sat.recs(4, 6), comms::kDownlinkFlagEnd))));
  EXPECT_EQ(s->target_last(), 6u);
  EXPECT_TRUE(s->complete());
  s->handle({{"type", "end"}, {"t_us", us(400)}});
  EXPECT_NE(s->summary().find("COMPLETE seq 1..6: 6 records"), std::string::npos) << s->summary();
  EXPECT_EQ(Json::parse(read_file(dir.file("archive/summary.json")))["seq_last"], 6);
}

// ------------------------------------------------------------------ the CLI

TEST(GroundDownlinkCli, MissingRequiredOptionsAndBadRangesAreUsageErrors) {
  TempDir d;
  const std::vector<std::string> all = {"--key",    test_key_path(), "--seq-file", d.file("seq"),
                                        "--sat",    "0x3a",          "--out",      d.file("out"),
                                        "--socket", d.file("sock")};
  for (const std::string missing : {"--key", "--sat", "--out"}) {
    std::vector<std::string> args = {"downlink"};
    for (size_t i = 0; i < all.size(); i += 2)
      if (all[i] != missing) args.insert(args.end(), {all[i], all[i + 1]});
    const auto r = run_tool(args);
    EXPECT_EQ(r.code, 2) << missing;
    EXPECT_NE(r.err.find(missing + " is required"), std::string::npos) << r.err;
  }
  std::vector<std::string> args = {"downlink"};
  args.insert(args.end(), all.begin(), all.end());
  args.insert(args.end(), {"--from-seq", "10", "--to-seq", "9"});
  auto r = run_tool(args);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--to-seq is below --from-seq"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d.file("out")));  // refused before anything is made
}

}  // namespace
