#include "firmware/nav/orbit_ekf.hpp"

#include <cmath>

#include "firmware/nav/constants.hpp"

namespace swarmsat::nav {
namespace {

struct Deriv {
  Vec3 dr, dv;
};

}  // namespace

template <class T>
void OrbitEkf<T>::initialise(double t_s, const Vec3& r, const Vec3& v, bool has_velocity) {
  t_ = t_s;
  r_ = r;
  v_ = v;
  p_ = cfg_.params0;
  for (auto& row : P_)
    for (T& x : row) x = 0;
  const double sv = has_velocity ? cfg_.sigma_vel_mps : cfg_.sigma0_vel_no_fix;
  for (int i = 0; i < 3; ++i) {
    P_[i][i] = static_cast<T>(cfg_.sigma_pos_m * cfg_.sigma_pos_m);
    P_[3 + i][3 + i] = static_cast<T>(sv * sv);
  }
  P_[6][6] = static_cast<T>(cfg_.sigma0_drag * cfg_.sigma0_drag);
  P_[7][7] = static_cast<T>(cfg_.sigma0_srp * cfg_.sigma0_srp);
  init_ = true;
}

template <class T>
void OrbitEkf<T>::step(double dt, const ForceEnv& env) {
  // Classical RK4 on (r, v) in double (the digest's §9.11: weights 1/6, 1/3, 1/3, 1/6).
  const Acceleration a1 = acceleration(r_, v_, p_, env, cfg_.terms);
  const Deriv k1{v_, a1.total};
  const Vec3 r2 = r_ + k1.dr * (dt / 2), v2 = v_ + k1.dv * (dt / 2);
  const Deriv k2{v2, acceleration(r2, v2, p_, env, cfg_.terms).total};
  const Vec3 r3 = r_ + k2.dr * (dt / 2), v3 = v_ + k2.dv * (dt / 2);
  const Deriv k3{v3, acceleration(r3, v3, p_, env, cfg_.terms).total};
  const Vec3 r4 = r_ + k3.dr * dt, v4 = v_ + k3.dv * dt;
  const Deriv k4{v4, acceleration(r4, v4, p_, env, cfg_.terms).total};
  propagate_covariance(dt, a1);
  r_ += (k1.dr + k2.dr * 2.0 + k3.dr * 2.0 + k4.dr) * (dt / 6);
  v_ += (k1.dv + k2.dv * 2.0 + k3.dv * 2.0 + k4.dv) * (dt / 6);
  t_ += dt;
  ++stats_.steps;
}

template <class T>
void OrbitEkf<T>::propagate_covariance(double dt, const Acceleration& a) {
  // Phi (see the header), in T.
  T phi[kN][kN] = {};
  const double r2 = dot(r_, r_);
  const double rn = std::sqrt(r2);
  const double k = kMuEarth / (r2 * rn);
  const double u[3] = {r_.x / rn, r_.y / rn, r_.z / rn};
  const double h = dt * dt / 2;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double g = k * (3 * u[i] * u[j] - (i == j ? 1.0 : 0.0));  // the gravity gradient
      phi[i][j] = static_cast<T>((i == j ? 1.0 : 0.0) + g * h);
      phi[3 + i][j] = static_cast<T>(g * dt);
      phi[3 + i][3 + j] = static_cast<T>((i == j ? 1.0 : 0.0) + g * h);
    }
    phi[i][3 + i] = static_cast<T>(dt);
    phi[i][6] = static_cast<T>(a.per_drag_b[i] * h);
    phi[3 + i][6] = static_cast<T>(a.per_drag_b[i] * dt);
    phi[i][7] = static_cast<T>(a.per_srp_c[i] * h);
    phi[3 + i][7] = static_cast<T>(a.per_srp_c[i] * dt);
  }
  phi[6][6] = 1;
  phi[7][7] = 1;
  // M = Phi P, then P = M Phi^T (upper triangle, mirrored) + Q dt.
  T m[kN][kN];
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      T s = 0;
      for (int l = 0; l < kN; ++l) s += phi[i][l] * P_[l][j];
      m[i][j] = s;
    }
  for (int i = 0; i < kN; ++i)
    for (int j = i; j < kN; ++j) {
      T s = 0;
      for (int l = 0; l < kN; ++l) s += m[i][l] * phi[j][l];
      P_[i][j] = s;
      P_[j][i] = s;
    }
  const T q[kN] = {static_cast<T>(cfg_.q_pos * dt),  static_cast<T>(cfg_.q_pos * dt),
                   static_cast<T>(cfg_.q_pos * dt),  static_cast<T>(cfg_.q_vel * dt),
                   static_cast<T>(cfg_.q_vel * dt),  static_cast<T>(cfg_.q_vel * dt),
                   static_cast<T>(cfg_.q_drag * dt), static_cast<T>(cfg_.q_srp * dt)};
  for (int i = 0; i < kN; ++i) P_[i][i] += q[i];
}

