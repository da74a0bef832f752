// swarmsat-ground gps-replay: the checked-in capture (tests/ground/data/
// gps_capture.bin, written by make_gps_capture.py, whose docstring lists
// what each part must give) through the binary as an operator runs it, the
// comment stripping, the JSON of each record kind, and bad input.
#include <gtest/gtest.h>

#include <sstream>

#include "ground/gps_replay.hpp"
#include "support.hpp"
#include "tests/unit/support/gps_frames.hpp"

namespace {

using namespace swarmsat;
using namespace swarmsat::ground;
using swarmsat::ground::test::json_lines;
using swarmsat::ground::test::run_tool;
using swarmsat::ground::test::TempDir;
using swarmsat::ground::test::write_file;

std::string capture_path() { return std::string(SWARMSAT_SOURCE_DIR) + "/tests/ground/data/gps_capture.bin"; }

TEST(GroundGps, ReplaysTheCaptureFile) {
  const auto r = run_tool({"gps-replay", capture_path()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = json_lines(r.out);
  ASSERT_EQ(j.size(), 4u) << r.out;
  EXPECT_EQ(j[0]["source"], "nmea");
  EXPECT_EQ(j[0]["utc"], "2024-03-23T12:35:19.000Z");
  EXPECT_EQ(j[0]["fix_mode"], "3d");
  EXPECT_EQ(j[0]["satellites"], 8);
  EXPECT_DOUBLE_EQ(j[0]["lat_deg"].get<double>(), 48.1173);
  EXPECT_DOUBLE_EQ(j[0]["alt_msl_m"].get<double>(), 545.4);
  EXPECT_DOUBLE_EQ(j[0]["pdop"].get<double>(), 2.5);
  EXPECT_FALSE(j[0].contains("ecef_m"));

  EXPECT_EQ(j[1]["source"], "binary");
  EXPECT_EQ(j[1]["gps_week"], 2300);
  EXPECT_DOUBLE_EQ(j[1]["tow_s"].get<double>(), 345678.0);
  ASSERT_EQ(j[1]["ecef_m"].size(), 3u);
  double r2 = 0;
  for (const auto& c : j[1]["ecef_m"]) r2 += c.get<double>() * c.get<double>();
  EXPECT_NEAR(std::sqrt(r2), 6370e3 + 520e3, 10e3);
  EXPECT_DOUBLE_EQ(j[1]["ecef_vel_mps"][2].get<double>(), 7123.45);
  for (const char* d : {"gdop", "pdop", "hdop", "vdop", "tdop"}) EXPECT_TRUE(j[1].contains(d)) << d;

  // The epoch whose position was lost: time only.
  EXPECT_EQ(j[2]["time_valid"], true);
  EXPECT_EQ(j[2]["fix_valid"], false);
  EXPECT_EQ(j[2]["fix_mode"], "none");
  EXPECT_FALSE(j[2].contains("lat_deg"));
  EXPECT_DOUBLE_EQ(j[3]["tow_s"].get<double>(), 345679.0);

  // Offsets are in the file, in order, and within it.
  const auto size = swarmsat::ground::test::read_file(capture_path()).size();
  for (size_t i = 1; i < j.size(); ++i) EXPECT_GT(j[i]["end_offset"], j[i - 1]["end_offset"]);
  EXPECT_EQ(j[3]["end_offset"], size);

  // The summary names every rejection: the bad checksum, the cut frame,
  // the absurd one.
  for (const char* s : {"4 records (3 with a position, 1 time only)", "1 ACK", "rejected 3",
                        "nmea_checksum=1", "bin_checksum=1", "bin_range=1", "truncated=0"})
    EXPECT_NE(r.err.find(s), std::string::npos) << s << "\n" << r.err;
}

TEST(GroundGps, StdinAndCommentLines) {
  const std::string epoch = swarmsat::test::nmea_epoch();
  auto r = run_tool({"gps-replay", "-"}, "# one comment\n#another\n" + epoch);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(json_lines(r.out).size(), 1u);
  EXPECT_NE(r.err.find("stdin"), std::string::npos);
  EXPECT_NE(r.err.find("0 outside frames"), std::string::npos) << r.err;

  // Only the comments at the top are skipped.
  const Bytes in = swarmsat::test::bytes("#a\n#b\n$GP#x\n#c\n");
  EXPECT_EQ(strip_capture_comments(in), swarmsat::test::bytes("$GP#x\n#c\n"));
  EXPECT_EQ(strip_capture_comments(swarmsat::test::bytes("#only")), Bytes{});
  EXPECT_EQ(strip_capture_comments(Bytes{}), Bytes{});

  // Nothing in the file: no records, still exit 0.
  TempDir d;
  write_file(d.file("empty"), "");
  r = run_tool({"gps-replay", d.file("empty")});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("0 records"), std::string::npos);
}

TEST(GroundGps, BadInputExitsTwo) {
  auto r = run_tool({"gps-replay", "/nonexistent/capture.bin"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cannot read"), std::string::npos) << r.err;
  TempDir d;
  r = run_tool({"gps-replay", d.path()});  // a directory
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(run_tool({"gps-replay"}).code, 2);
  EXPECT_EQ(run_tool({"gps-replay", "a", "b"}).code, 2);
  EXPECT_EQ(run_tool({"gps-replay", "--frob", capture_path()}).code, 2);
  const auto help = run_tool({"--help"});
  EXPECT_NE(help.out.find("gps-replay FILE"), std::string::npos);
}

TEST(GroundGps, JsonOfATimeOnlyBinaryRecordAndALeapSecond) {
  drivers::GpsFix f;
  f.time_valid = true;
  f.has_gps_time = true;
  f.gps_week = 2400;
  f.tow_cs = 12345;
  Json j = gps_fix_json(f, 7);
  EXPECT_EQ(j["source"], "binary");
  EXPECT_DOUBLE_EQ(j["tow_s"].get<double>(), 123.45);
  EXPECT_FALSE(j.contains("ecef_m"));
  EXPECT_FALSE(j.contains("pdop"));
  EXPECT_EQ(j["end_offset"], 7);
  f = drivers::GpsFix{};
  f.source = drivers::GpsSource::nmea;
  f.has_utc_time = true;
  f.utc_ms_of_day = 86400500;
  j = gps_fix_json(f, 0);
  EXPECT_EQ(j["utc_time"], "23:59:60.500");
}

}  // namespace
