#include "port_host/sim/orbit/atmosphere.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace swarmsat::sim::orbit {
namespace {

struct ExpBand {
  double h0_km, rho0, scale_km;
};
// Thesis Table 4 (Vallado Table 8-4), 130 km fixed (digest §9.10).
constexpr ExpBand kExpTable[] = {
    {0, 1.225, 7.249},        {25, 3.899e-2, 6.349},    {30, 1.774e-2, 6.682},    {40, 3.972e-3, 7.554},
    {50, 1.057e-3, 8.382},    {60, 3.206e-4, 7.714},    {70, 8.770e-5, 6.549},    {80, 1.905e-5, 5.799},
    {90, 3.396e-6, 5.382},    {100, 5.297e-7, 5.877},   {110, 9.661e-8, 7.263},   {120, 2.438e-8, 9.473},
    {130, 8.484e-9, 12.636},  {140, 3.845e-9, 16.149},  {150, 2.070e-9, 22.523},  {180, 5.464e-10, 29.740},
    {200, 2.789e-10, 37.105}, {250, 7.248e-11, 45.546}, {300, 2.418e-11, 53.628}, {350, 9.518e-12, 53.298},
    {400, 3.725e-12, 58.515}, {450, 1.585e-12, 60.828}, {500, 6.967e-13, 63.822}, {600, 1.454e-13, 71.835},
    {700, 3.614e-14, 88.667}, {800, 1.170e-14, 124.64}, {900, 5.245e-15, 181.05}, {1000, 3.019e-15, 268.00},
};

struct HpRow {
  double h_km, rho_min, rho_max;
};
// Montenbruck & Gill Table 3.8 (mean solar activity), kg/m³.
constexpr HpRow kHpTable[] = {
    {100, 4.974e-07, 4.974e-07}, {120, 2.490e-08, 2.490e-08},  {130, 8.377e-09, 8.710e-09},
    {140, 3.899e-09, 4.059e-09}, {150, 2.122e-09, 2.215e-09},  {160, 1.263e-09, 1.344e-09},
    {170, 8.008e-10, 8.758e-10}, {180, 5.283e-10, 6.010e-10},  {190, 3.617e-10, 4.297e-10},
    {200, 2.557e-10, 3.162e-10}, {210, 1.839e-10, 2.396e-10},  {220, 1.341e-10, 1.853e-10},
    {230, 9.949e-11, 1.455e-10}, {240, 7.488e-11, 1.157e-10},  {250, 5.709e-11, 9.308e-11},
    {260, 4.403e-11, 7.555e-11}, {270, 3.430e-11, 6.182e-11},  {280, 2.697e-11, 5.095e-11},
    {290, 2.139e-11, 4.226e-11}, {300, 1.708e-11, 3.526e-11},  {320, 1.099e-11, 2.511e-11},
    {340, 7.214e-12, 1.819e-11}, {360, 4.824e-12, 1.337e-11},  {380, 3.274e-12, 9.955e-12},
    {400, 2.249e-12, 7.492e-12}, {420, 1.558e-12, 5.684e-12},  {440, 1.091e-12, 4.355e-12},
    {460, 7.701e-13, 3.362e-12}, {480, 5.474e-13, 2.612e-12},  {500, 3.916e-13, 2.042e-12},
    {520, 2.819e-13, 1.605e-12}, {540, 2.042e-13, 1.267e-12},  {560, 1.488e-13, 1.005e-12},
    {580, 1.092e-13, 7.997e-13}, {600, 8.070e-14, 6.390e-13},  {620, 6.012e-14, 5.123e-13},
    {640, 4.519e-14, 4.121e-13}, {660, 3.430e-14, 3.325e-13},  {680, 2.632e-14, 2.691e-13},
    {700, 2.043e-14, 2.185e-13}, {720, 1.607e-14, 1.779e-13},  {740, 1.281e-14, 1.452e-13},
    {760, 1.036e-14, 1.190e-13}, {780, 8.496e-15, 9.776e-14},  {800, 7.069e-15, 8.059e-14},
    {840, 4.680e-15, 5.741e-14}, {880, 3.200e-15, 4.210e-14},  {920, 2.210e-15, 3.130e-14},
    {960, 1.560e-15, 2.360e-14}, {1000, 1.150e-15, 1.810e-14},
};

constexpr double kHpBulgeLagRad = 30.0 * kDegToRad;  // apex east of the sub-solar point

}  // namespace

double exponential_density(double height_m) {
  const double h_km = height_m / 1000.0;
  const ExpBand* b = &kExpTable[0];
  for (const ExpBand& e : kExpTable)
    if (h_km >= e.h0_km) b = &e;
  return b->rho0 * std::exp(-(h_km - b->h0_km) / b->scale_km);
}

double harris_priester_density(Vec3 r_eci, double height_m, Vec3 sun_eci, int n) {
  const double h_km = height_m / 1000.0;
  constexpr size_t kRows = std::size(kHpTable);
  if (h_km >= kHpTable[kRows - 1].h_km) return 0.0;
  if (h_km < kHpTable[0].h_km) return exponential_density(height_m);
  size_t i = 0;
  while (i + 2 < kRows && h_km >= kHpTable[i + 1].h_km) ++i;
  const HpRow& lo = kHpTable[i];
  const HpRow& hi = kHpTable[i + 1];
  // Exponential interpolation between the rows (M&G eq. 3.100).
  const double dh = h_km - lo.h_km, span = hi.h_km - lo.h_km;
  const double rho_min = lo.rho_min * std::pow(hi.rho_min / lo.rho_min, dh / span);
  const double rho_max = lo.rho_max * std::pow(hi.rho_max / lo.rho_max, dh / span);
  // Bulge apex: the Sun's declination, its right ascension + 30°.
  const double sn = norm(sun_eci), rn = norm(r_eci);
  if (sn <= 0 || rn <= 0) return rho_min;
  const double ra = std::atan2(sun_eci.y, sun_eci.x) + kHpBulgeLagRad;
  const double dec = std::asin(std::clamp(sun_eci.z / sn, -1.0, 1.0));
  const Vec3 apex{std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec)};
  const double cos_psi = std::clamp(dot(r_eci, apex) / rn, -1.0, 1.0);
  // cos^n(ψ/2) = ((1 + cos ψ)/2)^(n/2).
  const double bulge = std::pow(0.5 * (1.0 + cos_psi), 0.5 * n);
  return rho_min + (rho_max - rho_min) * bulge;
}

double harris_priester_density(Vec3 r_eci, Vec3 sun_eci, int n) {
  // The geodetic height does not depend on the longitude, so the ECI
  // position stands in for the ECEF one.
  return harris_priester_density(r_eci, ecef_to_geodetic(r_eci).alt_m, sun_eci, n);
}

Vec3 drag_accel(Vec3 r, Vec3 v, double rho, double cd_area_over_mass) {
  const Vec3 v_rel = v - cross(Vec3{0, 0, kEarthRotationRate}, r);
  const double k = -0.5 * cd_area_over_mass * rho * norm(v_rel);
  return k * v_rel;
}

}  // namespace swarmsat::sim::orbit
