// The on-board force model (issue 6 item 4; the Browne thesis' final model,
// §1.7 of the digest, with its errata §9 applied): two-body, J2, drag with a
// co-rotating exponential atmosphere, solar radiation pressure off in a
// cylindrical Earth shadow, and the Sun and Moon as point masses with the
// indirect term. Double precision throughout: it works on absolute
// positions (DESIGN.md §8). docs/navigation.md.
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

// The acceleration and what the filter needs of it: the drag and SRP
// accelerations per unit of their parameter (d a / d B, d a / d C_srp).
struct Acceleration {
  Vec3 total;
  Vec3 per_drag_b;
  Vec3 per_srp_c;
  bool sunlit = true;
};

Acceleration acceleration(const Vec3& r, const Vec3& v, const ForceParams& p, const ForceEnv& env,
                          const ForceTerms& terms = {});

// True when r (inertial, m) is outside the Earth's cylindrical shadow.
bool sunlit(const Vec3& r, const Vec3& sun);

}  // namespace swarmsat::nav
