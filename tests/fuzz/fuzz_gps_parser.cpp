// Fuzz target: firmware/drivers/gps (GpsParser, and the SkyTraq framing it
// shares with the driver), the parser of the GPS receiver's UART stream.
//
// Input: [mode] [stream...]. mode bit 0: before feeding, rewrite every NMEA
// '*hh' and every binary checksum that fits in the input, so that mutated
// values get past the checksums to the range checks. Bits 1..7 seed the
// chunk sizes of a second run.
//
// Checked: no out-of-bounds access (ASan), no UB (UBSan); every committed
// record has time or fix validity and every field of it within the bounds
// of docs/formats/gps.md, checked here independently of the parser's own
// code; the same stream fed one byte at a time and in chunks commits the
// same records; counters add up.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "firmware/drivers/gps/gps_parser.hpp"
#include "firmware/drivers/gps/skytraq.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat::drivers;

namespace {

void check_fix(const GpsFix& f) {
  FUZZ_CHECK(f.time_valid || f.fix_valid);
  FUZZ_CHECK(static_cast<uint8_t>(f.mode) <= 3);
  FUZZ_CHECK(f.satellites <= 99);
  for (uint16_t d : {f.gdop, f.pdop, f.hdop, f.vdop, f.tdop}) FUZZ_CHECK(d <= 9999);
  if (f.time_valid && f.source == GpsSource::binary) {
    FUZZ_CHECK(f.has_gps_time);
    FUZZ_CHECK(f.gps_week >= 1700 && f.gps_week <= 4095);
    FUZZ_CHECK(f.tow_cs < 60480000u);
  }
  if (f.time_valid && f.source == GpsSource::nmea) {
    FUZZ_CHECK(f.has_utc_date && f.has_utc_time);
    FUZZ_CHECK(f.utc_year >= 2000 && f.utc_year <= 2099);
    FUZZ_CHECK(f.utc_month >= 1 && f.utc_month <= 12);
    FUZZ_CHECK(f.utc_day >= 1 && f.utc_day <= 31);
  }
  if (f.has_utc_time) FUZZ_CHECK(f.utc_ms_of_day < 86401000u);
  if (!f.fix_valid) {
    FUZZ_CHECK(f.mode == GpsFixMode::none);
    FUZZ_CHECK(!f.has_ecef && !f.has_geodetic && !f.has_alt_msl && !f.has_alt_ellipsoid);
    return;
  }
  FUZZ_CHECK(f.mode != GpsFixMode::none);
  FUZZ_CHECK(f.satellites >= 3);
  FUZZ_CHECK(f.has_geodetic);
  FUZZ_CHECK(f.lat_e7 >= -900000000 && f.lat_e7 <= 900000000);
  FUZZ_CHECK(f.lon_e7 >= -1800000000 && f.lon_e7 <= 1800000000);
  if (f.has_alt_msl) FUZZ_CHECK(f.alt_msl_cm >= -100000 && f.alt_msl_cm <= 170000000);
  if (f.has_alt_ellipsoid) FUZZ_CHECK(f.alt_ellipsoid_cm >= -100000 && f.alt_ellipsoid_cm <= 170000000);
  if (f.has_ground_track) {
    FUZZ_CHECK(f.speed_cm_s <= 1000000u);
    FUZZ_CHECK(f.course_cdeg < 36000u);
  }
  if (f.source == GpsSource::binary) {
    FUZZ_CHECK(f.has_ecef && f.time_valid && f.pdop > 0);
    double r2 = 0, v2 = 0;
    for (int i = 0; i < 3; ++i) {
      r2 += double(f.ecef_cm[i]) * f.ecef_cm[i];
      v2 += double(f.ecef_vel_cm_s[i]) * f.ecef_vel_cm_s[i];
    }
    const double r = std::sqrt(r2) / 100, v = std::sqrt(v2) / 100;
    FUZZ_CHECK(r >= 6.0e6 && r <= 8.0e6);
    FUZZ_CHECK(v <= 10000.0);
    FUZZ_CHECK(std::fabs(r - f.alt_ellipsoid_cm / 100.0 - 6367500.0) < 12000.0);
  } else {
    FUZZ_CHECK(!f.has_ecef && f.hdop > 0);
  }
}

struct Collect final : GpsListener {
  std::vector<GpsFix> fixes;
  std::vector<std::pair<uint8_t, bool>> replies;
  void on_fix(const GpsFix& f) override {
    check_fix(f);
    fixes.push_back(f);
  }
  void on_reply(uint8_t id, bool ack) override { replies.emplace_back(id, ack); }
};

// Rewrites the checksums of whatever looks like a frame.
void fix_checksums(std::vector<uint8_t>& s) {
  static const char kHex[] = "0123456789ABCDEF";
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '$') {
      uint8_t cs = 0;
      for (size_t j = i + 1; j < s.size() && j < i + GpsParser::kMaxSentence; ++j) {
        if (s[j] == '*') {
          if (j + 2 < s.size()) {
            s[j + 1] = static_cast<uint8_t>(kHex[cs >> 4]);
            s[j + 2] = static_cast<uint8_t>(kHex[cs & 15]);
          }
          break;
        }
        cs ^= s[j];
      }
    } else if (s[i] == 0xA0 && i + 4 < s.size() && s[i + 1] == 0xA1) {
      const size_t len = (size_t{s[i + 2]} << 8) | s[i + 3];
      if (len > 0 && i + 4 + len < s.size())
        s[i + 4 + len] = swarmsat::drivers::skytraq::checksum(&s[i + 4], len);
    }
  }
}

