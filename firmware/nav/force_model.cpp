#include "firmware/nav/force_model.hpp"

#include <cmath>

#include "firmware/nav/atmosphere.hpp"
#include "firmware/nav/constants.hpp"

namespace swarmsat::nav {
namespace {

// mu_b [ (r_b - r)/|r_b - r|^3 - r_b/|r_b|^3 ] (the digest's §1.6 with §9.3).
// In float the two terms (~6e-3 m/s^2 for the Sun) cancel to ~5e-7 m/s^2
// with ~4e-10 of rounding: 1e-3 of the tidal term, harmless.
template <class S>
V3<S> third_body(const V3<S>& r, const V3<S>& rb, S mu) {
  const V3<S> d = rb - r;
  const S dn = norm(d), bn = norm(rb);
  return (d * (S{1} / (dn * dn * dn)) - rb * (S{1} / (bn * bn * bn))) * mu;
}

}  // namespace

template <class S>
bool sunlit(const V3<S>& r, const V3<S>& sun) {
  const V3<S> u = sun * (S{1} / norm(sun));
  const S along = dot(r, u);
  if (along >= 0) return true;  // on the Sun's side of the Earth
  const V3<S> perp = r - u * along;
  return dot(perp, perp) > static_cast<S>(kEarthRadius * kEarthRadius);
}

template <class S>
V3<S> central_gravity(const V3<S>& r, bool j2) {
  const S r2 = dot(r, r);
  const S rn = std::sqrt(r2);
  const S inv_r3 = S{1} / (r2 * rn);
  V3<S> a = r * (static_cast<S>(-kMuEarth) * inv_r3);
  if (j2) {
    const S z2 = r.z * r.z / r2;
    const S k = static_cast<S>(-1.5 * kJ2 * kMuEarth * kEarthRadius * kEarthRadius) * inv_r3 / r2;
    a += V3<S>{k * r.x * (1 - 5 * z2), k * r.y * (1 - 5 * z2), k * r.z * (3 - 5 * z2)};
  }
  return a;
}

template <class S>
Perturbation<S> perturbations(const V3<S>& r, const V3<S>& v, const ForceParams& p, const ForceEnv& env,
                              const ForceTerms& terms) {
  Perturbation<S> out;
  V3<S> a{};
  if (terms.drag) {
    // Co-rotating atmosphere: v_rel = v - w x r.
    const S w = static_cast<S>(kEarthRate);
    const V3<S> vrel{v.x + w * r.y, v.y - w * r.x, v.z};
    const S rho = exponential_density<S>(norm(r) - static_cast<S>(kEarthRadius));
    out.per_drag_b = vrel * (S{-0.5} * rho * norm(vrel));
    a += out.per_drag_b * static_cast<S>(p.drag_b);
  }
  const V3<S> sun = env.sun.as<S>();
  if (terms.srp || terms.third_bodies) out.sunlit = sunlit(r, sun);
  if (terms.srp && out.sunlit) {
    // Away from the Sun: a = C_srp * unit(r - r_sun) (the digest's §9.4).
    const V3<S> d = r - sun;
    out.per_srp_c = d * (S{1} / norm(d));
    a += out.per_srp_c * static_cast<S>(p.srp_c);
  }
  if (terms.third_bodies) {
    a += third_body(r, sun, static_cast<S>(kMuSun));
    a += third_body(r, env.moon.as<S>(), static_cast<S>(kMuMoon));
  }
  out.total = a;
  return out;
}

Acceleration acceleration(const Vec3& r, const Vec3& v, const ForceParams& p, const ForceEnv& env,
                          const ForceTerms& terms) {
  const Perturbation<double> q = perturbations<double>(r, v, p, env, terms);
  return {central_gravity<double>(r, terms.j2) + q.total, q.per_drag_b, q.per_srp_c, q.sunlit};
}

template V3<float> central_gravity<float>(const V3<float>&, bool);
template V3<double> central_gravity<double>(const V3<double>&, bool);
template Perturbation<float> perturbations<float>(const V3<float>&, const V3<float>&, const ForceParams&,
                                                 const ForceEnv&, const ForceTerms&);
template Perturbation<double> perturbations<double>(const V3<double>&, const V3<double>&, const ForceParams&,
                                                   const ForceEnv&, const ForceTerms&);
template bool sunlit<float>(const V3<float>&, const V3<float>&);
template bool sunlit<double>(const V3<double>&, const V3<double>&);

}  // namespace swarmsat::nav
