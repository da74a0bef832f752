#include "port_host/sim/orbit/moon.hpp"

#include <cmath>

namespace swarmsat::sim::orbit {

MoonEphemeris moon_ephemeris(double jd) {
  const double t = (jd - kJdJ2000) / 36525.0;  // Julian centuries
  auto deg = [](double d) { return std::fmod(d, 360.0) * kDegToRad; };
  constexpr double kArcsec = kDegToRad / 3600.0;
  // Mean elements (M&G eq. 3.47), degrees -> radians.
  const double l0 = deg(218.31617 + 481267.88088 * t);  // mean longitude
  const double l = deg(134.96292 + 477198.86753 * t);   // Moon's mean anomaly
  const double lp = deg(357.52543 + 35999.04944 * t);   // Sun's mean anomaly
  const double f = deg(93.27283 + 483202.01873 * t);    // mean argument of latitude
  const double d = deg(297.85027 + 445267.11135 * t);   // mean elongation from the Sun
  // Longitude (M&G eq. 3.48), arc-seconds.
  const double dlambda = 22640 * std::sin(l) + 769 * std::sin(2 * l) - 4586 * std::sin(l - 2 * d) +
                         2370 * std::sin(2 * d) - 668 * std::sin(lp) - 412 * std::sin(2 * f) -
                         212 * std::sin(2 * l - 2 * d) - 206 * std::sin(l + lp - 2 * d) +
                         192 * std::sin(l + 2 * d) - 165 * std::sin(lp - 2 * d) + 148 * std::sin(l - lp) -
                         125 * std::sin(d) - 110 * std::sin(l + lp) - 55 * std::sin(2 * f - 2 * d);
  const double lambda = l0 + dlambda * kArcsec;
  // Latitude (M&G eq. 3.49).
  const double beta_arg = f + (dlambda + 412 * std::sin(2 * f) + 541 * std::sin(lp)) * kArcsec;
  const double beta =
      (18520 * std::sin(beta_arg) - 526 * std::sin(f - 2 * d) + 44 * std::sin(l + f - 2 * d) -
       31 * std::sin(-l + f - 2 * d) - 25 * std::sin(-2 * l + f) - 23 * std::sin(lp + f - 2 * d) +
       21 * std::sin(-l + f) + 11 * std::sin(-lp + f - 2 * d)) *
      kArcsec;
  // Distance (M&G eq. 3.50), km.
  const double r_km = 385000 - 20905 * std::cos(l) - 3699 * std::cos(2 * d - l) - 2956 * std::cos(2 * d) -
                      570 * std::cos(2 * l) + 246 * std::cos(2 * l - 2 * d) - 205 * std::cos(lp - 2 * d) -
                      171 * std::cos(l + 2 * d) - 152 * std::cos(l + lp - 2 * d);
  MoonEphemeris m;
  m.ecliptic_longitude_rad = std::fmod(lambda, 2.0 * kPi);
  if (m.ecliptic_longitude_rad < 0) m.ecliptic_longitude_rad += 2.0 * kPi;
  m.ecliptic_latitude_rad = beta;
  m.distance_m = r_km * 1000.0;
  // Ecliptic -> equator of date by the mean obliquity of date (IAU 1976).
  const double eps = (23.43929111 - 0.0130042 * t) * kDegToRad;
  const double xe = m.distance_m * std::cos(beta) * std::cos(lambda);
  const double ye = m.distance_m * std::cos(beta) * std::sin(lambda);
  const double ze = m.distance_m * std::sin(beta);
  m.position_m = {xe, std::cos(eps) * ye - std::sin(eps) * ze, std::sin(eps) * ye + std::cos(eps) * ze};
  return m;
}

}  // namespace swarmsat::sim::orbit
