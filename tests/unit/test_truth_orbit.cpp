// The simulator's high-fidelity truth orbits (issue 6, item 2;
// docs/truth-orbits.md): gravity field, atmosphere and drag, SRP and shadow,
// Sun and Moon, the DOP853 integrator and the propagator that combines them.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "port_host/sim/orbit/atmosphere.hpp"
#include "port_host/sim/orbit/dop853.hpp"
#include "port_host/sim/orbit/ephemeris.hpp"
#include "port_host/sim/orbit/gravity_field.hpp"
#include "port_host/sim/orbit/moon.hpp"
#include "port_host/sim/orbit/srp.hpp"
#include "port_host/sim/orbit/sun.hpp"
#include "port_host/sim/orbit/third_body.hpp"
#include "port_host/sim/orbit/truth_propagator.hpp"

namespace {

namespace orb = swarmsat::sim::orbit;
using orb::kDegToRad;
using orb::Vec3;

constexpr double kAlt = 525e3;
constexpr double kA = orb::kWgs84A + kAlt;
constexpr double kEpochJd = 2461406.5;  // 2027-01-01 00:00 UTC

orb::ClassicalElements sso(double e = 0.0) { return {kA, e, 97.5 * kDegToRad, 30.0 * kDegToRad, 0.0, 0.0}; }

// Every force off: the two-body problem with EGM96's GM.
orb::TruthConfig two_body_config() {
  orb::TruthConfig c;
  c.epoch_jd = kEpochJd;
  c.gravity_degree = 0;
  c.gravity_order = 0;
  c.drag = c.srp = c.sun = c.moon = false;
  return c;
}

// The Kepler solution: the state `t` seconds after the elements' epoch.
orb::StateVector kepler(orb::ClassicalElements el, double t, double mu) {
  const double e = el.e;
  const double n = std::sqrt(mu / (el.a_m * el.a_m * el.a_m));
  const double nu0 = el.true_anomaly_rad;
  const double e0 = 2.0 * std::atan(std::sqrt((1 - e) / (1 + e)) * std::tan(nu0 / 2));
  const double m = e0 - e * std::sin(e0) + n * t;
  double ea = m;
  for (int i = 0; i < 30; ++i) ea -= (ea - e * std::sin(ea) - m) / (1 - e * std::cos(ea));
  el.true_anomaly_rad =
      2.0 * std::atan2(std::sqrt(1 + e) * std::sin(ea / 2), std::sqrt(1 - e) * std::cos(ea / 2));
  return orb::state_from_elements(el, mu);
}

double angle_deg(Vec3 a, Vec3 b) {
  return std::atan2(orb::norm(orb::cross(a, b)), orb::dot(a, b)) / kDegToRad;
}

// ---------------------------------------------------------------- gravity

TEST(TruthGravity, Degree2ZonalEqualsTheJ2ClosedForm) {
  const orb::GravityField f(2, 0);
  const double j2 = -std::sqrt(5.0) * orb::GravityField::cbar(2, 0);
  EXPECT_NEAR(j2, 1.08262668e-3, 1e-11);  // EGM96's unnormalised J2 (two_body_j2.hpp)
  const double mu = orb::kEgm96Gm, re = orb::kEgm96Radius;
  for (const Vec3 r : {Vec3{kA, 0, 0}, Vec3{3e6, -4e6, 4.5e6}, Vec3{0, 0, kA}, Vec3{-5e6, 1e6, -4.8e6}}) {
    const double r2 = orb::dot(r, r), rn = std::sqrt(r2), r5 = r2 * r2 * rn;
    const double z2 = r.z * r.z / r2, k = -1.5 * j2 * mu * re * re / r5;
    const Vec3 closed =
        (-mu / (r2 * rn)) * r + Vec3{k * r.x * (1 - 5 * z2), k * r.y * (1 - 5 * z2), k * r.z * (3 - 5 * z2)};
    const Vec3 a = f.accel_ecef(r);
    EXPECT_LT(orb::norm(a - closed), 1e-14 * orb::norm(closed)) << r.x << " " << r.y << " " << r.z;
  }
}

TEST(TruthGravity, Degree2TesseralPotentialMatchesClosedForm) {
  // U_2m = 3·GM·R²/r⁵·(C21·xz + S21·yz + C22·(x² − y²) + 2·S22·xy), unnormalised.
  const orb::GravityField full(2, 2), zonal(2, 0);
  const double n21 = orb::GravityField::normalization(2, 1), n22 = orb::GravityField::normalization(2, 2);
  EXPECT_NEAR(n21, std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_NEAR(n22, std::sqrt(5.0 / 12.0), 1e-15);
  const double c21 = n21 * orb::GravityField::cbar(2, 1), s21 = n21 * orb::GravityField::sbar(2, 1);
  const double c22 = n22 * orb::GravityField::cbar(2, 2), s22 = n22 * orb::GravityField::sbar(2, 2);
  // The thesis' C22 and S22 (digest §1.3, from a JPL field) agree to 1e-4.
  EXPECT_NEAR(c22, 1.57457641956283e-6, 2e-10);
  EXPECT_NEAR(s22, -9.03867945725804e-7, 1e-10);
  const Vec3 r{3.1e6, -4.2e6, 4.4e6};
  const double r2 = orb::dot(r, r), r5 = r2 * r2 * std::sqrt(r2);
  const double expected =
      3.0 * orb::kEgm96Gm * orb::kEgm96Radius * orb::kEgm96Radius / r5 *
      (c21 * r.x * r.z + s21 * r.y * r.z + c22 * (r.x * r.x - r.y * r.y) + 2 * s22 * r.x * r.y);
  // Rounding: the two potentials are ~6e7 J/kg each.
  EXPECT_NEAR(full.potential_ecef(r) - zonal.potential_ecef(r), expected, 3e-8);
}

TEST(TruthGravity, PotentialMatchesADirectLegendreSumToDegree12) {
  // An independent evaluation: U = GM/r·Σ (R/r)^n·P_nm(sin φ)·(C_nm cos mλ + S_nm sin mλ)
  // with the C++17 std::assoc_legendre (no Condon-Shortley phase, as geodesy uses).
  const orb::GravityField f(12, 12);
  for (const Vec3 r : {Vec3{3.1e6, -4.2e6, 4.4e6}, Vec3{-6.0e6, 2.5e6, -2.2e6}, Vec3{1e5, 2e5, 6.9e6}}) {
    const double rn = orb::norm(r), sphi = r.z / rn, lambda = std::atan2(r.y, r.x);
    double sum = 0;
    for (int n = 0; n <= 12; ++n) {
      for (int m = 0; m <= n; ++m) {
        const double nf = orb::GravityField::normalization(n, m);
        const double c = nf * orb::GravityField::cbar(n, m), s = nf * orb::GravityField::sbar(n, m);
        sum += std::pow(orb::kEgm96Radius / rn, n) * std::assoc_legendre(n, m, sphi) *
               (c * std::cos(m * lambda) + s * std::sin(m * lambda));
      }
    }
    const double direct = orb::kEgm96Gm / rn * sum;
    EXPECT_NEAR(f.potential_ecef(r), direct, 1e-7) << r.x;  // ~6e7 J/kg: 2e-15 relative
  }
}

TEST(TruthGravity, AccelerationIsTheGradientOfThePotentialEvenOverThePole) {
  const orb::GravityField f(8, 8), pm(0);
  const double h = 10.0;
  for (const Vec3 r :
       {Vec3{3.1e6, -4.2e6, 4.4e6}, Vec3{0, 0, kA}, Vec3{1.0, -2.0, -kA}, Vec3{-kA, 1e3, 2e3}}) {
    auto u = [&](Vec3 p) { return f.potential_ecef(p) - pm.potential_ecef(p); };
    const Vec3 grad{(u(r + Vec3{h, 0, 0}) - u(r - Vec3{h, 0, 0})) / (2 * h),
                    (u(r + Vec3{0, h, 0}) - u(r - Vec3{0, h, 0})) / (2 * h),
                    (u(r + Vec3{0, 0, h}) - u(r - Vec3{0, 0, h})) / (2 * h)};
    const Vec3 a = f.accel_ecef(r) - pm.accel_ecef(r);
    EXPECT_LT(orb::norm(a - grad), 2e-9) << r.x << " " << r.y << " " << r.z;
    EXPECT_TRUE(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z));
  }
}

TEST(TruthGravity, HigherTermsAt525kmAreTensOfMicroMetresPerSecondSquared) {
  const orb::GravityField f8(8, 8), j2(2, 0), f12(12, 12);
  double max_hi = 0, sum_hi = 0, max_9_12 = 0;
  int count = 0;
  for (double lat = -85; lat <= 85; lat += 10) {
    for (double lon = -180; lon < 180; lon += 15) {
      const double cl = std::cos(lat * kDegToRad);
      const Vec3 r = kA * Vec3{cl * std::cos(lon * kDegToRad), cl * std::sin(lon * kDegToRad),
                               std::sin(lat * kDegToRad)};
      const double hi = orb::norm(f8.accel_ecef(r) - j2.accel_ecef(r));
      max_hi = std::max(max_hi, hi);
      sum_hi += hi;
      max_9_12 = std::max(max_9_12, orb::norm(f12.accel_ecef(r) - f8.accel_ecef(r)));
      ++count;
    }
  }
  std::printf("beyond J2 (8x8) at 525 km: mean %.3g max %.3g m/s^2; degrees 9-12: max %.3g m/s^2\n",
              sum_hi / count, max_hi, max_9_12);
  // J2 itself is ~1.3e-2 m/s² here; the rest of the 8×8 field is 2 orders
  // less (Kaula-rule estimate of its RMS at 525 km: ~1.3e-4 m/s²; cf. M&G
  // Fig. 3.1), degrees 9-12 a few times less again.
  EXPECT_GT(sum_hi / count, 5e-5);
  EXPECT_LT(sum_hi / count, 3e-4);
  EXPECT_LT(max_hi, 6e-4);
  EXPECT_LT(max_9_12, 0.3 * max_hi);
  EXPECT_GT(max_9_12, 1e-6);
}

// ------------------------------------------------------------- atmosphere

TEST(TruthAtmosphere, ExponentialTableReproducesItsRowsAndJoinsItsBands) {
  EXPECT_DOUBLE_EQ(orb::exponential_density(0), 1.225);
  EXPECT_DOUBLE_EQ(orb::exponential_density(500e3), 6.967e-13);
  EXPECT_DOUBLE_EQ(orb::exponential_density(130e3), 8.484e-9);  // digest §9.10
  const double bases[] = {25,  30,  40,  50,  60,  70,  80,  90,  100, 110, 120, 130, 140, 150,
                          180, 200, 250, 300, 350, 400, 450, 500, 600, 700, 800, 900, 1000};
  double worst = 0;
  for (double b : bases) {
    const double below = orb::exponential_density(b * 1e3 - 1e-6), above = orb::exponential_density(b * 1e3);
    worst = std::max(worst, std::abs(below / above - 1.0));
  }
  EXPECT_LT(worst, 0.0015);  // digest §10.2
  // 525 km: 6.967e-13·exp(−25/63.822).
  EXPECT_NEAR(orb::exponential_density(525e3), 4.71e-13, 0.01e-13);
}

TEST(TruthAtmosphere, HarrisPriesterLiesBetweenItsBoundsWithTheBulgeOnTheDaySide) {
  const Vec3 sun = orb::sun_position_eci(kEpochJd);
  const Vec3 s = (1.0 / orb::norm(sun)) * sun;
  // Rotate the sub-solar direction 30° east (about z) to reach the bulge apex.
  const double c = std::cos(30 * kDegToRad), sn = std::sin(30 * kDegToRad);
  const Vec3 apex{c * s.x - sn * s.y, sn * s.x + c * s.y, s.z};
  const double r = orb::kWgs84A + 500e3;
  const double day = orb::harris_priester_density(r * apex, 500e3, sun, 6);
  const double night = orb::harris_priester_density(-r * apex, 500e3, sun, 6);
  EXPECT_NEAR(day, 2.042e-12, 0.01e-12);    // ρ_max at 500 km
  EXPECT_NEAR(night, 3.916e-13, 0.01e-13);  // ρ_min
  // Between rows: exponential interpolation; between the thesis' table and HP.
  const double mid = orb::harris_priester_density(r * apex, 525e3, sun, 6);
  EXPECT_LT(mid, 1.605e-12);  // ρ_max at 520 and 540 km
  EXPECT_GT(mid, 1.267e-12);
  EXPECT_EQ(orb::harris_priester_density(r * apex, 1001e3, sun, 6), 0.0);
}

TEST(TruthAtmosphere, DragOpposesTheAirflowOfACoRotatingAtmosphere) {
  const orb::StateVector s = orb::state_from_elements(sso());
  const double rho = 5e-13, b = 2.2 * 0.01 / 4.0;
  const Vec3 a = orb::drag_accel(s.r, s.v, rho, b);
  const Vec3 v_rel = s.v - orb::cross(Vec3{0, 0, orb::kEarthRotationRate}, s.r);
  EXPECT_NEAR(orb::norm(a), 0.5 * b * rho * orb::dot(v_rel, v_rel), 1e-20);
  EXPECT_LT(orb::dot(a, v_rel), 0.0);
  EXPECT_NEAR(angle_deg(-1.0 * a, v_rel), 0.0, 1e-9);
}

// ------------------------------------------------------------ SRP, shadow

TEST(TruthSrp, FullPressureInSunlightNoneInTheUmbra) {
  EXPECT_NEAR(orb::kSolarPressure1Au, 4.559821181358738e-6, 1e-20);  // digest §10.1
  const double jd = kEpochJd;
  const Vec3 sun = orb::sun_position_eci(jd);
  const Vec3 u = (1.0 / orb::norm(sun)) * sun;
  const double cram = 1.4 * 0.03 / 4.0;
  // Sub-solar point at 525 km: sunlit; the pressure scales as (AU/d)².
  const Vec3 day = kA * u;
  const Vec3 a = orb::srp_accel(day, sun, cram, orb::ShadowModel::kConical);
  const double d = orb::norm(day - sun), scale = std::pow(orb::kAstronomicalUnit / d, 2);
  EXPECT_NEAR(orb::norm(a), 4.559821181358738e-6 * scale * cram, 1e-15);
  EXPECT_NEAR(orb::norm(a), 4.56e-6 * cram, 0.035 * 4.56e-6 * cram);  // |AU/d − 1| < 1.7 %
  EXPECT_NEAR(angle_deg(a, day - sun), 0.0, 1e-9);                    // pushes away from the Sun
  // Anti-solar point: umbra, for both shadow models.
  for (auto m : {orb::ShadowModel::kConical, orb::ShadowModel::kCylindrical}) {
    EXPECT_EQ(orb::norm(orb::srp_accel(-1.0 * day, sun, cram, m)), 0.0);
    EXPECT_EQ(orb::sunlit_fraction(-1.0 * day, sun, m), 0.0);
  }
  EXPECT_EQ(orb::sunlit_fraction(-1.0 * day, sun, orb::ShadowModel::kNone), 1.0);
  // Along the terminator the conical penumbra goes from 0 to 1 continuously.
  Vec3 perp = orb::cross(u, Vec3{0, 0, 1});
  perp = (1.0 / orb::norm(perp)) * perp;
  double prev = 0;
  int partial = 0;
  for (double ang = 160; ang >= 100; ang -= 0.05) {  // from deep shadow towards the day side
    const Vec3 p = kA * (std::cos(ang * kDegToRad) * u + std::sin(ang * kDegToRad) * perp);
    const double nu = orb::sunlit_fraction(p, sun, orb::ShadowModel::kConical);
    EXPECT_GE(nu + 1e-12, prev);
    if (nu > 0 && nu < 1) ++partial;
    prev = nu;
  }
  EXPECT_EQ(prev, 1.0);
  EXPECT_GT(partial, 5);  // ~0.5° of orbit arc (~8 s) of penumbra
}

// --------------------------------------------------------------- Sun, Moon

TEST(TruthEphemeris, SunMatchesMeeusExample25a) {
  // Meeus, Astronomical Algorithms (2nd ed.), Example 25.a: 1992 Oct 13.0 TD:
  // true geometric longitude 199.90988° (mean equinox of date), R = 0.99760775 AU,
  // apparent α = 198.38083°, δ = −7.78507°.
  const orb::SunEphemeris s = orb::sun_ephemeris(2448908.5);
  EXPECT_NEAR(s.ecliptic_longitude_rad / kDegToRad, 199.90988, 0.01);
  EXPECT_NEAR(s.distance_m / orb::kAstronomicalUnit, 0.99760775, 1e-4);
  EXPECT_NEAR(s.right_ascension_rad / kDegToRad, 198.38083, 0.02);
  EXPECT_NEAR(s.declination_rad / kDegToRad, -7.78507, 0.01);
}

TEST(TruthEphemeris, MoonMatchesMeeusExample47a) {
  // Meeus, Example 47.a: 1992 April 12, 0h TD (JD 2448724.5): geometric
  // λ = 133.162655°, β = −3.229126° (mean equinox of date), distance
  // 368409.7 km; apparent α = 134.688470°, δ = 13.768368°.
  const orb::MoonEphemeris m = orb::moon_ephemeris(2448724.5);
  EXPECT_NEAR(m.ecliptic_longitude_rad / kDegToRad, 133.162655, 0.1);
  EXPECT_NEAR(m.ecliptic_latitude_rad / kDegToRad, -3.229126, 0.05);
  EXPECT_NEAR(m.distance_m / 1e3, 368409.7, 500.0);
  const double ra = std::atan2(m.position_m.y, m.position_m.x) / kDegToRad;
  const double dec = std::asin(m.position_m.z / m.distance_m) / kDegToRad;
  EXPECT_NEAR(ra, 134.688470, 0.1);
  EXPECT_NEAR(dec, 13.768368, 0.1);
  std::printf("Moon vs Meeus 47.a: dλ %.4f° dβ %.4f° dr %.0f km\n",
              m.ecliptic_longitude_rad / kDegToRad - 133.162655,
              m.ecliptic_latitude_rad / kDegToRad + 3.229126, m.distance_m / 1e3 - 368409.7);
}

TEST(TruthEphemeris, MoonMovesAQuarterRadianADay) {
  // Digest §10.9: ≈ 0.23-0.25 rad/day.
  const Vec3 a = orb::moon_position_eci(kEpochJd), b = orb::moon_position_eci(kEpochJd + 1.0);
  const double rate = angle_deg(a, b) * kDegToRad;
  EXPECT_GT(rate, 0.19);
  EXPECT_LT(rate, 0.27);
}

TEST(TruthThirdBody, LunisolarTidesAtLeoAreAMicroMetrePerSecondSquared) {
  const Vec3 r{kA, 0, 0};
  const double sun = orb::norm(orb::third_body_accel(r, orb::sun_position_eci(kEpochJd), orb::kMuSun));
  const double moon = orb::norm(orb::third_body_accel(r, orb::moon_position_eci(kEpochJd), orb::kMuMoon));
  // Tidal scale μ·r/d³ (×1 across, ×2 along the line to the body).
  EXPECT_GT(sun, 0.9 * orb::kMuSun * kA / std::pow(1.0167 * orb::kAstronomicalUnit, 3));
  EXPECT_LT(sun, 2.1 * orb::kMuSun * kA / std::pow(0.9833 * orb::kAstronomicalUnit, 3));
  EXPECT_GT(moon, 0.9 * orb::kMuMoon * kA / std::pow(406e6, 3));
  EXPECT_LT(moon, 2.1 * orb::kMuMoon * kA / std::pow(356e6, 3));
  // Far from the body's pull on the Earth itself (the indirect term cancels it).
  EXPECT_LT(sun, 1e-3 * orb::kMuSun / std::pow(orb::kAstronomicalUnit, 2));
}

// ------------------------------------------------------------- integrator

TEST(TruthIntegrator, Dop853MatchesKeplerOverTenOrbitsWithDenseOutputBetweenSteps) {
  const orb::ClassicalElements el{kA, 0.01, 97.5 * kDegToRad, 30 * kDegToRad, 40 * kDegToRad, 0.0};
  orb::TruthPropagator p(el, two_body_config());
  const double period = orb::orbital_period_s(kA, orb::kEgm96Gm);
  double worst_r = 0, worst_v = 0;
  for (double t = 0; t <= 10 * period; t += 37.3) {  // not on the step grid
    const orb::StateVector s = p.state_at(t), k = kepler(el, t, orb::kEgm96Gm);
    worst_r = std::max(worst_r, orb::norm(s.r - k.r));
    worst_v = std::max(worst_v, orb::norm(s.v - k.v));
  }
  const double steps_per_orbit = static_cast<double>(p.stats().accepted) / 10.0;
  std::printf(
      "two-body 10 orbits vs Kepler: max |dr| %.3g m, |dv| %.3g m/s; %.1f steps/orbit, %lld rejected\n",
      worst_r, worst_v, steps_per_orbit, static_cast<long long>(p.stats().rejected));
  EXPECT_LT(worst_r, 0.01);  // 1 cm after 10 orbits
  EXPECT_LT(worst_v, 1e-5);  // 10 µm/s
  EXPECT_GT(steps_per_orbit, 10.0);
}

TEST(TruthIntegrator, TwoBodyConservesEnergyAndAngularMomentumOverTenOrbits) {
  orb::TruthPropagator p(sso(0.001), two_body_config());
  const orb::StateVector s0 = p.state_at(0);
  const double e0 = orb::specific_energy(s0, orb::kEgm96Gm);
  const Vec3 h0 = orb::cross(s0.r, s0.v);
  const double period = orb::orbital_period_s(kA, orb::kEgm96Gm);
  double de = 0, dh = 0;
  for (double t = 0; t <= 10 * period; t += 60.0) {
    const orb::StateVector s = p.state_at(t);
    de = std::max(de, std::abs(orb::specific_energy(s, orb::kEgm96Gm) / e0 - 1.0));
    dh = std::max(dh, orb::norm(orb::cross(s.r, s.v) - h0) / orb::norm(h0));
  }
  std::printf("two-body 10 orbits: max relative energy error %.3g, angular momentum %.3g\n", de, dh);
  EXPECT_LT(de, 1e-11);
  EXPECT_LT(dh, 1e-11);
}

TEST(TruthIntegrator, AnswersDoNotDependOnTheOrderOfQueries) {
  orb::TruthConfig c;
  c.epoch_jd = kEpochJd;
  orb::TruthPropagator a(sso(), c), b(sso(), c);
  const orb::StateVector far = a.state_at(20000.0);
  const orb::StateVector near = a.state_at(1234.5);
  EXPECT_EQ(b.state_at(1234.5).r.x, near.r.x);
  EXPECT_EQ(b.state_at(20000.0).r.x, far.r.x);
  EXPECT_EQ(a.state_at(0).r.x, orb::state_from_elements(sso(), orb::kEgm96Gm).r.x);
}

// ------------------------------------------------------------- validation

// Least-squares slope of the osculating RAAN (deg/day) over `days`, sampled every 120 s.
double raan_rate_deg_day(orb::TruthPropagator& p, double days) {
  double st = 0, so = 0, stt = 0, sto = 0;
  int n = 0;
  const double raan0 = orb::elements_from_state(p.state_at(0), orb::kEgm96Gm).raan_rad;
  for (double t = 0; t <= days * 86400.0; t += 120.0) {
    const double om =
        std::remainder(orb::elements_from_state(p.state_at(t), orb::kEgm96Gm).raan_rad - raan0, 2 * orb::kPi);
    const double td = t / 86400.0, od = om / kDegToRad;
    st += td;
    so += od;
    stt += td * td;
    sto += td * od;
    ++n;
  }
  return (n * sto - st * so) / (n * stt - st * st);
}

TEST(TruthValidation, J2NodalRegressionOfA525kmSsoIsOneDegreeADayEastward) {
  // Digest §10.3. The secular rate −(3/2)·n·J2·(R/p)²·cos i holds for the
  // MEAN semi-major axis; a circular orbit started at its node has an
  // osculating a larger by (3/2)·J2·R²/a·sin²i (first-order short-period
  // term, Kozai 1959), ~9.4 km here, which would make the node 0.48 % faster.
  // So the start state carries that offset, and the mean a is checked too.
  orb::TruthConfig c = two_body_config();
  c.gravity_degree = 2;  // J2 only (C20)
  c.gravity_order = 0;
  c.integrator.rtol = 1e-10;
  const double si = std::sin(97.5 * kDegToRad), re = orb::kEgm96Radius;
  orb::ClassicalElements el = sso();
  el.a_m += 1.5 * orb::kJ2 * re * re / kA * si * si;
  orb::TruthPropagator p(el, c);
  double mean_a = 0;
  const double period = orb::orbital_period_s(kA, orb::kEgm96Gm);
  for (int k = 0; k < 200; ++k)
    mean_a += orb::elements_from_state(p.state_at(period * k / 200.0), orb::kEgm96Gm).a_m / 200.0;
  const double rate = raan_rate_deg_day(p, 3.0);
  const double theory = orb::j2_nodal_rate_rad_s(kA, 0.0, 97.5 * kDegToRad) * 86400.0 / kDegToRad;
  std::printf(
      "J2 nodal rate: %.5f deg/day (first-order theory %.5f, sun-synchronous 0.98565); mean a - %.0f km = "
      "%.0f m\n",
      rate, theory, kA / 1e3, mean_a - kA);
  EXPECT_NEAR(mean_a, kA, 300.0);
  EXPECT_NEAR(rate, theory, 0.002 * theory);  // ±0.2 %: J2² and mean-a residuals
  EXPECT_NEAR(rate, 0.9856, 0.003);
  // With the full field and every force the node still turns with the Sun
  // to within 0.5 % (J4 and the lunisolar terms shift it slightly).
  orb::TruthConfig full;
  full.epoch_jd = kEpochJd;
  full.integrator.rtol = 1e-10;
  orb::TruthPropagator q(el, full);
  const double full_rate = raan_rate_deg_day(q, 2.0);
  std::printf("full-model nodal rate: %.5f deg/day\n", full_rate);
  EXPECT_NEAR(full_rate, 0.9856, 0.005);
}

TEST(TruthValidation, DragDecaysTheSemiMajorAxisAtTheThesisRate) {
  // Digest §10.4: two-body + drag, 4 kg, c_D 2.2, WISE-like 525 km: a falls
  // ≈ 15 km in a year. Exponential table, A = 0.03 m² (the area the thesis
  // leaves open; 0.01 m² gives a third of it).
  orb::TruthConfig c = two_body_config();
  c.drag = true;
  c.atmosphere = orb::AtmosphereModel::kExponential;
  c.cd_area_over_mass = 2.2 * 0.03 / 4.0;
  c.integrator.rtol = 1e-10;
  orb::TruthPropagator p(sso(), c);
  const double days = 2.0;
  const double a0 = orb::elements_from_state(p.state_at(0), orb::kEgm96Gm).a_m;
  const double a1 = orb::elements_from_state(p.state_at(days * 86400.0), orb::kEgm96Gm).a_m;
  const double rate = (a1 - a0) / (days * 86400.0);  // m/s
  // Circular orbit: da/dt = −B·ρ·sqrt(μ a)·(v_rel/v)², v_rel including the co-rotation.
  const double rho = orb::exponential_density(kAlt);
  const double v = std::sqrt(orb::kEgm96Gm / kA);
  const double vrel_over_v =
      std::sqrt(1.0 + 2.0 * orb::kEarthRotationRate * kA / v * std::cos(82.5 * kDegToRad) +
                std::pow(orb::kEarthRotationRate * kA / v, 2) / 2);
  const double theory =
      -c.cd_area_over_mass * rho * std::sqrt(orb::kEgm96Gm * kA) * vrel_over_v * vrel_over_v;
  const double per_year_km = rate * 365.25 * 86400.0 / 1e3;
  std::printf("drag decay: %.4g m/day (theory %.4g), %.2f km/year at the initial rate\n", rate * 86400.0,
              theory * 86400.0, per_year_km);
  EXPECT_LT(rate, 0.0);
  EXPECT_NEAR(rate / theory, 1.0, 0.03);
  // The thesis' ≈15 km/year includes the decay's acceleration as a falls;
  // the initial rate alone gives 12-14 km/year.
  EXPECT_LT(per_year_km, -11.0);
  EXPECT_GT(per_year_km, -16.0);
}

TEST(TruthValidation, FullModelFliesADayQuicklyAndDiffersFromJ2ByKilometres) {
  orb::TruthConfig c;
  c.epoch_jd = kEpochJd;
  orb::TruthPropagator full(sso(0.001), c);
  orb::TwoBodyJ2Propagator j2(orb::state_from_elements(sso(0.001), orb::kEgm96Gm), {5.0, true});
  const auto t0 = std::chrono::steady_clock::now();
  const orb::StateVector s = full.state_at(86400.0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double diff = orb::norm(s.r - j2.state_at(86400.0).r);
  std::printf(
      "full model, 1 day: %lld steps (%lld rejected), %lld evaluations, %.1f ms; |r - r_J2| = %.2f km\n",
      static_cast<long long>(full.stats().accepted), static_cast<long long>(full.stats().rejected),
      static_cast<long long>(full.stats().evaluations), wall * 1e3, diff / 1e3);
  EXPECT_FALSE(full.failed());
  EXPECT_GT(diff, 0.3e3);  // the on-board model drifts by km per day (digest §1.3)
  EXPECT_LT(diff, 50e3);
  // Force magnitudes at the epoch: the order of the truth model's terms.
  const orb::ForceBreakdown f = full.forces(0, full.state_at(0));
  EXPECT_GT(orb::norm(f.drag), 1e-9);
  EXPECT_LT(orb::norm(f.drag), 1e-6);
  EXPECT_LT(orb::norm(f.srp), 1.1e-7);
  EXPECT_GT(orb::norm(f.sun), 1e-7);
  EXPECT_GT(orb::norm(f.moon), 3e-7);
}

TEST(TruthValidation, ConicalShadowSparesTheIntegratorTheEclipseStepCollapse) {
  // Digest §10.11: an on/off (cylindrical) SRP switch makes a variable-step
  // integrator cut its step at eclipse boundaries. At DOP853's defaults the
  // cost is small (a few rejected steps per six orbits, the jump is only
  // 1.6e-7 m/s²), but the conical penumbra keeps the force continuous and
  // costs none.
  auto run = [](orb::ShadowModel m) {
    orb::TruthConfig c = two_body_config();
    c.srp = true;
    c.shadow = m;
    c.cr_area_over_mass = 1.4 * 0.03 / 4.0;
    orb::TruthPropagator p(sso(), c);
    p.state_at(6 * orb::orbital_period_s(kA, orb::kEgm96Gm));
    return p.stats();
  };
  const orb::Dop853::Stats cyl = run(orb::ShadowModel::kCylindrical), con = run(orb::ShadowModel::kConical),
                           none = run(orb::ShadowModel::kNone);
  std::printf(
      "6 orbits two-body + SRP: evaluations none %lld, conical %lld, cylindrical %lld (rejected "
      "%lld/%lld/%lld)\n",
      static_cast<long long>(none.evaluations), static_cast<long long>(con.evaluations),
      static_cast<long long>(cyl.evaluations), static_cast<long long>(none.rejected),
      static_cast<long long>(con.rejected), static_cast<long long>(cyl.rejected));
  EXPECT_GT(cyl.rejected, con.rejected);
  EXPECT_GT(cyl.evaluations, con.evaluations);
}

TEST(TruthValidation, EphemerisCanTabulateTheTruthModel) {
  orb::TruthConfig c;
  c.epoch_jd = kEpochJd;
  const orb::Ephemeris eph(sso(), 6000, c);
  orb::TruthPropagator p(sso(), c);
  double worst = 0;
  for (double t = 3.0; t < 6000; t += 97.0)
    worst = std::max(worst, orb::norm(eph.position_at(t) - p.position_at(t)));
  EXPECT_LT(worst, 1.0);  // Hermite rows at 10 s: well under a metre
  EXPECT_EQ(eph.position_at(0).x, p.position_at(0).x);
}

// A year of two-body + drag (digest §10.4), ~0.5 s: run with
// --gtest_also_run_disabled_tests; the figure is in docs/truth-orbits.md.
TEST(TruthValidation, DISABLED_DragDecayOverAYear) {
  for (double area : {0.01, 0.03}) {
    orb::TruthConfig c = two_body_config();
    c.drag = true;
    c.atmosphere = orb::AtmosphereModel::kExponential;
    c.cd_area_over_mass = 2.2 * area / 4.0;
    c.integrator.rtol = 1e-10;
    orb::TruthPropagator p(sso(), c);
    const double a0 = orb::elements_from_state(p.state_at(0), orb::kEgm96Gm).a_m;
    double prev = a0;
    for (int q = 1; q <= 4; ++q) {
      const double t = q * 365.25 * 86400.0 / 4;
      const double a = orb::elements_from_state(p.state_at(t), orb::kEgm96Gm).a_m;
      p.forget_before(t);
      std::printf("A = %.2f m^2: quarter %d: a fell %.2f km (total %.2f km)\n", area, q, (prev - a) / 1e3,
                  (a0 - a) / 1e3);
      prev = a;
    }
  }
}

}  // namespace
