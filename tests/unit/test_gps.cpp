// The GPS driver (firmware/drivers/gps): SkyTraq command encoders against the
// examples of hardware-facts §4.1, the stream parser on every message type
// fed whole, one byte at a time, split at every boundary and in random
// chunks, interleaved with garbage and with each other; bad checksums,
// truncation and checksum-valid absurd values that must never commit a fix;
// time-only records; the driver's bounded ACK/NACK wait and power control.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "firmware/drivers/gps/gps_driver.hpp"
#include "firmware/drivers/gps/gps_parser.hpp"
#include "firmware/drivers/gps/skytraq.hpp"
#include "support/fake_hal.hpp"
#include "support/gps_frames.hpp"

namespace {

using namespace swarmsat::drivers;
using namespace swarmsat::test;
using hal::Status;

struct Recorder final : GpsListener {
  std::vector<GpsFix> fixes;
  std::vector<std::pair<uint8_t, bool>> replies;
  void on_fix(const GpsFix& f) override { fixes.push_back(f); }
  void on_reply(uint8_t id, bool ack) override { replies.emplace_back(id, ack); }
};

struct ParserRun {
  Recorder rec;
  GpsParser parser{&rec};
  GpsCounters c() const { return parser.counters(); }
  uint32_t rejected(GpsReject r) const { return parser.counters().rejected[static_cast<size_t>(r)]; }
};

void feed(GpsParser& p, const GpsBytes& b) { p.feed(b.data(), b.size()); }

// Everything a fix says, for comparing two runs.
std::string describe(const GpsFix& f) {
  char b[400];
  std::snprintf(b, sizeof(b),
                "src%d t%d f%d m%d sv%d w%u tow%u d%u-%u-%u ms%u e%d,%d,%d v%d,%d,%d ll%d,%d a%d,%d "
                "dop%u,%u,%u,%u,%u sp%u c%u",
                int(f.source), f.time_valid, f.fix_valid, int(f.mode), f.satellites, f.gps_week, f.tow_cs,
                f.utc_year, f.utc_month, f.utc_day, f.utc_ms_of_day, f.ecef_cm[0], f.ecef_cm[1], f.ecef_cm[2],
                f.ecef_vel_cm_s[0], f.ecef_vel_cm_s[1], f.ecef_vel_cm_s[2], f.lat_e7, f.lon_e7,
                f.alt_ellipsoid_cm, f.alt_msl_cm, f.gdop, f.pdop, f.hdop, f.vdop, f.tdop, f.speed_cm_s,
                f.course_cdeg);
  return b;
}

std::vector<std::string> run_chunks(const GpsBytes& s, const std::vector<size_t>& cuts) {
  ParserRun r;
  size_t at = 0;
  for (size_t cut : cuts) {
    r.parser.feed(s.data() + at, cut - at);
    at = cut;
  }
  r.parser.feed(s.data() + at, s.size() - at);
  r.parser.finish();
  std::vector<std::string> out;
  for (const auto& f : r.rec.fixes) out.push_back(describe(f));
  return out;
}

GpsBytes ack(uint8_t id) { return skytraq_frame({0x83, id}); }
GpsBytes nack(uint8_t id) { return skytraq_frame({0x84, id}); }

// --- encoders ------------------------------------------------------------------

TEST(GpsSkytraq, CommandFramesMatchTheReferenceExamples) {
  uint8_t cmd[skytraq::kMaxCommand], out[32];
  size_t n = skytraq::encode_frame(cmd, skytraq::query_version(cmd), out, sizeof(out));
  EXPECT_EQ(GpsBytes(out, out + n), (GpsBytes{0xA0, 0xA1, 0x00, 0x02, 0x02, 0x01, 0x03, 0x0D, 0x0A}));
  n = skytraq::encode_frame(cmd, skytraq::configure_update_rate(1, skytraq::Attribute::ram, cmd), out,
                            sizeof(out));
  EXPECT_EQ(GpsBytes(out, out + n), (GpsBytes{0xA0, 0xA1, 0x00, 0x03, 0x0E, 0x01, 0x00, 0x0F, 0x0D, 0x0A}));
  n = skytraq::encode_frame(
      cmd,
      skytraq::configure_message_type(skytraq::MessageType::binary, skytraq::Attribute::ram_and_flash, cmd),
      out, sizeof(out));
  EXPECT_EQ(GpsBytes(out, out + n), (GpsBytes{0xA0, 0xA1, 0x00, 0x03, 0x09, 0x02, 0x01, 0x0A, 0x0D, 0x0A}));
  n = skytraq::configure_nmea({}, skytraq::Attribute::ram, cmd);
  EXPECT_EQ(GpsBytes(cmd, cmd + n), (GpsBytes{0x08, 1, 1, 1, 0, 1, 0, 0, 0}));
  n = skytraq::configure_power_mode(skytraq::PowerMode::power_save, skytraq::Attribute::ram, cmd);
  EXPECT_EQ(GpsBytes(cmd, cmd + n), (GpsBytes{0x0C, 1, 0}));
  // Rates the receiver does not accept, and buffers that are too small.
  for (uint8_t hz : {0, 3, 6, 7, 9, 11, 19, 21, 255})
    EXPECT_EQ(skytraq::configure_update_rate(hz, skytraq::Attribute::ram, cmd), 0u) << int(hz);
  EXPECT_EQ(skytraq::encode_frame(cmd, 3, out, 9), 0u);
  EXPECT_EQ(skytraq::encode_frame(cmd, 0, out, sizeof(out)), 0u);
}

// --- binary ----------------------------------------------------------------------

TEST(GpsParser, NavDataIsDecodedFieldByField) {
  ParserRun r;
  NavFields n;
  feed(r.parser, nav_frame(n));
  ASSERT_EQ(r.rec.fixes.size(), 1u);
  const GpsFix& f = r.rec.fixes[0];
  EXPECT_EQ(f.source, GpsSource::binary);
  EXPECT_TRUE(f.time_valid);
  EXPECT_TRUE(f.fix_valid);
  EXPECT_EQ(f.mode, GpsFixMode::fix_3d);
  EXPECT_EQ(f.satellites, 9);
  EXPECT_EQ(f.gps_week, 2300);
  EXPECT_EQ(f.tow_cs, 34567800u);
  EXPECT_EQ(f.lat_e7, n.lat_e7());
  EXPECT_EQ(f.lon_e7, n.lon_e7());
  EXPECT_EQ(f.alt_ellipsoid_cm, n.alt_cm());
  EXPECT_EQ(f.alt_msl_cm, n.msl_cm());
  int32_t e[3];
  n.ecef(e);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f.ecef_cm[i], e[i]);
    EXPECT_EQ(f.ecef_vel_cm_s[i], n.vel_cm_s[i]);
  }
  EXPECT_EQ(f.gdop, 180);
  EXPECT_EQ(f.pdop, 150);
  EXPECT_EQ(f.hdop, 90);
  EXPECT_EQ(f.vdop, 120);
  EXPECT_EQ(f.tdop, 80);
  EXPECT_TRUE(f.has_ecef && f.has_geodetic && f.has_alt_ellipsoid && f.has_alt_msl);
  EXPECT_EQ(r.c().binary_frames, 1u);
  EXPECT_EQ(r.c().garbage_bytes, 0u);
  EXPECT_EQ(r.c().total_rejected(), 0u);
  EXPECT_EQ(r.parser.last_fix().tow_cs, 34567800u);
  // A bench receiver on the ground (|ECEF| ~ 6371 km) is in range as well.
  NavFields ground;
  ground.alt_m = 30;
  feed(r.parser, nav_frame(ground));
  EXPECT_EQ(r.rec.fixes.size(), 2u);
}

