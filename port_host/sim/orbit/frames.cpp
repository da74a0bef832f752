#include "port_host/sim/orbit/frames.hpp"

#include <algorithm>

namespace swarmsat::sim::orbit {

double gmst_rad(double jd_ut1) {
  const double t = (jd_ut1 - kJdJ2000) / 36525.0;
  // Seconds of time; 876600 h = 100 Julian years of the Earth's rotation.
  double s = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * t + 0.093104 * t * t -
             6.2e-6 * t * t * t;
  s = std::fmod(s, 86400.0);
  if (s < 0) s += 86400.0;
  return s * (2.0 * kPi / 86400.0);
}

Vec3 eci_to_ecef(Vec3 r, double gmst) {
  const double c = std::cos(gmst), s = std::sin(gmst);
  return {c * r.x + s * r.y, -s * r.x + c * r.y, r.z};
}

Vec3 ecef_to_eci(Vec3 r, double gmst) {
  const double c = std::cos(gmst), s = std::sin(gmst);
  return {c * r.x - s * r.y, s * r.x + c * r.y, r.z};
}

Vec3 geodetic_to_ecef(const Geodetic& g) {
  const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad);
  const double n = kWgs84A / std::sqrt(1.0 - kWgs84E2 * sl * sl);
  return {(n + g.alt_m) * cl * std::cos(g.lon_rad), (n + g.alt_m) * cl * std::sin(g.lon_rad),
          (n * (1.0 - kWgs84E2) + g.alt_m) * sl};
}

Geodetic ecef_to_geodetic(Vec3 r) {
  Geodetic g;
  g.lon_rad = std::atan2(r.y, r.x);
  const double p = std::hypot(r.x, r.y);
  double lat = std::atan2(r.z, p * (1.0 - kWgs84E2));
  double alt = 0;
  for (int i = 0; i < 8; ++i) {
    const double sl = std::sin(lat);
    const double n = kWgs84A / std::sqrt(1.0 - kWgs84E2 * sl * sl);
    alt = (std::abs(std::cos(lat)) > 1e-9) ? p / std::cos(lat) - n : std::abs(r.z) - n * (1.0 - kWgs84E2);
    lat = std::atan2(r.z, p * (1.0 - kWgs84E2 * n / (n + alt)));
  }
  g.lat_rad = lat;
  g.alt_m = alt;
  return g;
}

LookAngles look_angles(const Geodetic& site, Vec3 target_ecef) {
  const Vec3 d = target_ecef - geodetic_to_ecef(site);
  const double sl = std::sin(site.lat_rad), cl = std::cos(site.lat_rad);
  const double so = std::sin(site.lon_rad), co = std::cos(site.lon_rad);
  const double east = -so * d.x + co * d.y;
  const double north = -sl * co * d.x - sl * so * d.y + cl * d.z;
  const double up = cl * co * d.x + cl * so * d.y + sl * d.z;
  LookAngles la;
  la.range_m = norm(d);
  la.elevation_rad = la.range_m > 0 ? std::asin(std::clamp(up / la.range_m, -1.0, 1.0)) : kPi / 2;
  la.azimuth_rad = std::atan2(east, north);
  if (la.azimuth_rad < 0) la.azimuth_rad += 2.0 * kPi;
  return la;
}

bool line_of_sight(Vec3 a, Vec3 b, double radius_m) {
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? -dot(a, ab) / len2 : 0.0;  // closest point to the origin
  t = std::clamp(t, 0.0, 1.0);
  return norm(a + t * ab) > radius_m;
}

}  // namespace swarmsat::sim::orbit
