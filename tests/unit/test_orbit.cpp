// The simulator's first truth orbits and ground-station geometry (issue 4,
// item 3): two-body + J2 RK4 propagator, frames, and a ground station.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "port_host/sim/orbit/frames.hpp"
#include "port_host/sim/orbit/ground_station.hpp"
#include "port_host/sim/orbit/two_body_j2.hpp"

namespace {

namespace orb = swarmsat::sim::orbit;
using orb::kDegToRad;
using orb::Vec3;

constexpr double kAlt = 525e3;
constexpr double kA = orb::kWgs84A + kAlt;
constexpr double kEpochJd = 2461406.5;  // 2027-01-01 00:00 UTC

orb::ClassicalElements sso(double raan_deg = 30.0) {
  orb::ClassicalElements el;
  el.a_m = kA;
  el.e = 0.0;
  el.i_rad = 97.5 * kDegToRad;
  el.raan_rad = raan_deg * kDegToRad;
  el.argp_rad = 0.0;
  el.true_anomaly_rad = 0.0;
  return el;
}

TEST(Orbit, ElementsRoundTrip) {
  orb::ClassicalElements el{7000e3, 0.01, 51.6 * kDegToRad, 120 * kDegToRad, 40 * kDegToRad, 200 * kDegToRad};
  const orb::StateVector s = orb::state_from_elements(el);
  const orb::ClassicalElements b = orb::elements_from_state(s);
  EXPECT_NEAR(b.a_m, el.a_m, 1e-4);
  EXPECT_NEAR(b.e, el.e, 1e-12);
  EXPECT_NEAR(b.i_rad, el.i_rad, 1e-12);
  EXPECT_NEAR(b.raan_rad, el.raan_rad, 1e-12);
  EXPECT_NEAR(b.argp_rad, el.argp_rad, 1e-9);
  EXPECT_NEAR(b.true_anomaly_rad, el.true_anomaly_rad, 1e-9);
  // Circular speed and radius.
  const orb::StateVector c = orb::state_from_elements(sso());
  EXPECT_NEAR(orb::norm(c.r), kA, 1e-6);
  EXPECT_NEAR(orb::norm(c.v), std::sqrt(orb::kMuEarth / kA), 1e-9);
}

TEST(Orbit, PeriodOf525kmCircularOrbit) {
  EXPECT_NEAR(orb::orbital_period_s(kA) / 60.0, 95.1, 0.1);
  // The two-body propagator comes back to its start after one period.
  orb::TwoBodyJ2Propagator p(sso(), {1.0, false});
  const orb::StateVector s0 = p.state_at(0);
  const orb::StateVector s1 = p.state_at(orb::orbital_period_s(kA));
  EXPECT_LT(orb::norm(s1.r - s0.r), 1.0);  // metres
}

TEST(Orbit, TwoBodyConservesEnergyAndAngularMomentumOverADay) {
  orb::ClassicalElements el = sso();
  el.e = 0.001;
  orb::TwoBodyJ2Propagator p(el, {1.0, false});
  const orb::StateVector s0 = p.state_at(0);
  const double e0 = orb::specific_energy(s0);
  const Vec3 h0 = orb::cross(s0.r, s0.v);
  const orb::StateVector s1 = p.state_at(86400.0);
  EXPECT_LT(std::abs(orb::specific_energy(s1) - e0) / std::abs(e0), 1e-9);
  EXPECT_LT(orb::norm(orb::cross(s1.r, s1.v) - h0) / orb::norm(h0), 1e-9);
}

TEST(Orbit, QueriesAreIndependentOfTheirHistory) {
  orb::TwoBodyJ2Propagator a(sso(), {5.0, true});
  orb::TwoBodyJ2Propagator b(sso(), {5.0, true});
  for (double t = 0; t < 3000; t += 0.7) (void)a.state_at(t);
  const orb::StateVector sa = a.state_at(3000.3);
  const orb::StateVector sb = b.state_at(3000.3);
  EXPECT_EQ(sa.r.x, sb.r.x);
  EXPECT_EQ(sa.r.y, sb.r.y);
  EXPECT_EQ(sa.v.z, sb.v.z);
  // Backwards re-propagates from the epoch and gives the same answer.
  const orb::StateVector back = a.state_at(100.0);
  orb::TwoBodyJ2Propagator c(sso(), {5.0, true});
  EXPECT_EQ(back.r.x, c.state_at(100.0).r.x);
}

TEST(Orbit, J2NodalRegressionOfSunSynchronousOrbit) {
  // Secular rate from the formula ...
  const double rate_deg_day = orb::j2_nodal_rate_rad_s(kA, 0.0, 97.5 * kDegToRad) / kDegToRad * 86400.0;
  EXPECT_NEAR(rate_deg_day, 0.9856, 0.02 * 0.9856);
  // ... and from the integrated orbit: a least-squares line through the
  // osculating RAAN sampled every minute over three days (averages the
  // short-period J2 terms out).
  orb::TwoBodyJ2Propagator p(sso(), {5.0, true});
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  const double raan0 = orb::elements_from_state(p.state_at(0)).raan_rad;
  for (double t = 0; t <= 3 * 86400.0; t += 60.0) {
    double d = orb::elements_from_state(p.state_at(t)).raan_rad - raan0;
    d = std::remainder(d, 2 * orb::kPi);
    const double x = t / 86400.0, y = d / kDegToRad;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(slope, 0.9856, 0.02 * 0.9856);
}

TEST(Frames, GmstAtKnownEpochs) {
  // J2000.0 (2000-01-01 12:00 UT1): 280.46061837°.
  EXPECT_NEAR(orb::gmst_rad(orb::kJdJ2000) / kDegToRad, 280.46061837, 1e-6);
  // Vallado example 3-5: 1992-08-20 12:14 UT1 -> 152.578788°.
  const double jd = 2448855.009722;
  EXPECT_NEAR(orb::gmst_rad(jd) / kDegToRad, 152.578788, 1e-3);
  // One sidereal day later the same angle.
  EXPECT_NEAR(std::remainder(orb::gmst_rad(kEpochJd + 86164.0905 / 86400.0) - orb::gmst_rad(kEpochJd),
                             2 * orb::kPi),
              0.0, 1e-6);
}

TEST(Frames, EciEcefRoundTripAndGeodetic) {
  const Vec3 r{7000e3, -1200e3, 3000e3};
  const double g = 1.234;
  const Vec3 back = orb::ecef_to_eci(orb::eci_to_ecef(r, g), g);
  EXPECT_NEAR(orb::norm(back - r), 0.0, 1e-6);
  // The equator at Greenwich, the pole.
  const Vec3 e = orb::geodetic_to_ecef({0, 0, 0});
  EXPECT_NEAR(e.x, orb::kWgs84A, 1e-6);
  const Vec3 np = orb::geodetic_to_ecef({90 * kDegToRad, 0, 0});
  EXPECT_NEAR(np.z, 6356752.314245, 1e-3);
  // Round trip for Stanford at 100 m and a satellite altitude.
  for (double alt : {100.0, 525e3}) {
    const orb::Geodetic s{37.4275 * kDegToRad, -122.1697 * kDegToRad, alt};
    const orb::Geodetic b = orb::ecef_to_geodetic(orb::geodetic_to_ecef(s));
    EXPECT_NEAR(b.lat_rad, s.lat_rad, 1e-10);
    EXPECT_NEAR(b.lon_rad, s.lon_rad, 1e-12);
    EXPECT_NEAR(b.alt_m, alt, 1e-3);
  }
}

TEST(Frames, LookAnglesOverheadAndNorth) {
  const orb::Geodetic site{37.4275 * kDegToRad, -122.1697 * kDegToRad, 30};
  const orb::Geodetic above{site.lat_rad, site.lon_rad, 525e3};
  const orb::LookAngles z = orb::look_angles(site, orb::geodetic_to_ecef(above));
  EXPECT_NEAR(z.elevation_rad / kDegToRad, 90.0, 1e-6);
  EXPECT_NEAR(z.range_m, 525e3 - 30, 1e-3);
  const orb::Geodetic north{site.lat_rad + 5 * kDegToRad, site.lon_rad, 525e3};
  const orb::LookAngles n = orb::look_angles(site, orb::geodetic_to_ecef(north));
  EXPECT_NEAR(std::remainder(n.azimuth_rad, 2 * orb::kPi) / kDegToRad, 0.0, 1e-6);
  EXPECT_GT(n.elevation_rad, 0.0);
  const orb::Geodetic east{site.lat_rad, site.lon_rad + 3 * kDegToRad, 0};
  EXPECT_NEAR(orb::look_angles(site, orb::geodetic_to_ecef(east)).azimuth_rad / kDegToRad, 90.0, 2.0);
  // Earth blocks a link through its centre, not one above the limb.
  EXPECT_FALSE(orb::line_of_sight({7e6, 0, 0}, {-7e6, 0, 0}, orb::kWgs84A));
  EXPECT_TRUE(orb::line_of_sight({7e6, 0, 0}, {7e6, 1e6, 0}, orb::kWgs84A));
}

TEST(GroundStation, StanfordSeesA525kmSsoAFewTimesADay) {
  const orb::GroundStation stanford{"Stanford", 37.4275, -122.1697, 30.0, 10.0, 0.0};
  orb::TwoBodyJ2Propagator p(sso(), {5.0, true});
  struct Pass {
    double start, end, max_el_deg;
  };
  std::vector<Pass> passes;
  bool in = false;
  const double dt = 5.0;
  for (double t = 0; t <= 86400.0; t += dt) {
    const Vec3 r = p.position_at(t);
    const double jd = orb::julian_date_after(kEpochJd, t);
    const bool vis = stanford.visible(r, jd);
    const double el = stanford.elevation_deg(r, jd);
    if (vis && !in) passes.push_back({t, t, el});
    if (vis) {
      passes.back().end = t;
      passes.back().max_el_deg = std::max(passes.back().max_el_deg, el);
      // Slant range at >= 10° elevation from 525 km: 525 .. ~1700 km.
      const double rng = stanford.range_m(r, jd);
      EXPECT_GT(rng, 500e3);
      EXPECT_LT(rng, 1800e3);
    }
    in = vis;
  }
  ASSERT_GE(passes.size(), 2u);
  EXPECT_LE(passes.size(), 8u);
  double longest = 0;
  for (const Pass& ps : passes) {
    const double minutes = (ps.end - ps.start) / 60.0;
    EXPECT_GT(minutes, 0.0);
    EXPECT_LT(minutes, 9.0);  // horizon-to-horizon above 10°: at most ≈7.7 min
    longest = std::max(longest, minutes);
  }
  EXPECT_GT(longest, 3.0);
}

}  // namespace
