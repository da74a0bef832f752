// An adaptive explicit Runge-Kutta integrator of order 8 with dense output
// for the simulator's truth orbits (issue 6, item 2; DESIGN.md §6): the
// Dormand-Prince 8(5,3) pair "DOP853" of Hairer, Nørsett & Wanner, Solving
// Ordinary Differential Equations I (2nd ed., 1993), §II.5 and §II.10, with
// its coefficients (12 stages, FSAL, a 5th- and a 3rd-order error estimate
// combined, and the 7th-order continuous extension from 3 extra stages).
// The code is our own; the coefficients are the published ones (their
// dop853.f distribution).
//
// Step control (HNW §II.4): scaled RMS error with sc_i = atol_i + rtol·max(|y0_i|, |y1_i|),
// new step h·min(6, max(1/3, 0.9·err^(−1/8))), no growth right after a
// rejection. Double precision throughout.
//
// The state is the 6-vector of an orbit (position, velocity); the
// right-hand side is any callable.
#pragma once
#include <array>
#include <cstdint>
#include <functional>

namespace swarmsat::sim::orbit {

using OdeState = std::array<double, 6>;
using OdeRhs = std::function<void(double t, const OdeState& y, OdeState& dydt)>;

struct Dop853Options {
  double rtol = 1e-12;
  OdeState atol = {1e-6, 1e-6, 1e-6, 1e-9, 1e-9, 1e-9};  // m, m/s for an orbit
  double h_init = 0;                                     // first trial step, s; 0: Hairer's automatic guess
  double h_max = 600.0;                                  // s (bounds a dense-output segment)
  double h_min = 1e-6;                                   // s: a step below this fails
};

// One accepted step's continuous extension: y(t0 + s·h), s in [0, 1].
struct DenseSegment {
  double t0 = 0, h = 0;
  std::array<OdeState, 8> c{};
  OdeState eval(double t) const;
  double t1() const { return t0 + h; }
};

class Dop853 {
 public:
  Dop853(OdeRhs f, Dop853Options opt);

  void reset(double t0, const OdeState& y0);
  // Takes one accepted step forward, never past `t_limit` (> t()). Fills
  // `seg` with its dense output when given. False when the step size fell
  // below h_min (the state is left at the last accepted step).
  bool step(double t_limit, DenseSegment* seg = nullptr);

  double t() const { return t_; }
  const OdeState& y() const { return y_; }
  double next_step() const { return h_; }

  struct Stats {
    std::int64_t evaluations = 0, accepted = 0, rejected = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  double initial_step() const;
  void eval(double t, const OdeState& y, OdeState& dy) {
    ++stats_.evaluations;
    f_(t, y, dy);
  }

  OdeRhs f_;
  Dop853Options opt_;
  double t_ = 0;
  OdeState y_{};
  OdeState k1_{};  // f(t_, y_) (first-same-as-last)
  double h_ = 0;
  double facold_ = 1e-4;
  bool last_rejected_ = false;
  Stats stats_;
};

}  // namespace swarmsat::sim::orbit