template <class T>
void OrbitEkf<T>::predict_to(double t_s, const ForceEnv& env) {
  if (!init_) return;
  // Bounded: at most (t_s - t_) / max_step_s + 1 steps; a time going
  // backwards propagates nothing.
  const double max_step = cfg_.max_step_s > 0 ? cfg_.max_step_s : 1.0;
  for (uint32_t guard = 0; guard < 100000 && t_s - t_ > 1e-9; ++guard) {
    const double dt = t_s - t_ < max_step ? t_s - t_ : max_step;
    step(dt, env);
  }
}

template <class T>
double OrbitEkf<T>::state(int i) const {
  if (i < 3) return r_[i];
  if (i < 6) return v_[i - 3];
  return i == 6 ? p_.drag_b : p_.srp_c;
}

template <class T>
void OrbitEkf<T>::correct(int i, double dx) {
  if (i < 3) {
    r_.at(i) += dx;
  } else if (i < 6) {
    v_.at(i - 3) += dx;
  } else if (i == 6) {
    p_.drag_b += dx;
  } else {
    p_.srp_c += dx;
  }
}

template <class T>
bool OrbitEkf<T>::scalar_update(int i, double z, double variance) {
  const double y = z - state(i);  // in double: both are absolute
  const T s = P_[i][i] + static_cast<T>(variance);
  if (!(s > 0) || y * y > cfg_.gate_sigma * cfg_.gate_sigma * static_cast<double>(s)) {
    ++stats_.rejected;
    return false;
  }
  T c[kN];
  for (int j = 0; j < kN; ++j) c[j] = P_[j][i];
  const T inv_s = static_cast<T>(1) / s;
  const T ty = static_cast<T>(y);
  for (int j = 0; j < kN; ++j) correct(j, static_cast<double>(c[j] * inv_s * ty));
  for (int j = 0; j < kN; ++j) {
    const T kj = c[j] * inv_s;
    for (int l = j; l < kN; ++l) {
      const T v = P_[j][l] - kj * c[l];
      P_[j][l] = v;
      P_[l][j] = v;
    }
  }
  // Positive diagonal (rounding in float can take a tiny variance through 0).
  for (int j = 0; j < kN; ++j)
    if (!(P_[j][j] > 0)) {
      P_[j][j] = static_cast<T>(1e-12);
      ++stats_.clamped;
    }
  ++stats_.updates;
  return true;
}

template <class T>
int OrbitEkf<T>::update(const Vec3& r, const Vec3* v) {
  if (!init_) return 0;
  int n = 0;
  const double rp = cfg_.sigma_pos_m * cfg_.sigma_pos_m;
  for (int i = 0; i < 3; ++i) n += scalar_update(i, r[i], rp) ? 1 : 0;
  if (v != nullptr) {
    const double rv = cfg_.sigma_vel_mps * cfg_.sigma_vel_mps;
    for (int i = 0; i < 3; ++i) n += scalar_update(3 + i, (*v)[i], rv) ? 1 : 0;
  }
  if (p_.drag_b < 0) {  // a negative drag parameter is unphysical
    p_.drag_b = 0;
    ++stats_.clamped;
  }
  return n;
}

template class OrbitEkf<float>;
template class OrbitEkf<double>;

}  // namespace swarmsat::nav
