// Atmospheric density for the on-board drag term: the piecewise exponential
// model of Vallado's table (the Browne thesis' Table 4), with the 130 km
// base density corrected to 8.484e-9 kg/m^3 (the digest's §9.10: the bands
// then join within 0.15 %). Altitude above a spherical Earth.
#pragma once

namespace swarmsat::nav {

// kg/m^3 at altitude h_m (metres); below 0 m as at sea level, above
// 1000 km the last band continues. In S (float on board: the density is
// only known to tens of percent anyway).
template <class S>
S exponential_density(S h_m);

extern template float exponential_density<float>(float);
extern template double exponential_density<double>(double);

}  // namespace swarmsat::nav
