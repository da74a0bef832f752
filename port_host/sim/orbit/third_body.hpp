// Third-body point masses (the Sun and the Moon) for the simulator's truth
// orbits (issue 6, item 2; thesis digest §1.6, with μ_b on both terms as in
// erratum §9.3):
//   a = μ_b·[(r_b − r)/|r_b − r|³ − r_b/|r_b|³]
// the direct pull minus the indirect term (the body's pull on the Earth,
// since the frame is geocentric). Positions from the analytical ephemerides
// sun.hpp (Astronomical Almanac low-precision Sun) and moon.hpp (M&G
// low-precision Moon), both in ECI of date.
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

inline constexpr double kMuSun = 1.32712440018e20;  // m³/s² (IERS 2010 / DE405)
inline constexpr double kMuMoon = 4.9028000e12;     // m³/s² (DE405: 4902.800 km³/s²)

// Acceleration on a satellite at `r_eci` by a body of GM `mu_body` at `r_body_eci` (m).
Vec3 third_body_accel(Vec3 r_eci, Vec3 r_body_eci, double mu_body);

}  // namespace swarmsat::sim::orbit