TEST(GpsParser, AckAndNackNameTheCommand) {
  ParserRun r;
  feed(r.parser, cat({ack(0x09), nack(0x0E), skytraq_frame({0x83, 0x64, 0x02})}));
  ASSERT_EQ(r.rec.replies.size(), 3u);
  EXPECT_EQ(r.rec.replies[0], std::make_pair(uint8_t{0x09}, true));
  EXPECT_EQ(r.rec.replies[1], std::make_pair(uint8_t{0x0E}, false));
  EXPECT_EQ(r.rec.replies[2], std::make_pair(uint8_t{0x64}, true));  // extended ID with sub-ID
  EXPECT_EQ(r.c().acks, 2u);
  EXPECT_EQ(r.c().nacks, 1u);
  EXPECT_TRUE(r.rec.fixes.empty());
  // An ACK with no body, or a long one, is malformed.
  feed(r.parser, cat({skytraq_frame({0x83}), skytraq_frame({0x84, 1, 2, 3})}));
  EXPECT_EQ(r.rec.replies.size(), 3u);
  EXPECT_EQ(r.rejected(GpsReject::bin_field_length), 2u);
  // Other messages (the version reply) are counted and ignored.
  feed(r.parser, skytraq_frame({0x80, 1, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3}));
  EXPECT_EQ(r.c().ignored, 1u);
}

// --- NMEA ------------------------------------------------------------------------

