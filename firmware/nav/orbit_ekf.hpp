// The on-board orbit determination filter (issue 6 item 4, DESIGN.md §8):
// an extended Kalman filter on position, velocity, the drag parameter B and
// the SRP parameter C_srp, fed by GPS fixes one scalar at a time with
// innovation gating. The state itself is held in double (a LEO position
// needs it: float32 resolves only ~0.5 m at 7000 km) and propagated with
// RK4 whose stage accelerations, and the covariance, which only ever holds
// small numbers, are in T: float on the Cortex-M4F's FPU, double for the
// host oracle of the same filter (OrbitEkf<double>).
// The thesis' mu and J2 states are dropped (docs/navigation.md says why).
//
// Covariance propagation uses the state transition matrix to second order
// in the step: with the gravity gradient G (two-body; J2's is 1e-3 of it)
// and the parameters' acceleration columns aB, aC,
//   Phi_rr = Phi_vv = I + G dt^2/2, Phi_rv = I dt, Phi_vr = G dt,
//   Phi_rB = aB dt^2/2, Phi_vB = aB dt (likewise C), parameters: identity,
// so P <- Phi P Phi^T + Q dt. Over a 1 s GPS interval the neglected terms are
// ~(G dt^2)^2 ~ 1e-12. Updates: y = z_i - x_i (in double, then T), S =
// P_ii + R_i, rejected when y^2 > gate^2 S; otherwise dx += P_i y / S and
// P -= P_i P_i^T / S (the symmetric rank-one form: P stays symmetric by
// construction; the diagonal is kept positive); a fix's corrections dx are
// added to the double state once, after its last scalar.
#pragma once
#include <cstdint>

#include "firmware/nav/force_model.hpp"
#include "firmware/nav/vec3.hpp"

namespace swarmsat::nav {

struct EkfConfig {
  // GPS noise, 1 sigma (the thesis' 10 m / 1 m/s case by default).
  double sigma_pos_m = 10.0;
  double sigma_vel_mps = 1.0;
  // Process noise spectral densities (variance per second of propagation).
  // Tuned against the simulator's high-fidelity truth (EGM96 8x8, Harris-
  // Priester drag, SRP, Sun, Moon: tests/unit/test_nav_truth.cpp), whose
  // model error against this filter's J2 model (~1.5e-4 m/s^2) a stiffer
  // filter (q_vel 1e-8) cannot follow: 10 m mean error there against 2.2 m.
  double q_pos = 1e-4;    // m^2/s
  double q_vel = 1e-6;    // (m/s)^2/s
  double q_drag = 1e-10;  // (m^2/kg)^2/s
  double q_srp = 1e-20;   // (m/s^2)^2/s
  // Initial uncertainty of the parameters, 1 sigma.
  double sigma0_drag = 0.01;   // m^2/kg
  double sigma0_srp = 5e-8;    // m/s^2
  // Initial uncertainty of a velocity the first fix does not give.
  double sigma0_vel_no_fix = 50.0;  // m/s
  double gate_sigma = 5.0;          // innovation gate
  double max_step_s = 10.0;         // RK4 step limit when coasting over a gap
  ForceParams params0{0.01, 5e-8};  // a priori B and C_srp
  ForceTerms terms{};
};

struct EkfStats {
  uint32_t steps = 0;       // RK4 steps
  uint32_t updates = 0;     // scalar measurements applied
  uint32_t rejected = 0;    // scalar measurements gated out
  uint32_t clamped = 0;     // covariance diagonal or parameter clamped
};

// One RK4 step of the state alone (r, v in double, stage accelerations in
// T): the filter's propagation, and the direct propagation of a shared state
// (firmware/nav/team_knowledge). Returns what the covariance step needs.
template <class T>
struct RkStep {
  V3<T> r0;              // the position the step started from, in T
  Perturbation<T> pert;  // the perturbations, evaluated once for the step
};
template <class T>
RkStep<T> rk4_state_step(Vec3& r, Vec3& v, double dt, const ForceParams& p, const ForceEnv& env,
                         const ForceTerms& terms);
extern template RkStep<float> rk4_state_step<float>(Vec3&, Vec3&, double, const ForceParams&, const ForceEnv&,
                                                    const ForceTerms&);
extern template RkStep<double> rk4_state_step<double>(Vec3&, Vec3&, double, const ForceParams&, const ForceEnv&,
                                                      const ForceTerms&);

template <class T>
class OrbitEkf {
 public:
  static constexpr int kN = 8;  // x y z vx vy vz B C_srp

  explicit OrbitEkf(const EkfConfig& cfg = {}) : cfg_(cfg) {}

  // Starts from a fix (inertial frame). Without a velocity the filter
  // starts from v_guess (e.g. a circular-orbit velocity) with a wide sigma.
  void initialise(double t_s, const Vec3& r, const Vec3& v, bool has_velocity);
  bool initialised() const { return init_; }

  // Propagates state and covariance to t_s (steps of at most max_step_s).
  // env: the Sun and Moon at about that time.
  void predict_to(double t_s, const ForceEnv& env);

  // One fix at the filter's time (inertial): position always, velocity when
  // v is not null. Returns the number of scalar measurements applied.
  int update(const Vec3& r, const Vec3* v);

  // One range to a teammate at the filter's time (issue 7 item 7): the
  // teammate's inertial position (its shared state, propagated here), the
  // calibrated range, and the measurement's variance: the range's own plus
  // the teammate's position variance along the line of sight. A scalar
  // update with H = u^T on position (u the unit vector from the teammate);
  // gated like a fix. False if gated out or degenerate.
  // in_plane_only: the sensitivity is the line of sight without its
  // component along the filter's own orbit normal (r x v), so the range moves
  // nothing through the cross-track directly: with teammates a few km along
  // track that component is a few percent of the line of sight, oscillating
  // once an orbit, and a range's small bias (calibration, a teammate's
  // prediction) would drive the cross-track at its resonance (the chaser).
  bool update_range(const Vec3& peer_r, double range_m, double variance_m2, bool in_plane_only = false);

  // A new process noise from now on (the chaser's, docs/navigation.md).
  void set_process_noise(double q_pos, double q_vel) {
    cfg_.q_pos = q_pos;
    cfg_.q_vel = q_vel;
  }

  // Moves the state by a known displacement (dr, dv), covariance unchanged:
  // a correction the filter's model could not make itself (a chaser applies
  // what a nearby teammate's shared states show its model misses).
  void shift(const Vec3& dr, const Vec3& dv) {
    if (!init_) return;
    r_ = r_ + dr;
    v_ = v_ + dv;
  }

  double time_s() const { return t_; }
  const Vec3& position() const { return r_; }
  const Vec3& velocity() const { return v_; }
  const ForceParams& params() const { return p_; }
  T covariance(int i, int j) const { return P_[i][j]; }
  const EkfStats& stats() const { return stats_; }
  const EkfConfig& config() const { return cfg_; }

 private:
  void step(double dt, const ForceEnv& env);
  void propagate_covariance(double dt, const V3<T>& r, const Perturbation<T>& a);
  bool scalar_update(int i, T y0, T variance, T* dx);
  bool gate(T y, T s);
  void rank_one_downdate(const T* c, T inv_s);
  double state(int i) const;
  void correct(int i, double dx);

  EkfConfig cfg_;
  bool init_ = false;
  double t_ = 0;
  Vec3 r_, v_;
  ForceParams p_;
  T P_[kN][kN] = {};
  EkfStats stats_;
};

extern template class OrbitEkf<float>;
extern template class OrbitEkf<double>;

}  // namespace swarmsat::nav
