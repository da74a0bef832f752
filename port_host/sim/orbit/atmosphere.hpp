// Atmospheric density and drag for the simulator's truth orbits (issue 6,
// item 2; thesis digest §1.4).
//
// Two density models:
// - kExponential: the thesis' piecewise exponential table (its Table 4, from
//   Vallado, Fundamentals of Astrodynamics and Applications, Table 8-4),
//   ρ = ρ0·exp(−(h − h0)/H) with h the height above a spherical Earth of
//   radius kWgs84A. The 130 km base density is Vallado's 8.484e-9 kg/m³, not
//   the thesis' misprinted 8.383e-9 (digest §9.10), so the bands join within
//   0.15 %. Static: no Sun, no solar activity.
// - kHarrisPriester: the modified Harris-Priester model (Montenbruck & Gill,
//   Satellite Orbits, 2000, §3.5.2, Table 3.8: minimum/maximum densities
//   100-1000 km for mean solar activity), with the diurnal bulge: its apex
//   30° east of the sub-solar point, ρ = ρ_min + (ρ_max − ρ_min)·cos^n(ψ/2),
//   n = 2 for low inclinations, 6 for polar orbits (the default here, for
//   the 97.5° SSOs of the reference missions). Height above the WGS-84
//   ellipsoid. The table is for mean solar activity (F10.7 ≈ 150): the
//   dependence on the solar flux and on geomagnetic activity is NOT modelled
//   (the other Harris-Priester flux tables are not in M&G); above 1000 km
//   the density is 0, below 100 km the exponential table takes over.
//
// Drag: a = −½·B·ρ·|v_rel|·v_rel with B = c_D·A/m (m²/kg) and a co-rotating
// atmosphere, v_rel = v − ω_E × r (no winds), ω_E = kEarthRotationRate about
// the ECI z axis (the frame's spin axis, frames.hpp).
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

enum class AtmosphereModel { kExponential, kHarrisPriester };

// The thesis/Vallado table at a height above the spherical Earth, kg/m³.
// Below 0 km the 0 km band, above 1000 km the 1000 km band continues.
double exponential_density(double height_m);

// Harris-Priester density at an ECI position (m) with the Sun's position or
// direction in ECI (only its direction is used) and the cosine exponent n.
double harris_priester_density(Vec3 r_eci, Vec3 sun_eci, int n = 6);
// The same with the height above the ellipsoid given (skips the geodetic
// conversion when the caller has it).
double harris_priester_density(Vec3 r_eci, double height_m, Vec3 sun_eci, int n);

// Drag acceleration in ECI, m/s², for density `rho` (kg/m³) and B = c_D·A/m.
Vec3 drag_accel(Vec3 r_eci, Vec3 v_eci, double rho, double cd_area_over_mass);

}  // namespace swarmsat::sim::orbit
