#include "port_host/sim/power/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::power {

Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

Quat normalized(const Quat& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (n <= 0) return {};
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Quat quat_from_axis_angle(Vec3 axis, double angle) {
  const double n = orbit::norm(axis);
  if (n <= 0) return {};
  const double s = std::sin(0.5 * angle) / n;
  return {std::cos(0.5 * angle), axis.x * s, axis.y * s, axis.z * s};
}

Vec3 rotate(const Quat& q, Vec3 v) {
  // v' = v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z): the expanded q v q*.
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0 * orbit::cross(u, v);
  return v + q.w * t + orbit::cross(u, t);
}

uint64_t SplitMix64::next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

Quat random_attitude(SplitMix64& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * orbit::kPi * u2, t3 = 2.0 * orbit::kPi * u3;
  return normalized({b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)});
}

Vec3 random_unit_vector(SplitMix64& rng) {
  const double z = 2.0 * rng.uniform() - 1.0;
  const double phi = 2.0 * orbit::kPi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

TumblingAttitude::TumblingAttitude(const AttitudeSpec& spec, uint64_t seed) {
  // Fixed draw order (attitude, then axis) so that setting one of them does
  // not change the other's draw.
  SplitMix64 rng(seed ^ 0xA771'7DE5'0000'0001ull);
  const Quat q_draw = random_attitude(rng);
  const Vec3 axis_draw = random_unit_vector(rng);
  q0_ = spec.initial ? normalized(*spec.initial) : q_draw;
  axis_ = axis_draw;
  if (spec.axis_body && orbit::norm(*spec.axis_body) > 0)
    axis_ = (1.0 / orbit::norm(*spec.axis_body)) * *spec.axis_body;
  rate_ = spec.rate_deg_s * orbit::kDegToRad;
}

Quat TumblingAttitude::body_to_eci(double t_s) const {
  if (rate_ == 0) return q0_;
  // Wrap the angle so long runs keep full precision.
  const double angle = std::fmod(rate_ * t_s, 2.0 * orbit::kPi);
  return q0_ * quat_from_axis_angle(axis_, angle);
}

Vec3 TumblingAttitude::eci_to_body(double t_s, Vec3 v) const {
  return rotate(conjugate(body_to_eci(t_s)), v);
}

}  // namespace swarmsat::sim::power
