// The Sun for the simulator's power model (issue 5, item 1): its position in
// ECI at a Julian date, and the Earth's shadow on a satellite.
//
// Sun position: the Astronomical Almanac's low-precision formula ("Low
// precision formulas for the Sun", Astronomical Almanac section C; also
// Meeus, Astronomical Algorithms, ch. 25 for the same series at higher
// order). Stated accuracy 0.01° in right ascension and declination between
// 1950 and 2050; distance to ~1e-4 AU. With n = JD − 2451545.0:
//   L = 280.460° + 0.9856474° n           mean longitude, aberration included
//   g = 357.528° + 0.9856003° n           mean anomaly
//   λ = L + 1.915° sin g + 0.020° sin 2g  ecliptic longitude (β = 0)
//   ε = 23.439° − 0.0000004° n            obliquity of the ecliptic
//   R = 1.00014 − 0.01671 cos g − 0.00014 cos 2g   AU
//   unit vector (equator and equinox of date) = (cos λ, cos ε sin λ, sin ε sin λ)
// The result is in the mean equator and equinox of date, which frames.hpp
// treats as ECI (true of date; the 0.005° nutation difference is ignored).
// The formula is in TT; passing a UTC Julian date (69 s early) moves the Sun
// by 0.0008°, ignored.
//
// Shadow: a spherical Earth of radius kWgs84A (no oblateness, no atmosphere:
// refraction and the atmosphere's extinction near the limb are not modelled)
// and the Sun as a uniform disc (no limb darkening). `eclipse_fraction` is
// the conical model: the fraction of the Sun's disc hidden by the Earth's
// disc as seen from the satellite (Montenbruck & Gill, Satellite Orbits,
// §3.4.2): 0 in sunlight, 1 in the umbra, in between in the penumbra (about
// 8 s on each side of a 525 km orbit's eclipse). `eclipse_fraction_cylindrical`
// is the simpler cylindrical shadow (0 or 1), kept for comparison.
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

inline constexpr double kAstronomicalUnit = 1.495978707e11;  // m (IAU 2012)
inline constexpr double kSunRadius = 6.957e8;                // m (IAU 2015 nominal)

struct SunEphemeris {
  Vec3 direction;         // unit vector Earth -> Sun, ECI (equator and equinox of date)
  double distance_m = 0;  // Earth-Sun distance
  double right_ascension_rad = 0;  // [0, 2π)
  double declination_rad = 0;
  double ecliptic_longitude_rad = 0;  // λ, [0, 2π)
};

// The Almanac formula above at a Julian date.
SunEphemeris sun_ephemeris(double jd);
// The Sun's unit direction in ECI.
inline Vec3 sun_direction_eci(double jd) { return sun_ephemeris(jd).direction; }
// The Sun's position in ECI, metres (direction × distance): what the
// eclipse functions take.
inline Vec3 sun_position_eci(double jd) {
  const SunEphemeris s = sun_ephemeris(jd);
  return s.distance_m * s.direction;
}

// The fraction of the Sun's disc hidden by the Earth as seen from `sat_eci`
// (metres), given the Sun's position `sun_eci` in metres (sun_position_eci).
// 0 = sunlit, 1 = umbra. A point inside the Earth gets 1.
double eclipse_fraction(Vec3 sat_eci, Vec3 sun_eci);
// Cylindrical shadow of radius kWgs84A behind the Earth: 1 or 0. `sun_eci`
// may be a position or a direction (only its direction is used).
double eclipse_fraction_cylindrical(Vec3 sat_eci, Vec3 sun_eci);

// The beta angle: the Sun's elevation above an orbit's plane, from the
// orbit's position and velocity, radians in [−π/2, π/2].
double beta_angle_rad(Vec3 r_eci, Vec3 v_eci, Vec3 sun_dir_eci);

}  // namespace swarmsat::sim::orbit