TEST(GpsParser, NmeaEpochCombinesGgaGsaAndRmc) {
  ParserRun r;
  feed(r.parser, bytes(nmea_epoch()));
  ASSERT_EQ(r.rec.fixes.size(), 1u);  // committed at RMC, without waiting for the next epoch
  const GpsFix& f = r.rec.fixes[0];
  EXPECT_EQ(f.source, GpsSource::nmea);
  EXPECT_TRUE(f.time_valid);
  EXPECT_TRUE(f.fix_valid);
  EXPECT_EQ(f.mode, GpsFixMode::fix_3d);
  EXPECT_EQ(f.satellites, 8);
  EXPECT_EQ(f.utc_year, 2024);
  EXPECT_EQ(f.utc_month, 3);
  EXPECT_EQ(f.utc_day, 23);
  EXPECT_EQ(f.utc_ms_of_day, (12u * 3600 + 35 * 60 + 19) * 1000);
  EXPECT_EQ(f.lat_e7, 481173000);
  EXPECT_EQ(f.lon_e7, 115166667);
  EXPECT_EQ(f.alt_msl_cm, 54540);
  EXPECT_EQ(f.alt_ellipsoid_cm, 54540 + 4690);
  EXPECT_EQ(f.pdop, 250);
  EXPECT_EQ(f.hdop, 130);  // GSA's, which has two decimals
  EXPECT_EQ(f.vdop, 210);
  EXPECT_TRUE(f.has_ground_track);
  EXPECT_EQ(f.speed_cm_s, 1152u);  // 22.4 kn
  EXPECT_EQ(f.course_cdeg, 8440u);
  EXPECT_FALSE(f.has_ecef);
  EXPECT_EQ(r.c().sentences, 4u);
  EXPECT_EQ(r.c().ignored, 1u);  // GSV
  EXPECT_EQ(r.c().total_rejected(), 0u);
}

TEST(GpsParser, NmeaTalkersLowercaseHexAndBareLineFeeds) {
  ParserRun r;
  std::string gga = nmea("GNGGA,000001.00,0000.0000,S,00000.0000,W,2,12,1.0,-10.0,M,,M,,");
  std::string rmc = nmea("GNRMC,000001.00,A,0000.0000,S,00000.0000,W,0.0,,010100,,,D");
  for (auto& c : rmc)
    if (c >= 'A' && c <= 'F' && &c > &rmc[rmc.size() - 5]) c = static_cast<char>(c - 'A' + 'a');
  gga.erase(gga.size() - 2, 1);  // "\r\n" -> "\n"
  feed(r.parser, bytes(gga + rmc));
  ASSERT_EQ(r.rec.fixes.size(), 1u) << r.c().total_rejected();
  EXPECT_EQ(r.rec.fixes[0].mode, GpsFixMode::fix_3d_dgps);
  EXPECT_EQ(r.rec.fixes[0].alt_msl_cm, -1000);
  EXPECT_FALSE(r.rec.fixes[0].has_alt_ellipsoid);
  EXPECT_EQ(r.rec.fixes[0].utc_year, 2000);
}

TEST(GpsParser, EpochWithoutRmcIsCommittedWhenTheNextOneStarts) {
  ParserRun r;
  feed(r.parser, bytes(nmea(kGga) + nmea(kGsa)));
  EXPECT_TRUE(r.rec.fixes.empty());
  feed(r.parser, bytes(nmea("GPGGA,123520.000,4807.0381,N,01131.0000,E,1,08,0.9,545.5,M,46.9,M,,0000")));
  ASSERT_EQ(r.rec.fixes.size(), 1u);
  EXPECT_TRUE(r.rec.fixes[0].fix_valid);
  EXPECT_FALSE(r.rec.fixes[0].time_valid);  // no date without RMC
  EXPECT_EQ(r.rec.fixes[0].pdop, 250);
  r.parser.finish();  // the second epoch (no GSA) at the end of the stream
  ASSERT_EQ(r.rec.fixes.size(), 2u);
  EXPECT_EQ(r.rec.fixes[1].utc_ms_of_day, (12u * 3600 + 35 * 60 + 20) * 1000);
  EXPECT_EQ(r.rec.fixes[1].pdop, 0);
}

// --- time without a fix ------------------------------------------------------------

