#include "port_host/sim/orbit/sun.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::orbit {
namespace {

double wrap_2pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0 ? a + 2.0 * kPi : a;
}

}  // namespace

SunEphemeris sun_ephemeris(double jd) {
  const double n = jd - kJdJ2000;
  const double l = (280.460 + 0.9856474 * n) * kDegToRad;
  const double g = wrap_2pi((357.528 + 0.9856003 * n) * kDegToRad);
  const double lambda = wrap_2pi(l + (1.915 * std::sin(g) + 0.020 * std::sin(2.0 * g)) * kDegToRad);
  const double eps = (23.439 - 0.0000004 * n) * kDegToRad;
  const double r_au = 1.00014 - 0.01671 * std::cos(g) - 0.00014 * std::cos(2.0 * g);

  SunEphemeris s;
  s.ecliptic_longitude_rad = lambda;
  s.direction = {std::cos(lambda), std::cos(eps) * std::sin(lambda), std::sin(eps) * std::sin(lambda)};
  s.distance_m = r_au * kAstronomicalUnit;
  s.right_ascension_rad = wrap_2pi(std::atan2(s.direction.y, s.direction.x));
  s.declination_rad = std::asin(std::clamp(s.direction.z, -1.0, 1.0));
  return s;
}

double eclipse_fraction(Vec3 sat, Vec3 sun) {
  const double r_sat = norm(sat);
  if (r_sat <= kWgs84A) return 1.0;
  const Vec3 to_sun = sun - sat;
  const double d_sun = norm(to_sun);
  // Apparent radii of the Sun (a) and the Earth (b) from the satellite, and
  // the angle between their centres (c).
  const double a = std::asin(std::min(1.0, kSunRadius / d_sun));
  const double b = std::asin(std::min(1.0, kWgs84A / r_sat));
  const double cos_c = std::clamp(-dot(sat, to_sun) / (r_sat * d_sun), -1.0, 1.0);
  const double c = std::acos(cos_c);
  if (c >= a + b) return 0.0;  // the discs do not overlap
  if (c <= b - a) return 1.0;  // the Sun's disc is inside the Earth's: umbra
  if (c <= a - b) return (b * b) / (a * a);  // annular (the Earth inside the Sun's disc)
  // Partial overlap of two discs (small-angle plane geometry), M&G eq. 3.87ff.
  const double x = (c * c + a * a - b * b) / (2.0 * c);
  const double y = std::sqrt(std::max(0.0, a * a - x * x));
  const double area = a * a * std::acos(std::clamp(x / a, -1.0, 1.0)) +
                      b * b * std::acos(std::clamp((c - x) / b, -1.0, 1.0)) - c * y;
  return std::clamp(area / (kPi * a * a), 0.0, 1.0);
}

double eclipse_fraction_cylindrical(Vec3 sat, Vec3 sun) {
  const double n = norm(sun);
  if (n <= 0) return 0.0;
  const Vec3 s = (1.0 / n) * sun;
  const double along = dot(sat, s);
  if (along >= 0) return 0.0;  // on the day side of the terminator plane
  const Vec3 perp = sat - along * s;
  return norm(perp) < kWgs84A ? 1.0 : 0.0;
}

double beta_angle_rad(Vec3 r, Vec3 v, Vec3 sun_dir) {
  const Vec3 h = cross(r, v);
  const double hn = norm(h), sn = norm(sun_dir);
  if (hn <= 0 || sn <= 0) return 0.0;
  return std::asin(std::clamp(dot(h, sun_dir) / (hn * sn), -1.0, 1.0));
}

}  // namespace swarmsat::sim::orbit
