#include "port_host/sim/orbit/srp.hpp"

#include "port_host/sim/orbit/sun.hpp"

namespace swarmsat::sim::orbit {

double sunlit_fraction(Vec3 r, Vec3 sun, ShadowModel model) {
  switch (model) {
    case ShadowModel::kNone:
      return 1.0;
    case ShadowModel::kCylindrical:
      return 1.0 - eclipse_fraction_cylindrical(r, sun);
    case ShadowModel::kConical:
      break;
  }
  return 1.0 - eclipse_fraction(r, sun);
}

Vec3 srp_accel(Vec3 r, Vec3 sun, double cr_area_over_mass, ShadowModel model) {
  const double nu = sunlit_fraction(r, sun, model);
  if (nu <= 0.0) return {};
  const Vec3 u = r - sun;  // Sun -> satellite
  const double d = norm(u);
  const double au_over_d = kAstronomicalUnit / d;
  const double k = nu * kSolarPressure1Au * au_over_d * au_over_d * cr_area_over_mass / d;
  return k * u;
}

}  // namespace swarmsat::sim::orbit