TEST(GpsParser, TimeOnlyRecordsKeepTimeValidApartFromFixValid) {
  ParserRun r;
  NavFields n;
  n.mode = 0;
  n.svs = 2;
  n.ecef_override = true;  // zeros, as before a first fix
  n.lat_deg = n.lon_deg = n.alt_m = 0;
  n.msl_minus_ellipsoid_m = 0;
  for (auto& d : n.dop) d = 0;
  for (auto& v : n.vel_cm_s) v = 0;
  feed(r.parser, nav_frame(n));
  ASSERT_EQ(r.rec.fixes.size(), 1u);
  EXPECT_TRUE(r.rec.fixes[0].time_valid);
  EXPECT_FALSE(r.rec.fixes[0].fix_valid);
  EXPECT_FALSE(r.rec.fixes[0].has_ecef);
  EXPECT_EQ(r.rec.fixes[0].gps_week, 2300);
  // Without a valid week either, nothing is committed.
  n.week = 0;
  feed(r.parser, nav_frame(n));
  EXPECT_EQ(r.rec.fixes.size(), 1u);
  EXPECT_EQ(r.c().empty_epochs, 1u);
  EXPECT_EQ(r.c().total_rejected(), 0u);

  // NMEA: RMC void with a date, GGA quality 0: the receiver knows the time only.
  feed(r.parser, bytes(nmea("GPGGA,235947.000,0000.0000,N,00000.0000,E,0,00,0.0,0.0,M,0.0,M,,0000") +
                       nmea("GPGSA,A,1,,,,,,,,,,,,,0.0,0.0,0.0") +
                       nmea("GPRMC,235947.000,V,0000.0000,N,00000.0000,E,000.0,000.0,280224,,,N")));
  ASSERT_EQ(r.rec.fixes.size(), 2u) << r.c().total_rejected();
  EXPECT_TRUE(r.rec.fixes[1].time_valid);
  EXPECT_FALSE(r.rec.fixes[1].fix_valid);
  EXPECT_EQ(r.rec.fixes[1].mode, GpsFixMode::none);
  EXPECT_FALSE(r.rec.fixes[1].has_geodetic);
  EXPECT_EQ(r.rec.fixes[1].utc_day, 28);
  // Before the receiver has any time: empty fields, nothing committed.
  feed(r.parser, bytes(nmea("GPGGA,,,,,,0,00,,,M,,M,,") + nmea("GPRMC,,V,,,,,,,,,,N")));
  r.parser.finish();
  EXPECT_EQ(r.rec.fixes.size(), 2u);
  EXPECT_EQ(r.c().total_rejected(), 0u);
}

// --- splitting, interleaving, garbage ----------------------------------------------

GpsBytes mixed_stream() {
  NavFields n2;
  n2.tow_cs += 100;
  return cat({bytes(nmea(kGga) + nmea(kGsa)), nav_frame(), bytes(nmea(kGsv)), ack(0x09), bytes(nmea(kRmc)),
              nav_frame(n2),
              bytes(nmea("GPGGA,123520.000,4807.0381,N,01131.0000,E,1,08,0.9,545.5,M,46.9,M,,0000"))});
}

TEST(GpsParser, InterleavedStreamGivesTheSameFixesHoweverItIsSplit) {
  const GpsBytes s = mixed_stream();
  const auto whole = run_chunks(s, {});
  ASSERT_EQ(whole.size(), 4u);  // nav, nmea epoch, nav, the GGA-only epoch at finish
  for (size_t k = 1; k < s.size(); ++k) EXPECT_EQ(run_chunks(s, {k}), whole) << "split at " << k;
  std::vector<size_t> every;
  for (size_t k = 1; k < s.size(); ++k) every.push_back(k);
  EXPECT_EQ(run_chunks(s, every), whole);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<size_t> cuts;
    for (size_t at = 0;;) {
      at += 1 + rng() % 40;
      if (at >= s.size()) break;
      cuts.push_back(at);
    }
    EXPECT_EQ(run_chunks(s, cuts), whole) << "trial " << trial;
  }
}

TEST(GpsParser, GarbageBetweenFramesIsSkipped) {
  ParserRun r;
  const GpsBytes junk = {0x00, 0xFF, 0xA0, 0x12, '*', '\r', '\n', 0xA1, 'G', 'P', 0xA0, 0xA0};
  feed(r.parser, cat({junk, nav_frame(), junk, bytes(nmea_epoch()), junk, ack(0x0E), junk}));
  r.parser.finish();
  EXPECT_EQ(r.rec.fixes.size(), 2u);
  EXPECT_EQ(r.rec.replies.size(), 1u);
  EXPECT_GE(r.c().garbage_bytes, 4 * junk.size() - 8);
  // The trailing "A0 A0" is a lost sync, not a rejected frame.
  EXPECT_EQ(r.c().total_rejected(), 0u);
}

// --- what must never commit ---------------------------------------------------------

TEST(GpsParser, BadChecksumsCommitNothing) {
  ParserRun r;
  GpsBytes nav = nav_frame();
  nav[20] ^= 0x01;
  std::string rmc = nmea(kRmc);
  rmc[10] = rmc[10] == '1' ? '2' : '1';
  std::string gga = nmea(kGga);
  gga[gga.size() - 3] = gga[gga.size() - 3] == '0' ? '1' : '0';
  feed(r.parser, cat({nav, bytes(gga + nmea(kGsa) + rmc)}));
  r.parser.finish();
  EXPECT_TRUE(r.rec.fixes.empty());
  EXPECT_EQ(r.rejected(GpsReject::bin_checksum), 1u);
  EXPECT_EQ(r.rejected(GpsReject::nmea_checksum), 2u);
  // A good frame right after a bad one is found.
  feed(r.parser, cat({nav, nav_frame()}));
  EXPECT_EQ(r.rec.fixes.size(), 1u);
}

