#include "firmware/nav/orbit_ekf.hpp"

#include <cmath>

#include "firmware/nav/constants.hpp"

namespace swarmsat::nav {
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
RkStep<T> rk4_state_step(Vec3& r, Vec3& v, double dt, const ForceParams& p, const ForceEnv& env,
                         const ForceTerms& terms) {
  // Classical RK4 (the digest's §9.11: weights 1/6, 1/3, 1/3, 1/6) on
  // (r, v): the stage accelerations in T (central gravity at each stage, the
  // perturbations once per step), the state's sums in double:
  //   r1 = r + dt v + dt^2/6 (a1 + a2 + a3),  v1 = v + dt/6 (a1 + 2 a2 + 2 a3 + a4).
  using V = V3<T>;
  RkStep<T> out{r.template as<T>(), {}};
  const V r0 = out.r0, v0 = v.template as<T>();
  out.pert = perturbations<T>(r0, v0, p, env, terms);
  const V& pt = out.pert.total;
  const bool j2 = terms.j2;
  const T h = static_cast<T>(dt), h2 = h / 2;
  const V a1 = central_gravity<T>(r0, j2) + pt;
  const V v2 = v0 + a1 * h2;
  const V a2 = central_gravity<T>(r0 + v0 * h2, j2) + pt;
  const V v3 = v0 + a2 * h2;
  const V a3 = central_gravity<T>(r0 + v2 * h2, j2) + pt;
  const V a4 = central_gravity<T>(r0 + v3 * h, j2) + pt;
  const Vec3 sr = (a1 + a2 + a3).template as<double>();
  const Vec3 sv = (a1 + (a2 + a3) * T{2} + a4).template as<double>();
  // Multiplications by 1/6, not divisions: a double division is ~580
  // soft-float instructions on the M4F.
  constexpr double kSixth = 1.0 / 6.0;
  r += v * dt + sr * (dt * dt * kSixth);
  v += sv * (dt * kSixth);
  return out;
}

template RkStep<float> rk4_state_step<float>(Vec3&, Vec3&, double, const ForceParams&, const ForceEnv&,
                                             const ForceTerms&);
template RkStep<double> rk4_state_step<double>(Vec3&, Vec3&, double, const ForceParams&, const ForceEnv&,
                                               const ForceTerms&);

template <class T>
void OrbitEkf<T>::step(double dt, const ForceEnv& env) {
  const RkStep<T> s = rk4_state_step<T>(r_, v_, dt, p_, env, cfg_.terms);
  propagate_covariance(dt, s.r0, s.pert);
  t_ += dt;
  ++stats_.steps;
}

template <class T>
void OrbitEkf<T>::propagate_covariance(double dt, const V3<T>& r, const Perturbation<T>& a) {
  // Phi (see the header), in T.
  T phi[kN][kN] = {};
  const T r2 = dot(r, r);
  const T rn = std::sqrt(r2);
  const T k = static_cast<T>(kMuEarth) / (r2 * rn);
  const T u[3] = {r.x / rn, r.y / rn, r.z / rn};
  const T tdt = static_cast<T>(dt);
  const T h = tdt * tdt / 2;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const T g = k * (3 * u[i] * u[j] - (i == j ? T{1} : T{0}));  // the gravity gradient
      phi[i][j] = (i == j ? T{1} : T{0}) + g * h;
      phi[3 + i][j] = g * tdt;
      phi[3 + i][3 + j] = (i == j ? T{1} : T{0}) + g * h;
    }
    phi[i][3 + i] = tdt;
    phi[i][6] = a.per_drag_b[i] * h;
    phi[3 + i][6] = a.per_drag_b[i] * tdt;
    phi[i][7] = a.per_srp_c[i] * h;
    phi[3 + i][7] = a.per_srp_c[i] * tdt;
  }
  phi[6][6] = 1;
  phi[7][7] = 1;
  // M = Phi P, then P = M Phi^T (upper triangle, mirrored) + Q dt. The
  // inner loops unrolled: rolled, each multiply-add costs 5-6 instructions
  // of loop overhead on the M4F (bench/README.md's profile).
  T m[kN][kN];
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      T s = 0;
#pragma GCC unroll 8
      for (int l = 0; l < kN; ++l) s += phi[i][l] * P_[l][j];
      m[i][j] = s;
    }
  for (int i = 0; i < kN; ++i)
    for (int j = i; j < kN; ++j) {
      T s = 0;
#pragma GCC unroll 8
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

// The innovation gate: y^2 <= gate^2 S, written so that a NaN innovation
// (a corrupt measurement) fails it.
template <class T>
bool OrbitEkf<T>::gate(T y, T s) {
  const T g = static_cast<T>(cfg_.gate_sigma);
  if (!(s > 0) || !(y * y <= g * g * s)) {
    ++stats_.rejected;
    return false;
  }
  return true;
}

// One scalar measurement. `y` is its innovation against the state before
// this fix, in T (formed in double: two absolute quantities); dx holds the
// corrections of the fix's earlier scalars, applied to the double state
// once at the end of the fix (so a scalar costs no double arithmetic).
template <class T>
bool OrbitEkf<T>::scalar_update(int i, T y0, T variance, T* dx) {
  const T y = y0 - dx[i];
  const T s = P_[i][i] + variance;
  if (!gate(y, s)) return false;
  T c[kN];
  for (int j = 0; j < kN; ++j) c[j] = P_[j][i];
  const T inv_s = static_cast<T>(1) / s;
  const T gain = y * inv_s;
  for (int j = 0; j < kN; ++j) dx[j] += c[j] * gain;
  rank_one_downdate(c, inv_s);
  return true;
}

// P <- P - c c^T / s, computed on the upper triangle and mirrored; the
// diagonal kept positive.
template <class T>
void OrbitEkf<T>::rank_one_downdate(const T* c, T inv_s) {
  // Both loops unrolled (the triangle's bounds are then constants).
#pragma GCC unroll 8
  for (int j = 0; j < kN; ++j) {
    const T kj = c[j] * inv_s;
#pragma GCC unroll 8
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
}

template <class T>
int OrbitEkf<T>::update(const Vec3& r, const Vec3* v) {
  if (!init_) return 0;
  int n = 0;
  T dx[kN] = {};
  const T rp = static_cast<T>(cfg_.sigma_pos_m * cfg_.sigma_pos_m);
  for (int i = 0; i < 3; ++i) n += scalar_update(i, static_cast<T>(r[i] - r_[i]), rp, dx) ? 1 : 0;
  if (v != nullptr) {
    const T rv = static_cast<T>(cfg_.sigma_vel_mps * cfg_.sigma_vel_mps);
    for (int i = 0; i < 3; ++i) n += scalar_update(3 + i, static_cast<T>((*v)[i] - v_[i]), rv, dx) ? 1 : 0;
  }
  for (int j = 0; j < kN; ++j) correct(j, static_cast<double>(dx[j]));
  if (p_.drag_b < 0) {  // a negative drag parameter is unphysical
    p_.drag_b = 0;
    ++stats_.clamped;
  }
  return n;
}

template <class T>
bool OrbitEkf<T>::update_range(const Vec3& peer_r, double range_m, double variance_m2, bool in_plane_only) {
  if (!init_) return false;
  const Vec3 d = r_ - peer_r;  // in double: two absolute positions
  const double rho = norm(d);
  if (!(rho > 1.0) || !(variance_m2 > 0) || !std::isfinite(range_m) || !std::isfinite(variance_m2)) {
    ++stats_.rejected;
    return false;
  }
  Vec3 ud = d * (1.0 / rho);
  if (in_plane_only) {
    const Vec3 h = cross(r_, v_);
    const double hn = norm(h);
    if (hn > 0) {
      const Vec3 nh = h * (1.0 / hn);
      ud = ud - nh * dot(ud, nh);
    }
  }
  const T u[3] = {static_cast<T>(ud.x), static_cast<T>(ud.y), static_cast<T>(ud.z)};
  T c[kN];
  for (int j = 0; j < kN; ++j) c[j] = P_[j][0] * u[0] + P_[j][1] * u[1] + P_[j][2] * u[2];
  const T s = c[0] * u[0] + c[1] * u[1] + c[2] * u[2] + static_cast<T>(variance_m2);
  const T y = static_cast<T>(range_m - rho);
  if (!gate(y, s)) return false;
  const T inv_s = static_cast<T>(1) / s;
  for (int j = 0; j < kN; ++j) correct(j, static_cast<double>(c[j] * y * inv_s));
  rank_one_downdate(c, inv_s);
  if (p_.drag_b < 0) {
    p_.drag_b = 0;
    ++stats_.clamped;
  }
  return true;
}

template class OrbitEkf<float>;
template class OrbitEkf<double>;

}  // namespace swarmsat::nav
