#include "port_host/sim/orbit/third_body.hpp"

namespace swarmsat::sim::orbit {

Vec3 third_body_accel(Vec3 r, Vec3 rb, double mu) {
  const Vec3 d = rb - r;
  const double dn = norm(d), bn = norm(rb);
  return mu * ((1.0 / (dn * dn * dn)) * d - (1.0 / (bn * bn * bn)) * rb);
}

}  // namespace swarmsat::sim::orbit
