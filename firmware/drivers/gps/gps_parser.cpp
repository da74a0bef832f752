#include "firmware/drivers/gps/gps_parser.hpp"

#include "firmware/core/endian.hpp"
#include "firmware/drivers/gps/skytraq.hpp"

namespace swarmsat::drivers {

namespace lim = gps_limits;

const char* to_string(GpsFixMode m) {
  switch (m) {
    case GpsFixMode::none: return "none";
    case GpsFixMode::fix_2d: return "2d";
    case GpsFixMode::fix_3d: return "3d";
    case GpsFixMode::fix_3d_dgps: return "3d_dgps";
  }
  return "unknown";
}

const char* to_string(GpsReject r) {
  switch (r) {
    case GpsReject::nmea_framing: return "nmea_framing";
    case GpsReject::nmea_too_long: return "nmea_too_long";
    case GpsReject::nmea_checksum: return "nmea_checksum";
    case GpsReject::nmea_syntax: return "nmea_syntax";
    case GpsReject::nmea_range: return "nmea_range";
    case GpsReject::nmea_inconsistent: return "nmea_inconsistent";
    case GpsReject::bin_length: return "bin_length";
    case GpsReject::bin_checksum: return "bin_checksum";
    case GpsReject::bin_trailer: return "bin_trailer";
    case GpsReject::bin_field_length: return "bin_field_length";
    case GpsReject::bin_range: return "bin_range";
    case GpsReject::truncated: return "truncated";
    case GpsReject::count_: break;
  }
  return "unknown";
}

namespace {

constexpr int hex_value(uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

struct Text {
  const char* p;
  size_t n;
  bool empty() const { return n == 0; }
  bool is(char c) const { return n == 1 && p[0] == c; }
};

// A decimal "[-]digits[.digits]" as value * 10^frac (fraction digits beyond
// `frac` are checked and dropped). At most 12 digits in all, so no overflow.
// `whole` receives the number of digits before the point.
bool parse_fixed(Text t, int frac, bool allow_sign, int64_t& out, size_t* whole = nullptr) {
  size_t i = 0;
  bool neg = false;
  if (allow_sign && i < t.n && t.p[i] == '-') {
    neg = true;
    ++i;
  }
  int64_t v = 0;
  size_t digits = 0, before = 0;
  bool point = false;
  int taken = 0;
  for (; i < t.n; ++i) {
    const char c = t.p[i];
    if (c == '.') {
      if (point) return false;
      point = true;
      continue;
    }
    if (c < '0' || c > '9') return false;
    if (++digits > 12) return false;
    if (!point) {
      ++before;
      v = v * 10 + (c - '0');
    } else if (taken < frac) {
      ++taken;
      v = v * 10 + (c - '0');
    }
  }
  if (before == 0) return false;  // "", ".5", "-"
  for (; taken < frac; ++taken) v *= 10;
  out = neg ? -v : v;
  if (whole) *whole = before;
  return true;
}

bool parse_uint(Text t, int64_t max, int64_t& out) {
  if (!parse_fixed(t, 0, false, out)) return false;
  for (size_t i = 0; i < t.n; ++i)
    if (t.p[i] == '.') return false;
  return out <= max;
}

enum class Parse : uint8_t { ok, syntax, range };

// "hhmmss[.sss]" -> milliseconds of the day (second 60: a leap second).
Parse parse_time(Text t, uint32_t& ms) {
  int64_t v = 0;
  size_t whole = 0;
  if (!parse_fixed(t, 3, false, v, &whole) || whole != 6) return Parse::syntax;
  const int64_t hh = v / 10000000, mm = v / 100000 % 100, ss = v / 1000 % 100;
  if (hh > 23 || mm > 59 || ss > 60) return Parse::range;
  ms = static_cast<uint32_t>(((hh * 60 + mm) * 60 + ss) * 1000 + v % 1000);
  return Parse::ok;
}

// "ddmmyy" -> a date of 2000..2099.
Parse parse_date(Text t, uint16_t& year, uint8_t& month, uint8_t& day) {
  int64_t v = 0;
  size_t whole = 0;
  if (t.n != 6 || !parse_fixed(t, 0, false, v, &whole) || whole != 6) return Parse::syntax;
  const int d = static_cast<int>(v / 10000), m = static_cast<int>(v / 100 % 100);
  const int y = 2000 + static_cast<int>(v % 100);
  static constexpr uint8_t kDays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (m < 1 || m > 12 || d < 1 || d > kDays[m - 1]) return Parse::range;
  const bool leap = y % 4 == 0;  // 2000..2099
  if (m == 2 && d == 29 && !leap) return Parse::range;
  year = static_cast<uint16_t>(y);
  month = static_cast<uint8_t>(m);
  day = static_cast<uint8_t>(d);
  return Parse::ok;
}

// "ddmm.mmmm" (4 whole digits, latitude) or "dddmm.mmmm" (5, longitude) with
// its hemisphere letter -> 1e-7 degree.
Parse parse_angle(Text t, Text hemi, bool longitude, int32_t& out) {
  int64_t v = 0;  // minutes-of-degree form x 1e6
  size_t whole = 0;
  if (!parse_fixed(t, 6, false, v, &whole) || whole != (longitude ? 5u : 4u)) return Parse::syntax;
  const char pos = longitude ? 'E' : 'N', neg = longitude ? 'W' : 'S';
  if (!hemi.is(pos) && !hemi.is(neg)) return Parse::syntax;
  const int64_t deg = v / 100000000, min_e6 = v % 100000000;
  if (min_e6 >= 60000000) return Parse::range;
  const int64_t e7 = deg * 10000000 + (min_e6 + 3) / 6;
  if (e7 > (longitude ? 1800000000 : 900000000)) return Parse::range;
  out = static_cast<int32_t>(hemi.is(neg) ? -e7 : e7);
  return Parse::ok;
}

// A DOP "d.dd" -> x100, at most 99.99; empty or 0.0 (printed without a
// fix) -> 0, absent. A fix needs its DOPs above 0: the callers check.
Parse parse_dop(Text t, uint16_t& out) {
  out = 0;
  if (t.empty()) return Parse::ok;
  int64_t v = 0;
  if (!parse_fixed(t, 2, false, v)) return Parse::syntax;
  if (v > lim::kMaxDop) return Parse::range;
  out = static_cast<uint16_t>(v);
  return Parse::ok;
}

// Metres "[-]m.mm" -> cm within the altitude bounds.
Parse parse_alt(Text t, int32_t& cm) {
  int64_t v = 0;
  if (!parse_fixed(t, 2, true, v)) return Parse::syntax;
  if (v < lim::kMinAltitudeCm || v > lim::kMaxAltitudeCm) return Parse::range;
  cm = static_cast<int32_t>(v);
  return Parse::ok;
}

bool quality_is_fix(uint8_t q) { return q == 1 || q == 2 || q == 4 || q == 5; }

uint64_t isqrt(uint64_t v) {
  uint64_t r = 0, bit = uint64_t{1} << 62;
  while (bit > v) bit >>= 2;
  while (bit) {
    if (v >= r + bit) {
      v -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
    bit >>= 2;
  }
  return r;
}

int64_t abs64(int64_t v) { return v < 0 ? -v : v; }

}  // namespace

// --- framing -------------------------------------------------------------------

void GpsParser::feed(uint8_t byte) {
  ++counters_.bytes;
  step(byte);
  run_rescan();
}

void GpsParser::run_rescan() {
  if (rescanning_ || rescan_len_ == 0) return;
  rescanning_ = true;
  while (rescan_pos_ < rescan_len_) step(rescan_[rescan_pos_++]);
  rescanning_ = false;
  rescan_len_ = rescan_pos_ = 0;
}

void GpsParser::fail(const GpsReject* why) {
  if (why) reject(*why);
  ++counters_.garbage_bytes;  // the candidate's first byte; the rest is scanned again
  const size_t n = frame_len_;
  state_ = State::hunt;
  frame_len_ = 0;
  if (n == 0) return;
  if (rescanning_) {
    // The candidate is the n bytes of rescan_ just before rescan_pos_.
    rescan_pos_ = rescan_pos_ - n + 1;
  } else {
    for (size_t i = 1; i < n; ++i) rescan_[i - 1] = frame_[i];
    rescan_len_ = n - 1;
    rescan_pos_ = 0;
  }
}

void GpsParser::step(uint8_t b) {
  if (state_ == State::hunt) {
    if (b == '$') {
      state_ = State::nmea_body;
      nmea_cs_ = 0;
    } else if (b == skytraq::kSync1) {
      state_ = State::bin_sync2;
    } else {
      ++counters_.garbage_bytes;
      return;
    }
    frame_[0] = b;
    frame_len_ = 1;
    return;
  }
  if (frame_len_ >= sizeof(frame_)) {  // unreachable with the limits below; kept as a bound
    fail(state_ >= State::nmea_body ? GpsReject::nmea_too_long : GpsReject::bin_length);
    return;
  }
  frame_[frame_len_++] = b;
  switch (state_) {
    case State::hunt: break;
    case State::bin_sync2:
      if (b == skytraq::kSync2) {
        state_ = State::bin_len_hi;
      } else {
        fail(nullptr);  // a lone A0: noise, not a frame
      }
      break;
    case State::bin_len_hi: state_ = State::bin_len_lo; break;
    case State::bin_len_lo:
      payload_len_ = static_cast<uint16_t>((frame_[2] << 8) | b);
      if (payload_len_ == 0 || payload_len_ > kMaxBinaryPayload) {
        fail(GpsReject::bin_length);
      } else {
        state_ = State::bin_payload;
      }
      break;
    case State::bin_payload:
      if (frame_len_ == 4u + payload_len_) state_ = State::bin_cs;
      break;
    case State::bin_cs:
      if (b != skytraq::checksum(frame_ + 4, payload_len_)) {
        fail(GpsReject::bin_checksum);
      } else {
        state_ = State::bin_end1;
      }
      break;
    case State::bin_end1:
      if (b == skytraq::kEnd1) {
        state_ = State::bin_end2;
      } else {
        fail(GpsReject::bin_trailer);
      }
      break;
    case State::bin_end2:
      if (b != skytraq::kEnd2) {
        fail(GpsReject::bin_trailer);
        break;
      }
      ++counters_.binary_frames;
      on_binary();
      end_frame();
      break;
    case State::nmea_body:
      if (b == '*') {
        nmea_star_ = frame_len_ - 1;
        state_ = State::nmea_cs1;
      } else if (b < 0x20 || b > 0x7E || b == '$') {
        fail(GpsReject::nmea_framing);
      } else if (frame_len_ + 5 > kMaxSentence) {  // room for "*hh\r\n"
        fail(GpsReject::nmea_too_long);
      } else {
        nmea_cs_ = static_cast<uint8_t>(nmea_cs_ ^ b);
      }
      break;
    case State::nmea_cs1:
    case State::nmea_cs2: {
      const int v = hex_value(b);
      if (v < 0) {
        fail(GpsReject::nmea_framing);
      } else if (state_ == State::nmea_cs1) {
        nmea_cs_rx_ = static_cast<uint8_t>(v << 4);
        state_ = State::nmea_cs2;
      } else {
        nmea_cs_rx_ = static_cast<uint8_t>(nmea_cs_rx_ | v);
        state_ = State::nmea_end1;
      }
      break;
    }
    case State::nmea_end1:
    case State::nmea_end2:
      if (b == '\r' && state_ == State::nmea_end1) {
        state_ = State::nmea_end2;
      } else if (b == '\n') {  // CR LF, or a bare LF from a capture that lost its CRs
        if (nmea_cs_rx_ != nmea_cs_) {
          fail(GpsReject::nmea_checksum);
          break;
        }
        ++counters_.sentences;
        on_sentence();
        end_frame();
      } else {
        fail(GpsReject::nmea_framing);
      }
      break;
  }
}

void GpsParser::finish() {
  // A candidate still open is cut short; what it swallowed is scanned again,
  // which may open another, until nothing is left open.
  while (state_ != State::hunt) {
    if (state_ == State::bin_sync2) {
      fail(nullptr);  // a lone A0 at the end: noise
    } else {
      fail(GpsReject::truncated);
    }
    run_rescan();
  }
  close_epoch();
}

void GpsParser::reset() {
  state_ = State::hunt;
  frame_len_ = 0;
  rescan_len_ = rescan_pos_ = 0;
  epoch_ = Epoch{};
  gsa_fresh_ = gsa_bad_ = spoil_next_ = false;
}

void GpsParser::commit(const GpsFix& fix) {
  last_ = fix;
  ++counters_.fixes;
  if (fix.fix_valid) ++counters_.position_fixes;
  if (listener_) listener_->on_fix(last_);
}

// --- binary --------------------------------------------------------------------

void GpsParser::on_binary() {
  const uint8_t* m = frame_ + 4;
  const size_t len = payload_len_;
  switch (m[0]) {
    case skytraq::kNavData: decode_nav(m, len); return;
    case skytraq::kAck:
    case skytraq::kNack: {
      // Body: the acknowledged message ID (and a sub-ID for extended commands).
      if (len != 2 && len != 3) {
        reject(GpsReject::bin_field_length);
        return;
      }
      const bool ack = m[0] == skytraq::kAck;
      ++(ack ? counters_.acks : counters_.nacks);
      if (listener_) listener_->on_reply(m[1], ack);
      return;
    }
    default: ++counters_.ignored; return;
  }
}

void GpsParser::decode_nav(const uint8_t* m, size_t len) {
  if (len != skytraq::kNavDataLength) {
    reject(GpsReject::bin_field_length);
    return;
  }
  auto s32 = [m](size_t off) { return static_cast<int32_t>(load_be32(m + off)); };
  GpsFix& f = scratch_;
  f = GpsFix{};
  f.source = GpsSource::binary;
  const uint8_t mode = m[1];
  f.satellites = m[2];
  f.gps_week = load_be16(m + 3);
  f.tow_cs = load_be32(m + 5);
  if (mode > 3 || f.satellites > lim::kMaxSatellites) {
    reject(GpsReject::bin_range);
    return;
  }
  const bool time_ok = f.gps_week >= lim::kMinWeek && f.gps_week <= lim::kMaxWeek && f.tow_cs < lim::kWeekCs;
  f.mode = static_cast<GpsFixMode>(mode);
  if (f.mode == GpsFixMode::none) {
    // No position: the record is worth committing only for its time; the
    // position fields (zero before a first fix) are not looked at.
    if (!time_ok) {
      ++counters_.empty_epochs;
      return;
    }
    f.has_gps_time = f.time_valid = true;
    commit(f);
    return;
  }
  // A fix: every field must be in range, or nothing is committed.
  bool ok = time_ok && f.satellites >= (f.mode == GpsFixMode::fix_2d ? 3 : 4);
  f.lat_e7 = s32(9);
  f.lon_e7 = s32(13);
  f.alt_ellipsoid_cm = s32(17);
  f.alt_msl_cm = s32(21);
  ok = ok && f.lat_e7 >= -900000000 && f.lat_e7 <= 900000000 && f.lon_e7 >= -1800000000 &&
       f.lon_e7 <= 1800000000;
  auto alt_ok = [](int32_t a) { return a >= lim::kMinAltitudeCm && a <= lim::kMaxAltitudeCm; };
  ok = ok && alt_ok(f.alt_ellipsoid_cm) && alt_ok(f.alt_msl_cm);
  uint16_t* dops[5] = {&f.gdop, &f.pdop, &f.hdop, &f.vdop, &f.tdop};
  for (int i = 0; i < 5; ++i) {
    *dops[i] = load_be16(m + 25 + 2 * i);
    ok = ok && *dops[i] > 0 && *dops[i] <= lim::kMaxDop;
  }
  uint64_t r2 = 0, v2 = 0;
  for (int i = 0; i < 3; ++i) {
    f.ecef_cm[i] = s32(35 + 4 * i);
    f.ecef_vel_cm_s[i] = s32(47 + 4 * i);
    const int64_t p = abs64(f.ecef_cm[i]), v = abs64(f.ecef_vel_cm_s[i]);
    ok = ok && p <= lim::kMaxRadiusCm && v <= lim::kMaxSpeedCmS;
    if (ok) {
      r2 += static_cast<uint64_t>(p * p);
      v2 += static_cast<uint64_t>(v * v);
    }
  }
  if (ok) {
    const auto rmin = static_cast<uint64_t>(lim::kMinRadiusCm),
               rmax = static_cast<uint64_t>(lim::kMaxRadiusCm);
    const auto vmax = static_cast<uint64_t>(lim::kMaxSpeedCmS);
    ok = r2 >= rmin * rmin && r2 <= rmax * rmax && v2 <= vmax * vmax;
    // The geodetic height must agree with the ECEF position.
    const int64_t surface = static_cast<int64_t>(isqrt(r2)) - f.alt_ellipsoid_cm;
    ok = ok && surface >= lim::kMinSurfaceRadiusCm && surface <= lim::kMaxSurfaceRadiusCm;
  }
  if (!ok) {
    reject(GpsReject::bin_range);
    return;
  }
  f.has_gps_time = f.time_valid = true;
  f.fix_valid = true;
  f.has_ecef = f.has_geodetic = f.has_alt_ellipsoid = f.has_alt_msl = true;
  commit(f);
}

// --- NMEA ----------------------------------------------------------------------

namespace {

using gps_detail::Gga;
using gps_detail::Gsa;
using gps_detail::Rmc;

struct FieldList {
  Text f[GpsParser::kMaxFields];
  size_t n = 0;
  Text operator[](size_t i) const { return i < n ? f[i] : Text{"", 0}; }
};

// The worse of two outcomes.
Parse worst(Parse a, Parse b) { return a == Parse::ok ? b : a; }

// $--GGA,time,lat,N,lon,E,quality,sats,hdop,alt,M,sep,M,age,station
Parse decode_gga(const FieldList& f, Gga& g, bool& has_time, uint32_t& ms) {
  if (f.n < 13) return Parse::syntax;
  if (!f[1].empty()) {
    const Parse t = parse_time(f[1], ms);
    if (t != Parse::ok) return t;
    has_time = true;
  }
  int64_t v = 0;
  if (!parse_uint(f[6], 9, v)) return Parse::syntax;
  if (v > 8) return Parse::range;
  g.quality = static_cast<uint8_t>(v);
  if (!f[7].empty()) {
    if (!parse_uint(f[7], 999, v)) return Parse::syntax;
    if (v > lim::kMaxSatellites) return Parse::range;
    g.satellites = static_cast<uint8_t>(v);
  }
  Parse r = parse_dop(f[8], g.hdop);
  if (r != Parse::ok) return r;
  if (!quality_is_fix(g.quality)) return Parse::ok;  // position fields not looked at
  // A fix: time, position, altitude, at least three satellites and an HDOP.
  if (!has_time || g.satellites < 3 || g.hdop == 0) return Parse::range;
  r = worst(parse_angle(f[2], f[3], false, g.lat_e7), parse_angle(f[4], f[5], true, g.lon_e7));
  if (r != Parse::ok) return r;
  g.has_position = true;
  if (!f[10].is('M')) return Parse::syntax;
  r = parse_alt(f[9], g.alt_msl_cm);
  if (r != Parse::ok) return r;
  g.has_alt = true;
  if (!f[11].empty()) {
    if (!f[12].is('M')) return Parse::syntax;
    int64_t sep = 0;
    if (!parse_fixed(f[11], 2, true, sep)) return Parse::syntax;
    if (sep < -20000 || sep > 20000) return Parse::range;  // the geoid is within +-200 m
    g.sep_cm = static_cast<int32_t>(sep);
    g.has_sep = true;
  }
  return Parse::ok;
}

// $--RMC,time,status,lat,N,lon,E,knots,course,ddmmyy,magvar,E[,mode[,navstatus]]
Parse decode_rmc(const FieldList& f, Rmc& r, bool& has_time, uint32_t& ms) {
  if (f.n < 10) return Parse::syntax;
  if (!f[1].empty()) {
    const Parse t = parse_time(f[1], ms);
    if (t != Parse::ok) return t;
    has_time = true;
  }
  if (!f[2].is('A') && !f[2].is('V')) return Parse::syntax;
  r.active = f[2].is('A');
  if (f.n > 12 && !f[12].empty()) {
    // Mode indicator (NMEA 2.3): A autonomous, D differential; N not valid,
    // E estimated (dead reckoning), M manual, S simulator are not fixes.
    if (f[12].n != 1) return Parse::syntax;
    const char m = f[12].p[0];
    if (m != 'A' && m != 'D' && m != 'P' && m != 'R' && m != 'F') r.active = false;
  }
  if (!f[9].empty()) {
    const Parse d = parse_date(f[9], r.year, r.month, r.day);
    if (d != Parse::ok) return d;
    r.has_date = true;
  }
  if (!r.active) return Parse::ok;
  if (!has_time) return Parse::range;
  const Parse p = worst(parse_angle(f[3], f[4], false, r.lat_e7), parse_angle(f[5], f[6], true, r.lon_e7));
  if (p != Parse::ok) return p;
  r.has_position = true;
  if (!f[7].empty()) {
    int64_t knots_e3 = 0;
    if (!parse_fixed(f[7], 3, false, knots_e3)) return Parse::syntax;
    // 1 knot = 0.514444 m/s.
    const int64_t cm_s = (knots_e3 * 514444 + 5000000) / 10000000;
    if (cm_s > lim::kMaxSpeedCmS) return Parse::range;
    r.speed_cm_s = static_cast<uint32_t>(cm_s);
    int64_t course = 0;
    if (!f[8].empty()) {
      if (!parse_fixed(f[8], 2, false, course)) return Parse::syntax;
      if (course > lim::kMaxCourseCdeg) return Parse::range;
    }
    r.course_cdeg = static_cast<uint32_t>(course % lim::kMaxCourseCdeg);
    r.has_track = true;
  }
  return Parse::ok;
}

// $--GSA,M/A,fix,prn x12,pdop,hdop,vdop[,system]
Parse decode_gsa(const FieldList& f, Gsa& g) {
  if (f.n < 18) return Parse::syntax;
  if (!f[1].is('M') && !f[1].is('A')) return Parse::syntax;
  int64_t v = 0;
  if (!parse_uint(f[2], 9, v)) return Parse::syntax;
  if (v < 1 || v > 3) return Parse::range;
  g.fix_type = static_cast<uint8_t>(v);
  for (size_t i = 3; i <= 14; ++i)
    if (!f[i].empty() && !parse_uint(f[i], 999, v)) return Parse::syntax;
  const Parse r = worst(worst(parse_dop(f[15], g.pdop), parse_dop(f[16], g.hdop)), parse_dop(f[17], g.vdop));
  if (r != Parse::ok) return r;
  if (g.fix_type >= 2 && (g.pdop == 0 || g.hdop == 0 || (g.fix_type == 3 && g.vdop == 0)))
    return Parse::range;
  return Parse::ok;
}

}  // namespace

void GpsParser::on_sentence() {
  // Fields between '$' and '*', split at commas; field 0 is the address.
  FieldList f;
  const char* body = reinterpret_cast<const char*>(frame_ + 1);
  const size_t body_len = nmea_star_ - 1;
  size_t start = 0;
  for (size_t i = 0; i <= body_len; ++i) {
    if (i == body_len || body[i] == ',') {
      if (f.n == kMaxFields) {
        reject(GpsReject::nmea_syntax);
        return;
      }
      f.f[f.n++] = Text{body + start, i - start};
      start = i + 1;
    }
  }
  // "ttSSS": a two-letter talker (GP, GN, GL, BD, ...) and the sentence
  // type. Proprietary sentences ($P...) and other types are not ours.
  const Text addr = f[0];
  auto is_type = [&addr](const char* t) {
    return addr.n == 5 && addr.p[0] != 'P' && addr.p[2] == t[0] && addr.p[3] == t[1] && addr.p[4] == t[2];
  };
  bool has_time = false;
  uint32_t ms = 0;
  Parse r;
  if (is_type("GGA")) {
    Gga g;
    r = decode_gga(f, g, has_time, ms);
    if (r == Parse::ok) {
      join_epoch(has_time, ms);
      if (epoch_.open) {
        if (epoch_.has_gga) epoch_.spoiled = true;  // two GGAs for one time
        epoch_.gga = g;
        epoch_.has_gga = true;
      }
    }
  } else if (is_type("RMC")) {
    Rmc m;
    r = decode_rmc(f, m, has_time, ms);
    if (r == Parse::ok) {
      join_epoch(has_time, ms);
      if (epoch_.open) {
        if (epoch_.has_rmc) epoch_.spoiled = true;
        epoch_.rmc = m;
        epoch_.has_rmc = true;
      }
    }
  } else if (is_type("GSA")) {
    // No time: it belongs to the epoch committed next. (On a multi-GNSS
    // receiver there is one GSA per system; the last one is kept.)
    Gsa g;
    r = decode_gsa(f, g);
    if (r == Parse::ok) {
      gsa_ = g;
      gsa_fresh_ = true;
    } else {
      gsa_bad_ = true;
    }
  } else {
    ++counters_.ignored;
    return;
  }
  if (r != Parse::ok) {
    reject(r == Parse::syntax ? GpsReject::nmea_syntax : GpsReject::nmea_range);
    // The epoch it belongs to is spoiled: the one of its time when that was
    // readable, else (it may be either) the one open and the next.
    if (has_time) {
      join_epoch(true, ms);
    } else {
      spoil_next_ = true;
    }
    if (epoch_.open) epoch_.spoiled = true;
    return;
  }
  if (epoch_.open && epoch_.has_gga && epoch_.has_rmc) close_epoch();
}

void GpsParser::join_epoch(bool has_time, uint32_t ms) {
  // A sentence without a time (a receiver that has none yet) reports no
  // fix (a fix without time is rejected); it opens no epoch.
  if (!has_time) return;
  if (epoch_.open && epoch_.ms == ms) return;
  close_epoch();
  epoch_ = Epoch{};
  epoch_.open = epoch_.has_time = true;
  epoch_.ms = ms;
  epoch_.spoiled = spoil_next_;
  spoil_next_ = false;
}

void GpsParser::close_epoch() {
  if (!epoch_.open) return;
  const Epoch e = epoch_;
  epoch_ = Epoch{};
  const bool gsa = gsa_fresh_;
  const bool gsa_bad = gsa_bad_;
  gsa_fresh_ = gsa_bad_ = false;
  if (e.spoiled || gsa_bad) {
    reject(GpsReject::nmea_inconsistent);
    return;
  }
  GpsFix& f = scratch_;
  f = GpsFix{};
  f.source = GpsSource::nmea;
  f.has_utc_time = e.has_time;
  f.utc_ms_of_day = e.ms;
  if (e.has_rmc && e.rmc.has_date) {
    f.has_utc_date = true;
    f.utc_year = e.rmc.year;
    f.utc_month = e.rmc.month;
    f.utc_day = e.rmc.day;
  }
  f.time_valid = f.has_utc_time && f.has_utc_date;
  // A position needs GGA (quality, satellites, altitude): an epoch of RMC
  // alone gives its time only.
  bool fix = e.has_gga && quality_is_fix(e.gga.quality);
  if (e.has_rmc) fix = fix && e.rmc.active;
  if (gsa) fix = fix && gsa_.fix_type >= 2;
  if (e.has_gga) {
    f.satellites = e.gga.satellites;
    f.hdop = e.gga.hdop;
  }
  if (gsa) {
    f.pdop = gsa_.pdop;
    f.vdop = gsa_.vdop;
    if (gsa_.hdop) f.hdop = gsa_.hdop;
  }
  if (fix && e.has_gga && e.has_rmc) {
    // One epoch, one position: GGA and RMC print the same solution.
    const int64_t dlat = abs64(int64_t{e.gga.lat_e7} - e.rmc.lat_e7);
    const int64_t dlon = abs64(int64_t{e.gga.lon_e7} - e.rmc.lon_e7);
    if (dlat > 1000 || (dlon > 1000 && dlon < 3600000000 - 1000)) {  // 1e-4 degree; +-180 wraps
      reject(GpsReject::nmea_inconsistent);
      return;
    }
  }
  if (fix) {
    const bool dgps = e.has_gga && e.gga.quality == 2;
    if (gsa) {
      f.mode = gsa_.fix_type == 2 ? GpsFixMode::fix_2d : dgps ? GpsFixMode::fix_3d_dgps : GpsFixMode::fix_3d;
    } else {
      f.mode = dgps ? GpsFixMode::fix_3d_dgps : GpsFixMode::fix_3d;  // GGA has an altitude
    }
    if (f.mode != GpsFixMode::fix_2d && e.gga.satellites < 4) {
      reject(GpsReject::nmea_inconsistent);  // a 3D fix from three satellites
      return;
    }
    f.fix_valid = true;
    f.has_geodetic = true;
    f.lat_e7 = e.gga.lat_e7;
    f.lon_e7 = e.gga.lon_e7;
    if (e.gga.has_alt) {
      f.has_alt_msl = true;
      f.alt_msl_cm = e.gga.alt_msl_cm;
      if (e.gga.has_sep) {
        const int64_t h = int64_t{e.gga.alt_msl_cm} + e.gga.sep_cm;
        if (h < lim::kMinAltitudeCm || h > lim::kMaxAltitudeCm) {
          reject(GpsReject::nmea_range);
          return;
        }
        f.has_alt_ellipsoid = true;
        f.alt_ellipsoid_cm = static_cast<int32_t>(h);
      }
    }
    if (e.has_rmc && e.rmc.has_track) {
      f.has_ground_track = true;
      f.speed_cm_s = e.rmc.speed_cm_s;
      f.course_cdeg = e.rmc.course_cdeg;
    }
  }
  if (!f.time_valid && !f.fix_valid) {
    ++counters_.empty_epochs;
    return;
  }
  commit(f);
}

}  // namespace swarmsat::drivers