TEST(GpsParser, TruncatedFramesCommitNothingAndLoseNothingAfterThem) {
  ParserRun r;
  const GpsBytes nav = nav_frame();
  const std::string gga = nmea(kGga);
  // A binary frame cut after 30 bytes swallows the start of the epoch; the
  // bytes are scanned again, so the epoch still decodes.
  feed(r.parser, cat({GpsBytes(nav.begin(), nav.begin() + 30), bytes(nmea_epoch())}));
  EXPECT_EQ(r.rec.fixes.size(), 1u);
  EXPECT_EQ(r.rec.fixes[0].source, GpsSource::nmea);
  EXPECT_EQ(r.rejected(GpsReject::bin_checksum) + r.rejected(GpsReject::bin_trailer), 1u);
  // A sentence cut by the next one, and one cut by a binary frame.
  r.rec.fixes.clear();
  feed(r.parser, cat({bytes(gga.substr(0, 40)), nav_frame(), bytes(gga.substr(0, 25) + nmea(kRmc))}));
  EXPECT_EQ(r.rejected(GpsReject::nmea_framing), 2u);
  ASSERT_EQ(r.rec.fixes.size(), 1u);
  EXPECT_EQ(r.rec.fixes[0].source, GpsSource::binary);
  r.parser.finish();  // the RMC-only epoch of 12:35:19: its time only
  ASSERT_EQ(r.rec.fixes.size(), 2u);
  EXPECT_TRUE(r.rec.fixes[1].time_valid);
  EXPECT_FALSE(r.rec.fixes[1].fix_valid);
  // Every prefix of a frame, ended there, commits nothing.
  for (const GpsBytes& frame : {nav, bytes(nmea(kRmc)), ack(0x09)}) {
    for (size_t k = 0; k < frame.size(); ++k) {
      ParserRun t;
      t.parser.feed(frame.data(), k);
      t.parser.finish();
      EXPECT_TRUE(t.rec.fixes.empty()) << k;
      EXPECT_TRUE(t.rec.replies.empty()) << k;
    }
  }
  // A trailer that is not 0D 0A.
  GpsBytes bad_end = nav;
  bad_end.back() = 0x0B;
  ParserRun t;
  feed(t.parser, bad_end);
  EXPECT_TRUE(t.rec.fixes.empty());
  EXPECT_EQ(t.rejected(GpsReject::bin_trailer), 1u);
}

TEST(GpsParser, AbsurdButChecksumValidNavDataCommitsNothing) {
  std::vector<std::pair<const char*, NavFields>> cases;
  auto add = [&cases](const char* what, auto mutate) {
    NavFields n;
    mutate(n);
    cases.emplace_back(what, n);
  };
  add("mode 7", [](NavFields& n) { n.mode = 7; });
  add("3D fix from 3 SVs", [](NavFields& n) { n.svs = 3; });
  add("200 SVs", [](NavFields& n) { n.svs = 200; });
  add("week 0 with a fix", [](NavFields& n) { n.week = 0; });
  add("week 9000", [](NavFields& n) { n.week = 9000; });
  add("TOW = one week", [](NavFields& n) { n.tow_cs = 60480000; });
  add("latitude 91", [](NavFields& n) {
    n.ecef_override = true;
    n.ecef(n.ecef_cm);
    n.lat_deg = 91;
  });
  add("inside the Earth", [](NavFields& n) { n.alt_m = -700000; });
  add("beyond LEO", [](NavFields& n) { n.alt_m = 2500000; });
  add("ECEF at 1 AU", [](NavFields& n) {
    n.ecef_override = true;
    n.ecef_cm[0] = 2147483647;
  });
  add("ECEF zero with a 3D fix", [](NavFields& n) { n.ecef_override = true; });
  add("height disagrees with ECEF", [](NavFields& n) {
    n.ecef(n.ecef_cm);
    n.ecef_override = true;
    n.alt_m += 50000;
  });
  add("20 km/s", [](NavFields& n) { n.vel_cm_s[2] = 2000000; });
  add("12 km/s over three axes",
      [](NavFields& n) { n.vel_cm_s[0] = n.vel_cm_s[1] = n.vel_cm_s[2] = 700000; });
  add("PDOP 0", [](NavFields& n) { n.dop[1] = 0; });
  add("GDOP 655.35", [](NavFields& n) { n.dop[0] = 65535; });
  for (const auto& [what, n] : cases) {
    ParserRun r;
    feed(r.parser, nav_frame(n));
    EXPECT_TRUE(r.rec.fixes.empty()) << what;
    EXPECT_EQ(r.rejected(GpsReject::bin_range), 1u) << what;
  }
  // Wrong lengths: a short 0xA8, and a long one.
  GpsBytes p = nav_payload({});
  ParserRun r;
  feed(r.parser, skytraq_frame(GpsBytes(p.begin(), p.end() - 1)));
  p.push_back(0);
  feed(r.parser, skytraq_frame(p));
  EXPECT_TRUE(r.rec.fixes.empty());
  EXPECT_EQ(r.rejected(GpsReject::bin_field_length), 2u);
  // A length field beyond any message we take.
  feed(r.parser, GpsBytes{0xA0, 0xA1, 0x01, 0x00});
  feed(r.parser, GpsBytes{0xA0, 0xA1, 0x00, 0x00});
  EXPECT_EQ(r.rejected(GpsReject::bin_length), 2u);
}

