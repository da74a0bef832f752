// Same-model truth for the navigation tests: one classical RK4 step of 1 s
// (or dt) through the on-board force model with every term evaluated at
// every stage, in double (the Browne thesis' T1 case; not the filter's own
// split of central gravity per stage and perturbations once per step).
#pragma once
#include "firmware/nav/force_model.hpp"
#include "firmware/nav/vec3.hpp"

namespace swarmsat::test {

inline void same_model_rk4_step(nav::Vec3& r, nav::Vec3& v, const nav::ForceParams& p, const nav::ForceEnv& env,
                                double dt = 1.0) {
  using nav::Vec3;
  auto acc = [&](const Vec3& rr, const Vec3& vv) { return nav::acceleration(rr, vv, p, env).total; };
  const double h = dt / 2;
  const Vec3 k1r = v, k1v = acc(r, v);
  const Vec3 k2r = v + k1v * h, k2v = acc(r + k1r * h, v + k1v * h);
  const Vec3 k3r = v + k2v * h, k3v = acc(r + k2r * h, v + k2v * h);
  const Vec3 k4r = v + k3v * dt, k4v = acc(r + k3r * dt, v + k3v * dt);
  r += (k1r + k2r * 2.0 + k3r * 2.0 + k4r) * (dt / 6);
  v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6);
}

}  // namespace swarmsat::test
