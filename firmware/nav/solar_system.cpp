#include "firmware/nav/solar_system.hpp"

#include <cmath>

#include "firmware/nav/constants.hpp"

namespace swarmsat::nav {
namespace {

constexpr double kDeg = kPi / 180.0;
constexpr double kArcsec = kDeg / 3600.0;

Vec3 ecliptic_to_equatorial(double lon, double lat, double r, double eps) {
  const double cl = std::cos(lat);
  const Vec3 e{r * cl * std::cos(lon), r * cl * std::sin(lon), r * std::sin(lat)};
  const double c = std::cos(eps), s = std::sin(eps);
  return {e.x, c * e.y - s * e.z, s * e.y + c * e.z};
}

}  // namespace

Vec3 sun_position(double jd) {
  const double n = jd - kJ2000Jd;
  const double l = (280.460 + 0.9856474 * n) * kDeg;
  const double g = (357.528 + 0.9856003 * n) * kDeg;
  const double lon = l + (1.915 * std::sin(g) + 0.020 * std::sin(2 * g)) * kDeg;
  const double eps = (23.439 - 0.0000004 * n) * kDeg;
  const double r = (1.00014 - 0.01671 * std::cos(g) - 0.00014 * std::cos(2 * g)) * kAu;
  return ecliptic_to_equatorial(lon, 0.0, r, eps);
}

Vec3 moon_position(double jd) {
  const double t = (jd - kJ2000Jd) / 36525.0;
  const double l0 = (218.31617 + 481267.88088 * t - 1.3972 * t) * kDeg;
  const double l = (134.96292 + 477198.86753 * t) * kDeg;
  const double lp = (357.52543 + 35999.04944 * t) * kDeg;
  const double f = (93.27283 + 483202.01873 * t) * kDeg;
  const double d = (297.85027 + 445267.11135 * t) * kDeg;
  const double dlon = 22640 * std::sin(l) + 769 * std::sin(2 * l) - 4586 * std::sin(l - 2 * d) +
                      2370 * std::sin(2 * d) - 668 * std::sin(lp) - 412 * std::sin(2 * f) -
                      212 * std::sin(2 * l - 2 * d) - 206 * std::sin(l + lp - 2 * d) +
                      192 * std::sin(l + 2 * d) - 165 * std::sin(lp - 2 * d) + 148 * std::sin(l - lp) -
                      125 * std::sin(d) - 110 * std::sin(l + lp) - 55 * std::sin(2 * f - 2 * d);
  const double lon = l0 + dlon * kArcsec;
  const double lat = (18520 * std::sin(f + lon - l0 + (412 * std::sin(2 * f) + 541 * std::sin(lp)) * kArcsec) -
                      526 * std::sin(f - 2 * d) + 44 * std::sin(l + f - 2 * d) - 31 * std::sin(-l + f - 2 * d) -
                      25 * std::sin(-2 * l + f) - 23 * std::sin(lp + f - 2 * d) + 21 * std::sin(-l + f) +
                      11 * std::sin(-lp + f - 2 * d)) *
                     kArcsec;
  const double r_km = 385000 - 20905 * std::cos(l) - 3699 * std::cos(2 * d - l) - 2956 * std::cos(2 * d) -
                      570 * std::cos(2 * l) + 246 * std::cos(2 * l - 2 * d) - 205 * std::cos(lp - 2 * d) -
                      171 * std::cos(l + 2 * d) - 152 * std::cos(l + lp - 2 * d);
  return ecliptic_to_equatorial(lon, lat, r_km * 1000.0, 23.43929111 * kDeg);
}

}  // namespace swarmsat::nav