TEST(GpsParser, AbsurdButChecksumValidNmeaCommitsNothing) {
  const std::vector<std::pair<const char*, std::string>> ggas = {
      {"latitude 95", "GPGGA,123519.000,9500.0000,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"61 minutes", "GPGGA,123519.000,4861.0000,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"longitude 181", "GPGGA,123519.000,4807.0380,N,18100.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"hour 25", "GPGGA,253519.000,4807.0380,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"fix from 0 satellites", "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,00,0.9,545.4,M,46.9,M,,0000"},
      {"HDOP 0 with a fix", "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08,0.0,545.4,M,46.9,M,,0000"},
      {"HDOP 150", "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08,150.0,545.4,M,46.9,M,,0000"},
      {"altitude 5000 km", "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08,0.9,5000000.0,M,46.9,M,,0000"},
      {"quality 9", "GPGGA,123519.000,4807.0380,N,01131.0000,E,9,08,0.9,545.4,M,46.9,M,,0000"},
      {"hemisphere Q", "GPGGA,123519.000,4807.0380,Q,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"3-digit latitude", "GPGGA,123519.000,807.0380,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"letters in a number", "GPGGA,123519.000,4807.0x80,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000"},
      {"feet", "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08,0.9,545.4,F,46.9,M,,0000"},
      {"too few fields", "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08"},
  };
  for (const auto& [what, gga] : ggas) {
    // The absurd GGA spoils its epoch: the valid GSA and RMC of the same
    // time do not commit a fix either.
    ParserRun r;
    feed(r.parser, bytes(nmea(gga) + nmea(kGsa) + nmea(kRmc)));
    r.parser.finish();
    EXPECT_TRUE(r.rec.fixes.empty()) << what;
    EXPECT_EQ(r.rejected(GpsReject::nmea_range) + r.rejected(GpsReject::nmea_syntax), 1u) << what;
  }
  const std::vector<std::pair<const char*, std::string>> rmcs = {
      {"31 February", "GPRMC,123519.000,A,4807.0380,N,01131.0000,E,022.4,084.4,310224,003.1,W,A"},
      {"29 February 2023", "GPRMC,123519.000,A,4807.0380,N,01131.0000,E,022.4,084.4,290223,003.1,W,A"},
      {"month 13", "GPRMC,123519.000,A,4807.0380,N,01131.0000,E,022.4,084.4,231324,003.1,W,A"},
      {"status X", "GPRMC,123519.000,X,4807.0380,N,01131.0000,E,022.4,084.4,230324,003.1,W,A"},
      {"mach 60", "GPRMC,123519.000,A,4807.0380,N,01131.0000,E,40000.0,084.4,230324,003.1,W,A"},
      {"course 400", "GPRMC,123519.000,A,4807.0380,N,01131.0000,E,022.4,400.0,230324,003.1,W,A"},
      {"second 61", "GPRMC,123561.000,A,4807.0380,N,01131.0000,E,022.4,084.4,230324,003.1,W,A"},
  };
  for (const auto& [what, rmc] : rmcs) {
    ParserRun r;
    feed(r.parser, bytes(nmea(kGga) + nmea(kGsa) + nmea(rmc)));
    r.parser.finish();
    EXPECT_TRUE(r.rec.fixes.empty()) << what;
  }
  // GSA: PDOP 0 with a 3D fix, fix type 4.
  for (const char* gsa :
       {"GPGSA,A,3,04,05,,09,12,,,24,,,,,0.0,1.3,2.1", "GPGSA,A,4,04,05,,09,12,,,24,,,,,2.5,1.3,2.1"}) {
    ParserRun r;
    feed(r.parser, bytes(nmea(kGga) + nmea(gsa) + nmea(kRmc)));
    r.parser.finish();
    EXPECT_TRUE(r.rec.fixes.empty()) << gsa;
  }
  // GGA and RMC of one epoch that disagree on the position.
  ParserRun r;
  feed(r.parser, bytes(nmea(kGga) + nmea(kGsa) +
                       nmea("GPRMC,123519.000,A,4807.5000,N,01131.0000,E,022.4,084.4,230324,003.1,W,A")));
  r.parser.finish();
  EXPECT_TRUE(r.rec.fixes.empty());
  EXPECT_EQ(r.rejected(GpsReject::nmea_inconsistent), 1u);
}

