// A satellite's truth trajectory for a whole run, tabulated once and then
// read at any time in any order (the RF channel asks for positions at times
// that jump back and forth as nodes run ahead of each other).
//
// The table holds RK4 states (two_body_j2) every step_s; a position between
// two rows is the cubic Hermite interpolant of their positions and
// velocities. At 10 s steps in a 525 km orbit the interpolation error is
// ~0.3 m (tests/unit/test_orbit.cpp), far below what the link budget or
// the propagation delay (1 ns = 0.3 m) can notice.
//
// The default source is two_body_j2 (RK4, 5 s). The second constructor
// tabulates the high-fidelity truth instead (truth_propagator.hpp: EGM96
// field, drag, SRP, Sun and Moon, DOP853 dense output), with the same 10 s
// rows and the same interpolation; docs/truth-orbits.md names the scenario
// field that would select it.
#pragma once
#include <vector>

#include "port_host/sim/orbit/truth_propagator.hpp"
#include "port_host/sim/orbit/two_body_j2.hpp"

namespace swarmsat::sim::orbit {

class Ephemeris {
 public:
  Ephemeris(const ClassicalElements& el, double duration_s, double step_s = 10.0);
  Ephemeris(const ClassicalElements& el, double duration_s, const TruthConfig& truth, double step_s = 10.0);

  StateVector state_at(double t_s) const;
  Vec3 position_at(double t_s) const { return state_at(t_s).r; }
  double step_s() const { return step_s_; }

 private:
  double step_s_;
  std::vector<StateVector> rows_;  // at k * step_s_, k = 0 .. n
};

}  // namespace swarmsat::sim::orbit
