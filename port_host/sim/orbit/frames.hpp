// Reference frames for the simulator (issue 4; DESIGN.md §6): a small 3-vector,
// GMST, ECI <-> ECEF, WGS-84 geodetic <-> ECEF, and the look angles
// (azimuth, elevation, range) of a satellite from a ground site.
//
// Conventions (docs/rf-channel.md, "Orbits and frames"):
// - ECI is treated as the true-of-date equatorial frame: ECI -> ECEF is one
//   rotation about z by GMST (IAU 1982 expression in UT1, seconds of arc).
//   Precession, nutation and polar motion are ignored (tens of arc-seconds;
//   far below what visibility and link budgets need). UT1 = UTC is assumed.
// - Units: metres, seconds, radians unless a name says _deg; Julian dates.
#pragma once
#include <cmath>

namespace swarmsat::sim::orbit {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3 operator*(Vec3 a, double s) { return s * a; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

// WGS-84.
inline constexpr double kWgs84A = 6378137.0;                 // semi-major axis, m
inline constexpr double kWgs84F = 1.0 / 298.257223563;       // flattening
inline constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
inline constexpr double kEarthRotationRate = 7.2921150e-5;   // rad/s (IERS, sidereal)

inline constexpr double kJdJ2000 = 2451545.0;      // 2000-01-01 12:00 TT (used as UT1 epoch)
inline constexpr double kJdUnixEpoch = 2440587.5;  // 1970-01-01 00:00 UTC

// Julian date of a Unix time (seconds since 1970-01-01 UTC; leap seconds ignored).
inline double julian_date_from_unix(double unix_s) { return kJdUnixEpoch + unix_s / 86400.0; }
// Julian date `t_s` seconds after an epoch given as a Julian date.
inline double julian_date_after(double epoch_jd, double t_s) { return epoch_jd + t_s / 86400.0; }

// Greenwich mean sidereal time, radians in [0, 2π), IAU 1982 (Aoki et al.):
// GMST = 24110.54841 + 8640184.812866 T + 0.093104 T² − 6.2e−6 T³ seconds at
// 0h UT1, plus the Earth's rotation through the day; T in Julian centuries of
// UT1 from J2000. Evaluated in the equivalent one-line form (Vallado eq. 3-47).
double gmst_rad(double jd_ut1);

// ECI (true of date) -> ECEF and back: rotation about z by GMST.
Vec3 eci_to_ecef(Vec3 r_eci, double gmst);
Vec3 ecef_to_eci(Vec3 r_ecef, double gmst);

struct Geodetic {
  double lat_rad = 0;  // geodetic latitude
  double lon_rad = 0;  // east positive
  double alt_m = 0;    // above the WGS-84 ellipsoid
};
Vec3 geodetic_to_ecef(const Geodetic& g);
// Iterative (converges to < 1 mm in a few iterations for |alt| < 10 000 km).
Geodetic ecef_to_geodetic(Vec3 r_ecef);

struct LookAngles {
  double azimuth_rad = 0;    // from north, clockwise (east = +π/2), [0, 2π)
  double elevation_rad = 0;  // above the local (geodetic) horizon
  double range_m = 0;
};
// Look angles of `target_ecef` from the site at geodetic `site` (ECEF via
// geodetic_to_ecef), through the local east-north-up frame.
LookAngles look_angles(const Geodetic& site, Vec3 target_ecef);

// True when the straight segment a-b stays outside a sphere of `radius_m`
// centred at the origin (Earth blockage between two satellites; use the
// Earth's radius plus a grazing margin, e.g. kWgs84A + 100 km).
bool line_of_sight(Vec3 a, Vec3 b, double radius_m);

}  // namespace swarmsat::sim::orbit
