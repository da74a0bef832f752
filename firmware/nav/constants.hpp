// Constants of the on-board orbit model (docs/navigation.md lists their
// sources). SI units: m, s, kg.
#pragma once

namespace swarmsat::nav {

inline constexpr double kMuEarth = 3.986004418e14;   // m^3/s^2 (WGS-84 / EGM96)
inline constexpr double kEarthRadius = 6378136.3;    // m (the thesis digest's suggestion, EGM96)
inline constexpr double kJ2 = 1.082635666551098e-3;  // thesis Table 10 (JPL field), see the digest §9.9
inline constexpr double kEarthRate = 7.292115e-5;    // rad/s
inline constexpr double kMuSun = 1.32712428e20;      // m^3/s^2 (thesis Table 5)
inline constexpr double kMuMoon = 4.902799e12;       // m^3/s^2 (thesis Table 5)
inline constexpr double kSolarPressure = 4.559821181358738e-6;  // N/m^2: 1367 W/m^2 / c
inline constexpr double kAu = 1.495978707e11;        // m
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kJ2000Jd = 2451545.0;        // 2000-01-01T12:00 TT (used as UTC here)
inline constexpr double kGpsEpochJd = 2444244.5;     // 1980-01-06T00:00 UTC

}  // namespace swarmsat::nav