// Field by field (memcmp would compare padding).
bool same(const GpsFix& a, const GpsFix& b) {
  bool eq = a.source == b.source && a.time_valid == b.time_valid && a.fix_valid == b.fix_valid &&
            a.mode == b.mode && a.satellites == b.satellites && a.has_gps_time == b.has_gps_time &&
            a.gps_week == b.gps_week && a.tow_cs == b.tow_cs && a.has_utc_date == b.has_utc_date &&
            a.utc_year == b.utc_year && a.utc_month == b.utc_month && a.utc_day == b.utc_day &&
            a.has_utc_time == b.has_utc_time && a.utc_ms_of_day == b.utc_ms_of_day &&
            a.has_ecef == b.has_ecef && a.has_geodetic == b.has_geodetic && a.lat_e7 == b.lat_e7 &&
            a.lon_e7 == b.lon_e7 && a.has_alt_ellipsoid == b.has_alt_ellipsoid &&
            a.alt_ellipsoid_cm == b.alt_ellipsoid_cm && a.has_alt_msl == b.has_alt_msl &&
            a.alt_msl_cm == b.alt_msl_cm && a.has_ground_track == b.has_ground_track &&
            a.speed_cm_s == b.speed_cm_s && a.course_cdeg == b.course_cdeg && a.gdop == b.gdop &&
            a.pdop == b.pdop && a.hdop == b.hdop && a.vdop == b.vdop && a.tdop == b.tdop;
  for (int i = 0; i < 3; ++i)
    eq = eq && a.ecef_cm[i] == b.ecef_cm[i] && a.ecef_vel_cm_s[i] == b.ecef_vel_cm_s[i];
  return eq;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t mode = data[0];
  std::vector<uint8_t> s(data + 1, data + size);
  if (mode & 1) fix_checksums(s);

  Collect a;
  GpsParser pa(&a);
  for (uint8_t b : s) pa.feed(b);
  pa.finish();

  Collect b;
  GpsParser pb(&b);
  uint32_t rng = mode | 1u;
  for (size_t at = 0; at < s.size();) {
    rng = rng * 1103515245u + 12345u;
    const size_t n = std::min<size_t>(s.size() - at, 1 + (rng >> 16) % 97);
    pb.feed(s.data() + at, n);
    at += n;
  }
  pb.finish();

  FUZZ_CHECK(a.fixes.size() == b.fixes.size());
  for (size_t i = 0; i < a.fixes.size(); ++i) FUZZ_CHECK(same(a.fixes[i], b.fixes[i]));
  FUZZ_CHECK(a.replies == b.replies);
  const GpsCounters& c = pa.counters();
  FUZZ_CHECK(c.bytes == s.size());
  FUZZ_CHECK(c.garbage_bytes <= c.bytes);
  FUZZ_CHECK(c.fixes == a.fixes.size());
  FUZZ_CHECK(c.position_fixes <= c.fixes);
  FUZZ_CHECK(c.acks + c.nacks == a.replies.size());
  FUZZ_CHECK(c.fixes <= c.sentences + c.binary_frames);
  if (!a.fixes.empty()) FUZZ_CHECK(same(pa.last_fix(), a.fixes.back()));
  return 0;
}
