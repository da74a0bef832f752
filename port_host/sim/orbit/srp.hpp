// Solar radiation pressure with the Earth's shadow for the simulator's truth
// orbits (issue 6, item 2; thesis digest §1.5).
//
// a = ν·P_⊙·(AU/d)²·C_R·(A/m)·û, with û the unit vector Sun → satellite (the
// corrected direction of digest §9.4), d the Sun-satellite distance, P_⊙ the
// thesis' 1367 W/m² over c = 4.559821181358738e-6 N/m² at 1 AU (digest
// §10.1), and ν the fraction of the Sun's disc visible: 1 sunlit, 0 in the
// umbra. Cannonball model: a constant area facing the Sun (no attitude), no
// Earth albedo or infrared.
//
// Shadow (sun.hpp): kConical (default) is the fraction of the solar disc
// hidden by a spherical Earth (penumbra ~8 s each side at 525 km), which
// keeps the force continuous and spares the adaptive integrator the step
// collapse the thesis saw at the on/off switch (digest §2, §10.11);
// kCylindrical is the thesis' shadow (no penumbra); kNone never shadows.
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

inline constexpr double kSpeedOfLight = 299792458.0;                        // m/s
inline constexpr double kSolarFlux1Au = 1367.0;                             // W/m² (thesis)
inline constexpr double kSolarPressure1Au = kSolarFlux1Au / kSpeedOfLight;  // N/m²

enum class ShadowModel { kNone, kCylindrical, kConical };

// Fraction of the Sun's disc visible from `r_eci` (m), Sun position `sun_eci` (m).
double sunlit_fraction(Vec3 r_eci, Vec3 sun_eci, ShadowModel model);

// SRP acceleration, m/s², for C_R·A/m in m²/kg.
Vec3 srp_accel(Vec3 r_eci, Vec3 sun_eci, double cr_area_over_mass, ShadowModel model);

}  // namespace swarmsat::sim::orbit
