// The on-board force model (issue 6 item 4; the Browne thesis' final model,
// §1.7 of the digest, with its errata §9 applied): two-body, J2, drag with a
// co-rotating exponential atmosphere, solar radiation pressure off in a
// cylindrical Earth shadow, and the Sun and Moon as point masses with the
// indirect term. docs/navigation.md.
//
// Split for the integrator: central_gravity() (two-body + J2, the fast part,
// evaluated at every Runge-Kutta stage) and perturbations() (drag, SRP,
// third bodies: ~1e-5 of it and slowly varying, evaluated once per step).
// Templated on the scalar: float on the Cortex-M4F's FPU (an acceleration
// needs only ~1e-7 relative accuracy over a 1 s step; the position it is
// evaluated at may be rounded to float's 0.5 m), double for the oracle and
// for truth. The absolute state stays double in the filter either way.
#pragma once
#include "firmware/nav/vec3.hpp"

namespace swarmsat::nav {

// The estimated parameters.
struct ForceParams {
  double drag_b = 0.0;  // B = c_D A / m, m^2/kg
  double srp_c = 0.0;   // C_srp = p_SR c_R A / m, m/s^2 (N/kg)
};

// What changes slowly along the orbit: the Sun and Moon (geocentric,
// inertial, m), refreshed by the caller (every minute is plenty).
struct ForceEnv {
  Vec3 sun;
  Vec3 moon;
};

struct ForceTerms {
  bool j2 = true;
  bool drag = true;
  bool srp = true;
  bool third_bodies = true;
};

template <class S>
struct Perturbation {
  V3<S> total;       // drag + SRP + third bodies with the given parameters
  V3<S> per_drag_b;  // d a / d B
  V3<S> per_srp_c;   // d a / d C_srp
  bool sunlit = true;
};

// Two-body + J2 (when j2) at r (inertial, m).
template <class S>
V3<S> central_gravity(const V3<S>& r, bool j2);

template <class S>
Perturbation<S> perturbations(const V3<S>& r, const V3<S>& v, const ForceParams& p, const ForceEnv& env,
                              const ForceTerms& terms);

// The whole acceleration in double (truth, tests).
struct Acceleration {
  Vec3 total;
  Vec3 per_drag_b;
  Vec3 per_srp_c;
  bool sunlit = true;
};
Acceleration acceleration(const Vec3& r, const Vec3& v, const ForceParams& p, const ForceEnv& env,
                          const ForceTerms& terms = {});

// True when r (inertial, m) is outside the Earth's cylindrical shadow.
template <class S>
bool sunlit(const V3<S>& r, const V3<S>& sun);

extern template V3<float> central_gravity<float>(const V3<float>&, bool);
extern template V3<double> central_gravity<double>(const V3<double>&, bool);
extern template Perturbation<float> perturbations<float>(const V3<float>&, const V3<float>&, const ForceParams&,
                                                        const ForceEnv&, const ForceTerms&);
extern template Perturbation<double> perturbations<double>(const V3<double>&, const V3<double>&,
                                                          const ForceParams&, const ForceEnv&, const ForceTerms&);
extern template bool sunlit<float>(const V3<float>&, const V3<float>&);
extern template bool sunlit<double>(const V3<double>&, const V3<double>&);

}  // namespace swarmsat::nav
