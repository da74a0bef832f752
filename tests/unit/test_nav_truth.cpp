// The on-board orbit EKF (firmware/nav) against the simulator's
// high-fidelity truth (port_host/sim/orbit/truth_propagator: EGM96 8x8,
// Harris-Priester drag, SRP with a conical shadow, Sun and Moon, DOP853):
// the issue 6 acceptance "beats GPS >= 92 % of the time in position with
// <= 1/2 orbit warm-up" (thesis T2: 92.24 %), with 10 m / 0.3 m/s fixes at
// 1 Hz, and the filter's model (J2, exponential drag) a level below.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "firmware/nav/constants.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"
#include "port_host/sim/orbit/truth_propagator.hpp"

namespace {

namespace o = swarmsat::sim::orbit;
using namespace swarmsat::nav;

TEST(NavTruth, BeatsTheRawFixesAgainstHighFidelityTruthAfterHalfAnOrbit) {
  o::ClassicalElements el{};
  el.a_m = 6378137.0 + 525e3;
  el.i_rad = 97.5 * swarmsat::nav::kPi / 180;
  el.raan_rad = 30 * swarmsat::nav::kPi / 180;
  o::TruthConfig tc;
  o::TruthPropagator truth(el, tc);
  EkfConfig c;
  c.sigma_vel_mps = 0.3;
  OrbitEkf<float> f(c);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01(0, 1);
  const double period = 2 * swarmsat::nav::kPi * std::sqrt(el.a_m * el.a_m * el.a_m / swarmsat::nav::kMuEarth);
  const int steps = static_cast<int>(5 * period);
  int beats = 0, count = 0;
  double est_sum = 0, raw_sum = 0;
  ForceEnv env{sun_position(tc.epoch_jd), moon_position(tc.epoch_jd)};
  for (int s = 0; s < steps; ++s) {
    const double jd = tc.epoch_jd + s / 86400.0;
    if (s % 60 == 0) env = {sun_position(jd), moon_position(jd)};
    const o::StateVector t = truth.state_at(s);
    const Vec3 tr{t.r.x, t.r.y, t.r.z}, tv{t.v.x, t.v.y, t.v.z};
    const Vec3 zr = tr + Vec3{n01(rng), n01(rng), n01(rng)} * 10.0;
    const Vec3 zv = tv + Vec3{n01(rng), n01(rng), n01(rng)} * 0.3;
    if (!f.initialised()) {
      f.initialise(s, zr, zv, true);
    } else {
      f.predict_to(s, env);
      f.update(zr, &zv);
    }
    if (s > period / 2) {
      const double e = norm(f.position() - tr), r = norm(zr - tr);
      beats += e < r ? 1 : 0;
      ++count;
      est_sum += e;
      raw_sum += r;
    }
    if (s % 3600 == 0) truth.forget_before(s - 10.0);
  }
  const double frac = static_cast<double>(beats) / count;
  std::printf("high-fidelity truth, 5 orbits: mean error %.2f m vs raw %.2f m, beats raw %.1f %%\n",
              est_sum / count, raw_sum / count, 100 * frac);
  EXPECT_GE(frac, 0.92);
  EXPECT_LE(est_sum / count, raw_sum / count / 3);
}

}  // namespace
