// The simulator's high-fidelity truth orbit (issue 6, item 2; DESIGN.md §6;
// docs/truth-orbits.md): an EGM96 gravity field to degree and order 8 (up to
// 12), drag in a Harris-Priester (or the thesis' exponential) atmosphere,
// SRP with a conical Earth shadow, the Sun and the Moon as point masses from
// analytical ephemerides, integrated in double by DOP853 (dop853.hpp) with
// its 7th-order dense output, so state_at(t) is exact to the integration
// tolerance at any t, not only at the steps.
//
// Time and frames: t is seconds after `epoch_jd` (a UTC Julian date, used as
// UT1 for GMST and as TT for the ephemerides: the 69 s of TT − UTC move the
// Sun by 0.0008° and the Moon by 0.01°, ignored). ECI is the true-of-date
// frame of frames.hpp (GMST rotation only; see gravity_field.hpp).
//
// Determinism and memory: the integration runs forward from the epoch state
// on demand and keeps every step's dense segment (about 400 bytes per step,
// ~100-200 steps per orbit at the default tolerances), so a query at t
// never depends on earlier queries; times before the epoch are clamped to
// it. `forget_before(t)` drops segments ending before t for long runs that
// only read forward.
//
// The two-body + J2 model of two_body_j2.hpp stays the simulator's default
// (and what Ephemeris tabulates): this model is selected by configuration.
#pragma once
#include <cstdint>
#include <deque>

#include "port_host/sim/orbit/atmosphere.hpp"
#include "port_host/sim/orbit/dop853.hpp"
#include "port_host/sim/orbit/gravity_field.hpp"
#include "port_host/sim/orbit/srp.hpp"
#include "port_host/sim/orbit/two_body_j2.hpp"

namespace swarmsat::sim::orbit {

struct TruthConfig {
  double epoch_jd = 2461406.5;  // 2027-01-01 00:00 UTC
  // Gravity: EGM96 to degree/order (0: point mass with EGM96's GM).
  int gravity_degree = 8;
  int gravity_order = 8;
  // Drag: B = c_D·A/m, m²/kg. Default: the thesis' 3U, 4 kg, c_D 2.2 with
  // its 100 cm² magnetically stabilised ram area (digest §1.4).
  bool drag = true;
  AtmosphereModel atmosphere = AtmosphereModel::kHarrisPriester;
  int harris_priester_exponent = 6;  // 2 low inclination, 6 polar (M&G)
  double cd_area_over_mass = 2.2 * 0.01 / 4.0;
  // SRP: C_R·A/m, m²/kg (thesis: c_R 1.4, 0.03 m², 4 kg).
  bool srp = true;
  ShadowModel shadow = ShadowModel::kConical;
  double cr_area_over_mass = 1.4 * 0.03 / 4.0;
  bool sun = true;
  bool moon = true;
  Dop853Options integrator;
};

// The accelerations of a state one force at a time (ECI, m/s²).
struct ForceBreakdown {
  Vec3 gravity;  // the whole field, central term included
  Vec3 drag, srp, sun, moon;
  double density = 0;  // kg/m³
  double sunlit = 1;   // fraction of the solar disc visible
  Vec3 total() const { return gravity + drag + srp + sun + moon; }
};

class TruthPropagator {
 public:
  TruthPropagator(const StateVector& epoch_state, const TruthConfig& cfg);
  TruthPropagator(const ClassicalElements& el, const TruthConfig& cfg)
      : TruthPropagator(state_from_elements(el, kEgm96Gm), cfg) {}
  TruthPropagator(const TruthPropagator&) = delete;  // the integrator holds `this`
  TruthPropagator& operator=(const TruthPropagator&) = delete;

  // State at t_s seconds after the epoch (integrates forward as needed).
  StateVector state_at(double t_s);
  Vec3 position_at(double t_s) { return state_at(t_s).r; }

  // The force model at (t, state), for tests and diagnostics.
  ForceBreakdown forces(double t_s, const StateVector& s) const;

  // Drops dense segments that end before t_s (a later query before t_s
  // then answers from the oldest kept segment's start: clamped).
  void forget_before(double t_s);

  const TruthConfig& config() const { return cfg_; }
  const Dop853::Stats& stats() const { return integrator_.stats(); }
  // Set when the integrator's step fell below h_min; state_at then holds
  // the last good state.
  bool failed() const { return failed_; }
  double integrated_to_s() const { return integrator_.t(); }
  size_t segments() const { return segments_.size(); }

 private:
  void rhs(double t, const OdeState& y, OdeState& dy) const;

  TruthConfig cfg_;
  GravityField field_;
  StateVector epoch_;
  Dop853 integrator_;
  std::deque<DenseSegment> segments_;
  bool failed_ = false;
};

}  // namespace swarmsat::sim::orbit