TEST(GpsParser, LengthsAreBounded) {
  ParserRun r;
  // A sentence that never ends, and a line of 500 printable characters.
  std::string endless = "$GPGGA," + std::string(500, '1');
  feed(r.parser, bytes(endless));
  EXPECT_GE(r.rejected(GpsReject::nmea_too_long), 1u);
  feed(r.parser, bytes(nmea_epoch()));
  EXPECT_EQ(r.rec.fixes.size(), 1u);
  // A long but well-formed unknown sentence within the bound is ignored.
  feed(r.parser, bytes(nmea("GPTXT," + std::string(90, 'a'))));
  EXPECT_EQ(r.c().ignored, 2u);  // GSV and TXT
  // Too many fields.
  feed(r.parser, bytes(nmea("GPGGA" + std::string(40, ','))));
  EXPECT_EQ(r.rejected(GpsReject::nmea_syntax), 1u);
}

TEST(GpsParser, RandomNoiseNeverCommitsAnOutOfRangeFix) {
  std::mt19937 rng(12345);
  const GpsBytes good = mixed_stream();
  for (int trial = 0; trial < 300; ++trial) {
    GpsBytes s = good;
    // Flip, drop and insert bytes.
    for (int k = 0; k < 1 + trial % 8; ++k) {
      const size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] ^= static_cast<uint8_t>(1u << (rng() % 8)); break;
        case 1: s.erase(s.begin() + static_cast<long>(at)); break;
        default: s.insert(s.begin() + static_cast<long>(at), static_cast<uint8_t>(rng())); break;
      }
    }
    ParserRun r;
    feed(r.parser, s);
    r.parser.finish();
    EXPECT_LE(r.rec.fixes.size(), 4u);
    for (const GpsFix& f : r.rec.fixes) {
      EXPECT_TRUE(f.time_valid || f.fix_valid);
      if (f.has_ecef) {
        double r2 = 0;
        for (int32_t c : f.ecef_cm) r2 += double(c) * c;
        EXPECT_GE(std::sqrt(r2), 6.0e8);
        EXPECT_LE(std::sqrt(r2), 8.0e8);
      }
      if (f.has_geodetic) {
        EXPECT_LE(std::abs(f.lat_e7), 900000000);
      }
    }
  }
}

// --- the driver --------------------------------------------------------------------

class FakePin final : public hal::GpioPin {
 public:
  hal::Status configure(hal::PinMode m, hal::Edge) override {
    mode = m;
    return hal::Status::ok;
  }
  void write(bool l) override {
    level = l;
    ++writes;
  }
  bool read() override { return level; }
  hal::Status wait_level(bool, uint32_t) override { return hal::Status::not_supported; }
  hal::EventMask edge_event() const override { return 0; }
  hal::PinMode mode = hal::PinMode::input;
  bool level = false;
  int writes = 0;
};

void rx(FakeUart& u, const GpsBytes& b) { u.rx.append(b.begin(), b.end()); }

