#include "firmware/nav/time_frames.hpp"

#include <cmath>

#include "firmware/nav/constants.hpp"

namespace swarmsat::nav {

double julian_date_of_gps(uint32_t week, double tow_s, int leap_s) {
  return kGpsEpochJd + (static_cast<double>(week) * 604800.0 + tow_s - leap_s) / 86400.0;
}

double gmst_rad(double jd) {
  const double d = jd - kJ2000Jd;
  const double t = d / 36525.0;
  double deg = 280.46061837 + 360.98564736629 * d + t * t * (0.000387933 - t / 38710000.0);
  deg = std::fmod(deg, 360.0);
  if (deg < 0) deg += 360.0;
  return deg * kPi / 180.0;
}

void ecef_to_eci(double theta, const Vec3& r_e, const Vec3& v_e, Vec3& r_i, Vec3& v_i) {
  const double c = std::cos(theta), s = std::sin(theta);
  r_i = {c * r_e.x - s * r_e.y, s * r_e.x + c * r_e.y, r_e.z};
  // v_e + w x r_e, with w = (0, 0, kEarthRate).
  const Vec3 v{v_e.x - kEarthRate * r_e.y, v_e.y + kEarthRate * r_e.x, v_e.z};
  v_i = {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

void eci_to_ecef(double theta, const Vec3& r_i, const Vec3& v_i, Vec3& r_e, Vec3& v_e) {
  const double c = std::cos(theta), s = std::sin(theta);
  r_e = {c * r_i.x + s * r_i.y, -s * r_i.x + c * r_i.y, r_i.z};
  const Vec3 v{c * v_i.x + s * v_i.y, -s * v_i.x + c * v_i.y, v_i.z};
  v_e = {v.x + kEarthRate * r_e.y, v.y - kEarthRate * r_e.x, v.z};
}

}  // namespace swarmsat::nav
