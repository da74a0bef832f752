// The Sun and the Moon for the on-board force model (third bodies, SRP,
// eclipse): low-precision analytical series, good to ~0.01 deg for the Sun
// (the Astronomical Almanac's) and ~0.1 deg / ~500 km for the Moon
// (Montenbruck & Gill, Satellite Orbits, 3.3.2): their accelerations on a
// LEO satellite are ~6e-7 m/s^2, so these errors weigh ~1e-9 m/s^2. Geocentric,
// equatorial, metres. docs/navigation.md.
#pragma once
#include "firmware/nav/vec3.hpp"

namespace swarmsat::nav {

Vec3 sun_position(double jd);
Vec3 moon_position(double jd);

}  // namespace swarmsat::nav
