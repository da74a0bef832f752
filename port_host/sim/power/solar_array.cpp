#include "port_host/sim/power/solar_array.hpp"

#include <algorithm>

#include "port_host/sim/orbit/sun.hpp"

namespace swarmsat::sim::power {

Vec3 SolarArray::face_normal(int face) {
  switch (face) {
    case 0: return {1, 0, 0};
    case 1: return {-1, 0, 0};
    case 2: return {0, 1, 0};
    case 3: return {0, -1, 0};
    case 4: return {0, 0, 1};
    default: return {0, 0, -1};
  }
}

const char* SolarArray::face_name(int face) {
  static const char* const names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return names[std::clamp(face, 0, 5)];
}

double SolarArray::irradiance_w_m2(double sun_distance_m) const {
  if (!spec_.scale_with_sun_distance || sun_distance_m <= 0) return spec_.solar_constant_w_m2;
  const double au = orbit::kAstronomicalUnit / sun_distance_m;
  return spec_.solar_constant_w_m2 * au * au;
}

double SolarArray::face_power_w(int face, Vec3 sun_body, double sun_distance_m) const {
  const double n = orbit::norm(sun_body);
  if (n <= 0 || face < 0 || face > 5) return 0.0;
  const double cos_theta = orbit::dot(face_normal(face), sun_body) / n;
  if (cos_theta <= 0) return 0.0;
  const FaceSpec& f = spec_.faces[static_cast<size_t>(face)];
  return irradiance_w_m2(sun_distance_m) * f.area_cm2 * 1e-4 * f.efficiency * cos_theta;
}

double SolarArray::cell_power_w(Vec3 sun_body, double eclipse, double sun_distance_m) const {
  const double lit = 1.0 - std::clamp(eclipse, 0.0, 1.0);
  if (lit <= 0) return 0.0;
  double p = 0;
  for (int i = 0; i < 6; ++i) p += face_power_w(i, sun_body, sun_distance_m);
  return lit * p;
}

double SolarArray::output_power_w(Vec3 sun_body, double eclipse, double sun_distance_m) const {
  return cell_power_w(sun_body, eclipse, sun_distance_m) * spec_.mppt_efficiency * spec_.derate;
}

}  // namespace swarmsat::sim::power