TEST(GpsDriver, CommandIsAckedNackedOrTimesOut) {
  FakeUart uart;
  Recorder rec;
  GpsDriver gps(uart, nullptr, {}, &rec);
  EXPECT_TRUE(gps.powered());
  EXPECT_EQ(gps.power_on(0), Status::not_supported);
  ASSERT_EQ(gps.set_message_type(skytraq::MessageType::binary, skytraq::Attribute::ram, 1000), Status::ok);
  EXPECT_EQ(uart.text, std::string("\xA0\xA1\x00\x03\x09\x02\x00\x0B\x0D\x0A", 10));
  EXPECT_EQ(gps.command_state(), GpsCommandState::pending);
  EXPECT_EQ(gps.command_deadline_us(), 1001000u);
  // One command at a time.
  EXPECT_EQ(gps.set_update_rate(1, skytraq::Attribute::ram, 2000), Status::busy);
  // A reply to something else is stray; the right one ends the wait.
  rx(uart, cat({ack(0x0E), nav_frame(), ack(0x09)}));
  EXPECT_EQ(gps.poll(5000), 1u);
  EXPECT_EQ(gps.command_state(), GpsCommandState::acked);
  EXPECT_EQ(gps.counters().stray_replies, 1u);
  EXPECT_EQ(gps.counters().acks, 1u);
  EXPECT_EQ(rec.fixes.size(), 1u);
  EXPECT_EQ(rec.replies.size(), 2u);
  EXPECT_TRUE(gps.last_fix().fix_valid);

  ASSERT_EQ(gps.set_update_rate(20, skytraq::Attribute::ram, 10000), Status::ok);
  rx(uart, nack(0x0E));
  gps.poll(20000);
  EXPECT_EQ(gps.command_state(), GpsCommandState::nacked);

  ASSERT_EQ(gps.set_power_mode(skytraq::PowerMode::power_save, skytraq::Attribute::ram, 100000), Status::ok);
  gps.poll(100000 + 999999);
  EXPECT_EQ(gps.command_state(), GpsCommandState::pending);
  gps.poll(100000 + 1000000);  // the bound
  EXPECT_EQ(gps.command_state(), GpsCommandState::timed_out);
  EXPECT_EQ(gps.counters().ack_timeouts, 1u);
  rx(uart, ack(0x0C));  // too late: stray
  gps.poll(2000000);
  EXPECT_EQ(gps.command_state(), GpsCommandState::timed_out);
  EXPECT_EQ(gps.counters().stray_replies, 2u);

  // Bad arguments are refused before anything is written.
  const uint32_t writes = uart.writes;
  EXPECT_EQ(gps.set_update_rate(3, skytraq::Attribute::ram, 3000000), Status::invalid_argument);
  EXPECT_EQ(uart.writes, writes);
  uart.fail_writes = true;
  EXPECT_EQ(gps.set_update_rate(1, skytraq::Attribute::ram, 3000000), Status::overflow);
  EXPECT_EQ(gps.command_state(), GpsCommandState::timed_out);  // nothing new in flight
  EXPECT_EQ(gps.counters().write_errors, 1u);
}

TEST(GpsDriver, PowerPinWarmUpAndOff) {
  FakeUart uart;
  FakePin pin;
  GpsDriverConfig cfg;
  cfg.warmup_us = 2000000;
  GpsDriver gps(uart, &pin, cfg);
  EXPECT_FALSE(gps.powered());
  rx(uart, nav_frame());
  EXPECT_EQ(gps.poll(0), 0u);  // off: bytes are noise
  EXPECT_EQ(gps.counters().bytes_while_off, nav_frame().size());
  EXPECT_EQ(gps.set_update_rate(1, skytraq::Attribute::ram, 0), Status::busy);

  ASSERT_EQ(gps.power_on(1000), Status::ok);
  EXPECT_EQ(pin.mode, hal::PinMode::output);
  EXPECT_TRUE(pin.level);
  EXPECT_TRUE(gps.warming_up(1000));
  EXPECT_EQ(gps.set_update_rate(1, skytraq::Attribute::ram, 1000), Status::busy);
  EXPECT_FALSE(gps.warming_up(2001000));
  ASSERT_EQ(gps.set_update_rate(1, skytraq::Attribute::ram, 2001000), Status::ok);
  // Half a frame, then the power goes: counted as truncated, the command ends.
  const GpsBytes nav = nav_frame();
  rx(uart, GpsBytes(nav.begin(), nav.begin() + 20));
  gps.poll(2100000);
  ASSERT_EQ(gps.power_off(), Status::ok);
  EXPECT_FALSE(pin.level);
  EXPECT_EQ(gps.command_state(), GpsCommandState::timed_out);
  EXPECT_EQ(gps.parser_counters().rejected[static_cast<size_t>(GpsReject::truncated)], 1u);
  EXPECT_EQ(gps.counters().power_ons, 1u);
  EXPECT_EQ(gps.counters().power_offs, 1u);
  // The other half after power-on again is not glued to the first.
  ASSERT_EQ(gps.power_on(3000000), Status::ok);
  rx(uart, GpsBytes(nav.begin() + 20, nav.end()));
  EXPECT_EQ(gps.poll(3100000), 0u);
  rx(uart, nav);
  EXPECT_EQ(gps.poll(3200000), 1u);
}

TEST(GpsDriver, PollIsBounded) {
  FakeUart uart;
  GpsDriverConfig cfg;
  cfg.max_bytes_per_poll = 100;
  GpsDriver gps(uart, nullptr, cfg);
  GpsBytes many;
  for (int i = 0; i < 10; ++i) many = cat({many, nav_frame()});
  rx(uart, many);
  uint32_t fixes = 0;
  int polls = 0;
  while (!uart.rx.empty()) {
    fixes += gps.poll(0);
    ++polls;
    ASSERT_LT(polls, 20);
  }
  EXPECT_EQ(fixes, 10u);
  EXPECT_EQ(polls, static_cast<int>((many.size() + 99) / 100));
  EXPECT_GE(gps.counters().poll_limit_hits, 6u);
}

}  // namespace
