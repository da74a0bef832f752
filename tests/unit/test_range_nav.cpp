// Relative navigation on board (issue 7 item 7, firmware/nav/orbit_ekf
// update_range): a satellite without GPS (the V-R3x "chaser") estimates its
// orbit from ranges to two teammates whose states it knows (their shared,
// GPS-filtered states). Same-model truth (the filter's own force model at
// 1 s, as in test_orbit_ekf), three satellites in one plane a few km apart.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "firmware/nav/constants.hpp"
#include "firmware/nav/force_model.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"
#include "support/same_model_truth.hpp"

namespace {

using namespace swarmsat::nav;

constexpr double kDeg = kPi / 180.0;
constexpr double kJd0 = 2461406.5;
constexpr double kA = kEarthRadius + 525e3;

struct Track {
  std::vector<Vec3> r, v;  // at t = 0, 1, 2, ... s
};

// A circular 525 km, 97.5 deg orbit at argument of latitude u0 (deg), RAAN
// raan (deg), integrated with the filter's own model.
Track fly(double u0_deg, double raan_deg, int seconds) {
  const double vc = std::sqrt(kMuEarth / kA), inc = 97.5 * kDeg, u = u0_deg * kDeg, o = raan_deg * kDeg;
  const Vec3 p{std::cos(o) * std::cos(u) - std::sin(o) * std::sin(u) * std::cos(inc),
               std::sin(o) * std::cos(u) + std::cos(o) * std::sin(u) * std::cos(inc), std::sin(u) * std::sin(inc)};
  const Vec3 q{-std::cos(o) * std::sin(u) - std::sin(o) * std::cos(u) * std::cos(inc),
               -std::sin(o) * std::sin(u) + std::cos(o) * std::cos(u) * std::cos(inc), std::cos(u) * std::sin(inc)};
  Vec3 rr = p * kA, vv = q * vc;
  const ForceEnv env{sun_position(kJd0), moon_position(kJd0)};
  const ForceParams par{0.01, 5e-8};
  Track t;
  for (int s = 0; s <= seconds; ++s) {
    t.r.push_back(rr);
    t.v.push_back(vv);
    swarmsat::test::same_model_rk4_step(rr, vv, par, env);
  }
  return t;
}

struct Result {
  double first_km = 0;             // initial error
  double mean_after_orbit_m = 0;   // mean error over the second and third orbits
  double max_after_orbit_m = 0;
  uint32_t rejected = 0;
};

// The chaser starts `err0_m` off in position and 1 m/s off in velocity
// (a deployment's knowledge without GPS), then takes a range to each
// teammate every 5 s with 0.5 m of noise; the teammates' positions carry
// `peer_sigma_m` of error per axis (their own filters').
Result chase(double err0_m, double peer_sigma_m, uint64_t seed) {
  constexpr int kOrbit = 5700, kSeconds = 3 * kOrbit;
  const Track chaser = fly(0.0, 30.0, kSeconds);
  const Track ahead = fly(0.08, 30.0, kSeconds);      // ~10 km ahead
  const Track behind = fly(-0.05, 30.02, kSeconds);   // ~6 km behind, ~2 km across
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  EkfConfig cfg;
  cfg.sigma_pos_m = err0_m;
  cfg.sigma_vel_mps = 1.0;
  OrbitEkf<float> f(cfg);
  const Vec3 dr{n01(rng), n01(rng), n01(rng)}, dv{n01(rng), n01(rng), n01(rng)};
  f.initialise(0.0, chaser.r[0] + dr * (err0_m / std::sqrt(3.0)), chaser.v[0] + dv * (1.0 / std::sqrt(3.0)), true);
  const ForceEnv env{sun_position(kJd0), moon_position(kJd0)};
  Result res;
  res.first_km = norm(f.position() - chaser.r[0]) / 1000;
  double sum = 0;
  int n = 0;
  for (int t = 5; t <= kSeconds; t += 5) {
    f.predict_to(t, env);
    for (const Track* peer : {&ahead, &behind}) {
      const Vec3 pr = peer->r[t] + Vec3{n01(rng), n01(rng), n01(rng)} * peer_sigma_m;
      const double range = norm(chaser.r[t] - peer->r[t]) + 0.5 * n01(rng);
      f.update_range(pr, range, 0.25 + peer_sigma_m * peer_sigma_m);
    }
    if (t >= kOrbit) {
      const double e = norm(f.position() - chaser.r[t]);
      sum += e;
      ++n;
      res.max_after_orbit_m = std::max(res.max_after_orbit_m, e);
    }
  }
  res.mean_after_orbit_m = sum / n;
  res.rejected = f.stats().rejected;
  return res;
}

TEST(RangeNav, AChaserWithoutGpsConvergesFromRangesToTwoTeammates) {
  const Result r = chase(1000.0, 0.0, 1);
  std::printf("range-only chaser: %.2f km at start, mean %.2f m (max %.2f) after an orbit, %u rejected\n", r.first_km,
              r.mean_after_orbit_m, r.max_after_orbit_m, r.rejected);
  EXPECT_GT(r.first_km, 0.2);
  EXPECT_LT(r.mean_after_orbit_m, 10.0);
}

TEST(RangeNav, TeammatesKnownToAFewMetresStillGiveMetres) {
  const Result r = chase(1000.0, 2.0, 2);
  std::printf("range-only chaser, 2 m teammates: mean %.2f m (max %.2f) after an orbit\n", r.mean_after_orbit_m,
              r.max_after_orbit_m);
  EXPECT_LT(r.mean_after_orbit_m, 15.0);
}

// A corrupt measurement (NaN) is gated out, never fused.
TEST(RangeNav, NaNMeasurementsAreRefused) {
  OrbitEkf<float> f;
  f.initialise(0, {7e6, 0, 0}, {0, 7.5e3, 0}, true);
  EXPECT_FALSE(f.update_range({7e6, 10e3, 0}, std::numeric_limits<double>::quiet_NaN(), 1.0));
  EXPECT_FALSE(f.update_range({7e6, 10e3, 0}, 10e3, std::numeric_limits<double>::infinity()));
  const Vec3 z{std::numeric_limits<double>::quiet_NaN(), 0, 0};
  EXPECT_EQ(f.update(z, nullptr), 2);  // x refused, y and z taken
  EXPECT_TRUE(std::isfinite(f.position().x));
  EXPECT_EQ(f.stats().rejected, 3u);
}

// In plane only (the chaser, docs/navigation.md): a range whose line of
// sight has a cross-track part moves the along-track as a full one would
// and leaves the cross-track (the orbit normal, z here) alone.
TEST(RangeNav, InPlaneOnlyLeavesTheCrossTrackAlone) {
  // Orbit in the x-y plane (normal +z); a teammate 10 km ahead and 1 km out of plane.
  const Vec3 peer{7e6, 10e3, 1e3};
  OrbitEkf<float> full, in_plane;
  full.initialise(0, {7e6, 0, 0}, {0, 7.5e3, 0}, true);
  in_plane.initialise(0, {7e6, 0, 0}, {0, 7.5e3, 0}, true);
  const double rho = norm(Vec3{7e6, 0, 0} - peer);
  ASSERT_TRUE(full.update_range(peer, rho - 20.0, 1.0));  // 20 m closer than predicted
  ASSERT_TRUE(in_plane.update_range(peer, rho - 20.0, 1.0, true));
  EXPECT_GT(full.position().y, 1.0);
  EXPECT_GT(std::fabs(full.position().z), 0.5);  // the full one moves out of plane too
  EXPECT_NEAR(in_plane.position().y, full.position().y, 0.3);
  EXPECT_NEAR(in_plane.position().z, 0.0, 1e-9);
  EXPECT_NEAR(in_plane.velocity().z, 0.0, 1e-9);
}

}  // namespace
