// A simple orbit propagator for the simulator's first truth orbits (issue 4,
// item 3): two-body gravity plus the J2 zonal term, integrated in double
// precision with classical fourth-order Runge-Kutta at a fixed step.
//
// The high-fidelity truth of DESIGN.md §6 (gravity beyond J2, drag, SRP,
// third bodies, a high-order integrator) arrives with the GPS issue; this is
// the stand-in for visibility and link budgets.
//
// Determinism: the propagator steps on a fixed grid t0 + k·h from the epoch
// state. A query between grid points takes one partial RK4 step from the last
// grid point without storing it, so the answer at a time t does not depend
// on which times were asked before. Asking for a time before the current
// grid point re-propagates from the epoch (correct but slow: ask forward).
//
// Accuracy (tests/unit/test_orbit.cpp): with h = 1 s a 525 km orbit keeps
// energy and angular momentum to < 1e-9 relative over a day (two-body); the
// default step of 5 s stays within ~2 cm of a 0.5 s step after a day (the
// integration error; the J2-only force model itself is km-level off truth).
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

inline constexpr double kMuEarth = 3.986004418e14;  // m³/s² (WGS-84 / EGM96)
inline constexpr double kJ2 = 1.08262668e-3;        // EGM96 unnormalised C20 = −J2
inline constexpr double kEarthRadiusJ2 = 6378137.0; // reference radius of J2, m

struct StateVector {
  Vec3 r;  // m, ECI
  Vec3 v;  // m/s, ECI
};

// Classical (Keplerian) elements. Angles in radians.
struct ClassicalElements {
  double a_m = 0;            // semi-major axis
  double e = 0;              // eccentricity, 0 <= e < 1
  double i_rad = 0;          // inclination
  double raan_rad = 0;       // right ascension of the ascending node
  double argp_rad = 0;       // argument of perigee
  double true_anomaly_rad = 0;
};

StateVector state_from_elements(const ClassicalElements& el, double mu = kMuEarth);
// Osculating elements of a state (e > 0 and i > 0 assumed away from the
// singular circular/equatorial cases only for argp and true anomaly; RAAN and
// inclination are always well defined for inclined orbits).
ClassicalElements elements_from_state(const StateVector& s, double mu = kMuEarth);

// Orbital period 2π·sqrt(a³/μ).
double orbital_period_s(double a_m, double mu = kMuEarth);
// Secular J2 nodal rate dΩ/dt = −(3/2)·n·J2·(R/p)²·cos i, rad/s.
double j2_nodal_rate_rad_s(double a_m, double e, double i_rad);

// Acceleration of two-body (+ J2 when `j2`) gravity at r (ECI), m/s².
Vec3 gravity_accel(Vec3 r, bool j2);
// Specific orbital energy v²/2 − μ/r (two-body), J/kg.
double specific_energy(const StateVector& s, double mu = kMuEarth);

class TwoBodyJ2Propagator {
 public:
  struct Options {
    double step_s = 5.0;  // fixed RK4 step
    bool j2 = true;       // false: pure two-body
  };

  TwoBodyJ2Propagator(const StateVector& epoch_state, Options opt);
  TwoBodyJ2Propagator(const ClassicalElements& el, Options opt)
      : TwoBodyJ2Propagator(state_from_elements(el), opt) {}

  // State at t_s seconds after the epoch (t_s >= 0 expected; negative works
  // by stepping backwards from the epoch).
  StateVector state_at(double t_s);
  Vec3 position_at(double t_s) { return state_at(t_s).r; }

  const Options& options() const { return opt_; }

 private:
  StateVector rk4_step(const StateVector& s, double h) const;

  StateVector epoch_;
  Options opt_;
  StateVector grid_state_;
  long long grid_k_ = 0;  // grid_state_ is at grid_k_ * step (signed)
};

}  // namespace swarmsat::sim::orbit
