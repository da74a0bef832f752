// The Moon's position for the simulator's truth orbits (issue 6, item 2): an
// analytical low-precision lunar theory, Montenbruck & Gill, Satellite Orbits
// (2000), §3.3.2 (after Brown's theory as abridged in the Astronomical
// Almanac): the mean elements L0, l, l', F, D, then longitude and latitude
// from the largest periodic terms and the distance from nine terms. Stated
// accuracy: several arc-minutes in longitude and latitude, ~500 km in distance
// (a relative 1e-3 of the lunar tidal acceleration: ~1e-9 m/s² at LEO).
//
// Frame: mean ecliptic and equinox of date, then rotated by the obliquity of
// date into the mean equator and equinox of date, the frame sun.hpp and
// frames.hpp use for ECI (so the precession term M&G add to L0 to refer to
// J2000 is left out). Time: the series is in TT; a UTC Julian date (69 s
// early) moves the Moon by 0.01°, ignored like in sun.hpp.
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

struct MoonEphemeris {
  Vec3 position_m;                    // geocentric, ECI (mean equator and equinox of date)
  double ecliptic_longitude_rad = 0;  // [0, 2π), mean equinox of date
  double ecliptic_latitude_rad = 0;
  double distance_m = 0;
};

MoonEphemeris moon_ephemeris(double jd);
inline Vec3 moon_position_eci(double jd) { return moon_ephemeris(jd).position_m; }

}  // namespace swarmsat::sim::orbit
