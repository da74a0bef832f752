// A tumbling body for the power model (issue 5, item 1): a constant angular
// velocity from a seeded initial attitude.
//
// Model: rotation about a fixed axis at a constant rate (torque-free spin
// about a principal axis; no nutation, no damping, no magnetic or
// gravity-gradient torques). The axis is fixed both in the body and in ECI,
// so the attitude at t is exact:
//   q(t) = q0 ⊗ exp(½ ω_b t)      (body -> ECI, Hamilton convention)
// where ω_b is the angular velocity in body axes (rad/s). A vector v in body
// axes is v_eci = q v q*.
//
// Seeding: an unset initial attitude is uniform over SO(3) (Shoemake's
// method, Graphics Gems III), an unset spin axis is uniform on the sphere,
// both drawn from splitmix64(seed) so a scenario's seed fixes them on every
// platform. V-R3x's beacons reported rates above 30 deg/s (the gyro field
// saturates near 29.8 deg/s: (255 − 128) × 0.234375).
#pragma once
#include <cstdint>
#include <optional>

#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::power {

using orbit::Vec3;

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};
Quat operator*(const Quat& a, const Quat& b);  // Hamilton product
Quat conjugate(const Quat& q);
Quat normalized(const Quat& q);
// Rotation by `angle_rad` about the unit `axis`.
Quat quat_from_axis_angle(Vec3 axis, double angle_rad);
// q v q* (v as a pure quaternion).
Vec3 rotate(const Quat& q, Vec3 v);

// A deterministic generator (splitmix64) for the seeded draws: the same
// numbers on every platform, unlike std:: distributions.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next();
  double uniform();  // [0, 1), 53 bits
 private:
  uint64_t state_;
};

Quat random_attitude(SplitMix64& rng);  // uniform over SO(3)
Vec3 random_unit_vector(SplitMix64& rng);  // uniform on the sphere

struct AttitudeSpec {
  enum class Mode { tumble, sun_pointing };
  // tumble: constant angular velocity. sun_pointing: +X kept on the Sun
  // exactly (an ideal reference case; the other fields are ignored).
  Mode mode = Mode::tumble;
  double rate_deg_s = 30.0;             // |ω|; 0 = inertially fixed
  std::optional<Vec3> axis_body;        // spin axis in body axes; unset: random
  std::optional<Quat> initial;          // body -> ECI at t = 0; unset: random
};

class TumblingAttitude {
 public:
  TumblingAttitude(const AttitudeSpec& spec, uint64_t seed);

  // Body -> ECI at t seconds after t = 0.
  Quat body_to_eci(double t_s) const;
  // An ECI vector in body axes at t.
  Vec3 eci_to_body(double t_s, Vec3 v_eci) const;

  const Quat& initial() const { return q0_; }
  Vec3 axis_body() const { return axis_; }
  double rate_rad_s() const { return rate_; }

 private:
  Quat q0_;
  Vec3 axis_;    // unit
  double rate_;  // rad/s
};

}  // namespace swarmsat::sim::power
