#include "port_host/sim/orbit/two_body_j2.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::orbit {

StateVector state_from_elements(const ClassicalElements& el, double mu) {
  const double p = el.a_m * (1.0 - el.e * el.e);
  const double nu = el.true_anomaly_rad;
  const double r = p / (1.0 + el.e * std::cos(nu));
  // Perifocal frame.
  const Vec3 r_pqw{r * std::cos(nu), r * std::sin(nu), 0};
  const double k = std::sqrt(mu / p);
  const Vec3 v_pqw{-k * std::sin(nu), k * (el.e + std::cos(nu)), 0};
  const double cO = std::cos(el.raan_rad), sO = std::sin(el.raan_rad);
  const double cw = std::cos(el.argp_rad), sw = std::sin(el.argp_rad);
  const double ci = std::cos(el.i_rad), si = std::sin(el.i_rad);
  // Columns of R3(−Ω) R1(−i) R3(−ω).
  const Vec3 P{cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si};
  const Vec3 Q{-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si};
  return {r_pqw.x * P + r_pqw.y * Q, v_pqw.x * P + v_pqw.y * Q};
}

ClassicalElements elements_from_state(const StateVector& s, double mu) {
  ClassicalElements el;
  const Vec3 h = cross(s.r, s.v);
  const double r = norm(s.r);
  const Vec3 n{-h.y, h.x, 0};
  const Vec3 ev = (1.0 / mu) * ((dot(s.v, s.v) - mu / r) * s.r - dot(s.r, s.v) * s.v);
  el.e = norm(ev);
  el.a_m = 1.0 / (2.0 / r - dot(s.v, s.v) / mu);
  el.i_rad = std::acos(std::clamp(h.z / norm(h), -1.0, 1.0));
  el.raan_rad = std::atan2(n.y, n.x);
  if (el.raan_rad < 0) el.raan_rad += 2.0 * kPi;
  const double nn = norm(n);
  if (nn > 0 && el.e > 0) {
    el.argp_rad = std::acos(std::clamp(dot(n, ev) / (nn * el.e), -1.0, 1.0));
    if (ev.z < 0) el.argp_rad = 2.0 * kPi - el.argp_rad;
    el.true_anomaly_rad = std::acos(std::clamp(dot(ev, s.r) / (el.e * r), -1.0, 1.0));
    if (dot(s.r, s.v) < 0) el.true_anomaly_rad = 2.0 * kPi - el.true_anomaly_rad;
  } else if (nn > 0) {  // circular: argument of latitude as the true anomaly
    el.true_anomaly_rad = std::acos(std::clamp(dot(n, s.r) / (nn * r), -1.0, 1.0));
    if (s.r.z < 0) el.true_anomaly_rad = 2.0 * kPi - el.true_anomaly_rad;
  }
  return el;
}

double orbital_period_s(double a_m, double mu) { return 2.0 * kPi * std::sqrt(a_m * a_m * a_m / mu); }

double j2_nodal_rate_rad_s(double a_m, double e, double i_rad) {
  const double n = std::sqrt(kMuEarth / (a_m * a_m * a_m));
  const double p = a_m * (1.0 - e * e);
  const double rp = kEarthRadiusJ2 / p;
  return -1.5 * n * kJ2 * rp * rp * std::cos(i_rad);
}

Vec3 gravity_accel(Vec3 r, bool j2) {
  const double r2 = dot(r, r);
  const double rn = std::sqrt(r2);
  const double r3 = r2 * rn;
  Vec3 a = (-kMuEarth / r3) * r;
  if (j2) {
    const double z2 = (r.z * r.z) / r2;
    const double k = -1.5 * kJ2 * kMuEarth * kEarthRadiusJ2 * kEarthRadiusJ2 / (r2 * r3);
    a = a + Vec3{k * r.x * (1.0 - 5.0 * z2), k * r.y * (1.0 - 5.0 * z2), k * r.z * (3.0 - 5.0 * z2)};
  }
  return a;
}

double specific_energy(const StateVector& s, double mu) { return 0.5 * dot(s.v, s.v) - mu / norm(s.r); }

TwoBodyJ2Propagator::TwoBodyJ2Propagator(const StateVector& epoch_state, Options opt)
    : epoch_(epoch_state), opt_(opt), grid_state_(epoch_state) {
  if (!(opt_.step_s > 0)) opt_.step_s = 5.0;
}

StateVector TwoBodyJ2Propagator::rk4_step(const StateVector& s, double h) const {
  const bool j2 = opt_.j2;
  const Vec3 k1v = gravity_accel(s.r, j2);
  const Vec3 k1r = s.v;
  const Vec3 k2r = s.v + (0.5 * h) * k1v;
  const Vec3 k2v = gravity_accel(s.r + (0.5 * h) * k1r, j2);
  const Vec3 k3r = s.v + (0.5 * h) * k2v;
  const Vec3 k3v = gravity_accel(s.r + (0.5 * h) * k2r, j2);
  const Vec3 k4r = s.v + h * k3v;
  const Vec3 k4v = gravity_accel(s.r + h * k3r, j2);
  return {s.r + (h / 6.0) * (k1r + 2.0 * k2r + 2.0 * k3r + k4r),
          s.v + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)};
}

StateVector TwoBodyJ2Propagator::state_at(double t_s) {
  const double h = opt_.step_s;
  // Target grid index: the grid point at or before t (towards the epoch for t < 0).
  const long long target = static_cast<long long>(t_s >= 0 ? std::floor(t_s / h) : std::ceil(t_s / h));
  const bool forward_ok = (target >= 0 && grid_k_ >= 0 && grid_k_ <= target) ||
                          (target <= 0 && grid_k_ <= 0 && grid_k_ >= target);
  if (!forward_ok) {
    grid_state_ = epoch_;
    grid_k_ = 0;
  }
  const double dir = target >= 0 ? 1.0 : -1.0;
  while (grid_k_ != target) {
    grid_state_ = rk4_step(grid_state_, dir * h);
    grid_k_ += target >= 0 ? 1 : -1;
  }
  const double rest = t_s - static_cast<double>(grid_k_) * h;
  if (rest == 0.0) return grid_state_;
  return rk4_step(grid_state_, rest);
}

}  // namespace swarmsat::sim::orbit
