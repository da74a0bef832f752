#include "firmware/nav/force_model.hpp"

#include <cmath>

#include "firmware/nav/atmosphere.hpp"
#include "firmware/nav/constants.hpp"

namespace swarmsat::nav {
namespace {

// mu_b [ (r_b - r)/|r_b - r|^3 - r_b/|r_b|^3 ] (the digest's §1.6 with §9.3).
Vec3 third_body(const Vec3& r, const Vec3& rb, double mu) {
  const Vec3 d = rb - r;
  const double dn = norm(d), bn = norm(rb);
  return (d * (1.0 / (dn * dn * dn)) - rb * (1.0 / (bn * bn * bn))) * mu;
}

}  // namespace

bool sunlit(const Vec3& r, const Vec3& sun) {
  const double sn = norm(sun);
  const Vec3 u = sun * (1.0 / sn);
  const double along = dot(r, u);
  if (along >= 0) return true;  // on the Sun's side of the Earth
  const Vec3 perp = r - u * along;
  return dot(perp, perp) > kEarthRadius * kEarthRadius;
}

Acceleration acceleration(const Vec3& r, const Vec3& v, const ForceParams& p, const ForceEnv& env,
                          const ForceTerms& terms) {
  Acceleration out;
  const double r2 = dot(r, r);
  const double rn = std::sqrt(r2);
  const double inv_r3 = 1.0 / (r2 * rn);
  Vec3 a = r * (-kMuEarth * inv_r3);
  if (terms.j2) {
    const double z2 = r.z * r.z / r2;
    const double k = -1.5 * kJ2 * kMuEarth * kEarthRadius * kEarthRadius * inv_r3 / r2;
    a += Vec3{k * r.x * (1 - 5 * z2), k * r.y * (1 - 5 * z2), k * r.z * (3 - 5 * z2)};
  }
  if (terms.drag) {
    // Co-rotating atmosphere: v_rel = v - w x r.
    const Vec3 vrel{v.x + kEarthRate * r.y, v.y - kEarthRate * r.x, v.z};
    const double rho = exponential_density(rn - kEarthRadius);
    out.per_drag_b = vrel * (-0.5 * rho * norm(vrel));
    a += out.per_drag_b * p.drag_b;
  }
  if (terms.srp || terms.third_bodies) out.sunlit = sunlit(r, env.sun);
  if (terms.srp && out.sunlit) {
    // Away from the Sun: a = C_srp * unit(r - r_sun) (the digest's §9.4).
    const Vec3 d = r - env.sun;
    out.per_srp_c = d * (1.0 / norm(d));
    a += out.per_srp_c * p.srp_c;
  }
  if (terms.third_bodies) {
    a += third_body(r, env.sun, kMuSun);
    a += third_body(r, env.moon, kMuMoon);
  }
  out.total = a;
  return out;
}

}  // namespace swarmsat::nav
