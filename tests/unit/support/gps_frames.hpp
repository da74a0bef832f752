// Hand-built SkyTraq S1216 output for the GPS tests: NMEA sentences with
// their '*hh' computed here, binary frames with their XOR checksum, and the
// 0xA8 navigation message laid out field by field from hardware-facts §4.2
// (ECEF from geodetic coordinates with WGS84, so a frame is self-consistent
// unless a test makes it otherwise).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace swarmsat::test {

using GpsBytes = std::vector<uint8_t>;

// "$" body "*hh\r\n" with the XOR of the body.
inline std::string nmea(const std::string& body) {
  uint8_t cs = 0;
  for (char c : body) cs ^= static_cast<uint8_t>(c);
  char hex[4];
  std::snprintf(hex, sizeof(hex), "%02X", cs);
  return "$" + body + "*" + hex + "\r\n";
}

inline GpsBytes bytes(const std::string& s) { return GpsBytes(s.begin(), s.end()); }

inline GpsBytes skytraq_frame(const GpsBytes& payload) {
  GpsBytes f = {0xA0, 0xA1, static_cast<uint8_t>(payload.size() >> 8), static_cast<uint8_t>(payload.size())};
  uint8_t cs = 0;
  for (uint8_t b : payload) {
    f.push_back(b);
    cs ^= b;
  }
  f.push_back(cs);
  f.push_back(0x0D);
  f.push_back(0x0A);
  return f;
}

struct NavFields {
  uint8_t mode = 2;  // 3D
  uint8_t svs = 9;
  uint16_t week = 2300;
  uint32_t tow_cs = 34567800;                                       // 345678.00 s
  double lat_deg = 37.4275, lon_deg = -122.1697, alt_m = 520000.0;  // 520 km over Stanford
  double msl_minus_ellipsoid_m = 32.0;
  uint16_t dop[5] = {180, 150, 90, 120, 80};  // G, P, H, V, T x 0.01
  int32_t vel_cm_s[3] = {-251234, 123456, 712345};
  // Set to override the ECEF computed from lat/lon/alt.
  bool ecef_override = false;
  int32_t ecef_cm[3] = {};

  int32_t lat_e7() const { return static_cast<int32_t>(std::lround(lat_deg * 1e7)); }
  int32_t lon_e7() const { return static_cast<int32_t>(std::lround(lon_deg * 1e7)); }
  int32_t alt_cm() const { return static_cast<int32_t>(std::lround(alt_m * 100)); }
  int32_t msl_cm() const { return static_cast<int32_t>(std::lround((alt_m - msl_minus_ellipsoid_m) * 100)); }
  void ecef(int32_t out[3]) const {
    if (ecef_override) {
      for (int i = 0; i < 3; ++i) out[i] = ecef_cm[i];
      return;
    }
    const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
    const double la = lat_deg * M_PI / 180, lo = lon_deg * M_PI / 180;
    const double n = a / std::sqrt(1 - e2 * std::sin(la) * std::sin(la));
    out[0] = static_cast<int32_t>(std::lround((n + alt_m) * std::cos(la) * std::cos(lo) * 100));
    out[1] = static_cast<int32_t>(std::lround((n + alt_m) * std::cos(la) * std::sin(lo) * 100));
    out[2] = static_cast<int32_t>(std::lround((n * (1 - e2) + alt_m) * std::sin(la) * 100));
  }
};

inline void put16(GpsBytes& p, uint16_t v) {
  p.push_back(static_cast<uint8_t>(v >> 8));
  p.push_back(static_cast<uint8_t>(v));
}
inline void put32(GpsBytes& p, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) p.push_back(static_cast<uint8_t>(v >> s));
}

// The 59-byte payload of message 0xA8.
inline GpsBytes nav_payload(const NavFields& n) {
  GpsBytes p = {0xA8, n.mode, n.svs};
  put16(p, n.week);
  put32(p, n.tow_cs);
  put32(p, static_cast<uint32_t>(n.lat_e7()));
  put32(p, static_cast<uint32_t>(n.lon_e7()));
  put32(p, static_cast<uint32_t>(n.alt_cm()));
  put32(p, static_cast<uint32_t>(n.msl_cm()));
  for (uint16_t d : n.dop) put16(p, d);
  int32_t e[3];
  n.ecef(e);
  for (int32_t v : e) put32(p, static_cast<uint32_t>(v));
  for (int32_t v : n.vel_cm_s) put32(p, static_cast<uint32_t>(v));
  return p;
}
inline GpsBytes nav_frame(const NavFields& n = {}) { return skytraq_frame(nav_payload(n)); }

// One NMEA epoch as the S1216 prints it (GGA, GSA, GSV, RMC) at 12:35:19 on
// 2024-03-23, 48.1173 N 11.516667 E, 545.4 m MSL.
inline const char* kGga = "GPGGA,123519.000,4807.0380,N,01131.0000,E,1,08,0.9,545.4,M,46.9,M,,0000";
inline const char* kGsa = "GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1";
inline const char* kGsv = "GPGSV,2,1,08,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45";
inline const char* kRmc = "GPRMC,123519.000,A,4807.0380,N,01131.0000,E,022.4,084.4,230324,003.1,W,A";
inline std::string nmea_epoch() { return nmea(kGga) + nmea(kGsa) + nmea(kGsv) + nmea(kRmc); }

inline GpsBytes cat(std::initializer_list<GpsBytes> parts) {
  GpsBytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace swarmsat::test
