// Time and frames for the on-board orbit model (docs/navigation.md): GPS
// time to a Julian date, Greenwich mean sidereal time, and the rotation
// between the Earth-fixed frame the receiver reports in and the inertial
// frame the filter integrates in. The inertial frame is the Earth's
// equator and the mean equinox of date rotated by GMST only: no
// precession, nutation or polar motion (they change the two frames
// together by far less than a GPS fix's noise over a filter's memory).
#pragma once
#include <cstdint>

#include "firmware/nav/vec3.hpp"

namespace swarmsat::nav {

// GPS - UTC in seconds (18 since 2017-01-01; a parameter so a later leap
// second is a configuration change).
inline constexpr int kGpsUtcLeapSeconds = 18;

// Julian date (UTC) of a GPS week and time of week.
double julian_date_of_gps(uint32_t week, double tow_s, int leap_s = kGpsUtcLeapSeconds);
// GMST in radians, [0, 2 pi), from a Julian date (UT1 ~ UTC; IAU 1982 series).
double gmst_rad(double jd);

// Earth-fixed to inertial at sidereal angle theta, and back. Velocities
// carry the Earth's rotation: v_i = R (v_e + w x r_e).
void ecef_to_eci(double theta, const Vec3& r_e, const Vec3& v_e, Vec3& r_i, Vec3& v_i);
void eci_to_ecef(double theta, const Vec3& r_i, const Vec3& v_i, Vec3& r_e, Vec3& v_e);

}  // namespace swarmsat::nav
