// The Sun's position (Astronomical Almanac low-precision formula) and the
// Earth's shadow (conical and cylindrical) for the power model (issue 5,
// item 1; docs/power-model.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "port_host/sim/orbit/frames.hpp"
#include "port_host/sim/orbit/sun.hpp"
#include "port_host/sim/orbit/two_body_j2.hpp"

namespace {

namespace orb = swarmsat::sim::orbit;
using orb::kDegToRad;
using orb::kRadToDeg;
using orb::Vec3;

constexpr double kAlt = 525e3;
constexpr double kA = orb::kWgs84A + kAlt;

double wrap180(double deg) {
  deg = std::fmod(deg + 180.0, 360.0);
  return (deg < 0 ? deg + 360.0 : deg) - 180.0;
}

// Meeus, Astronomical Algorithms (2nd ed.), example 25.a: 1992 October 13.0
// TD (JD 2448908.5), apparent α = 13h13m31.4s = 198.38083°,
// δ = −7°47'06" = −7.78507°, R = 0.99766 AU (from the full theory).
TEST(Sun, MatchesMeeusExample25a) {
  const orb::SunEphemeris s = orb::sun_ephemeris(2448908.5);
  EXPECT_NEAR(wrap180(s.right_ascension_rad * kRadToDeg - 198.38083), 0.0, 0.02);
  EXPECT_NEAR(s.declination_rad * kRadToDeg, -7.78507, 0.02);
  EXPECT_NEAR(s.distance_m / orb::kAstronomicalUnit, 0.99766, 2e-4);
  EXPECT_NEAR(orb::norm(s.direction), 1.0, 1e-12);
}

// Equinox and solstice instants of 2024 (UTC, from the almanac's tables:
// March equinox 2024-03-20 03:06, June solstice 2024-06-20 20:51): the Sun
// crosses RA 0 h / δ 0° and reaches RA 6 h / δ = ε = 23.436°.
TEST(Sun, EquinoxAndSolstice2024) {
  const double jd_march = 2460389.5 + (3 * 60 + 6) / 1440.0;
  const orb::SunEphemeris m = orb::sun_ephemeris(jd_march);
  EXPECT_NEAR(wrap180(m.right_ascension_rad * kRadToDeg), 0.0, 0.05);
  EXPECT_NEAR(m.declination_rad * kRadToDeg, 0.0, 0.05);

  const double jd_june = 2460481.5 + (20 * 60 + 51) / 1440.0;
  const orb::SunEphemeris j = orb::sun_ephemeris(jd_june);
  EXPECT_NEAR(j.right_ascension_rad * kRadToDeg, 90.0, 0.05);
  EXPECT_NEAR(j.declination_rad * kRadToDeg, 23.436, 0.02);
}

// Perihelion (2024-01-03) and aphelion (2024-07-05): 0.98331 / 1.01673 AU.
TEST(Sun, DistanceAtPerihelionAndAphelion) {
  EXPECT_NEAR(orb::sun_ephemeris(2460312.5).distance_m / orb::kAstronomicalUnit, 0.98331, 3e-4);
  EXPECT_NEAR(orb::sun_ephemeris(2460496.5).distance_m / orb::kAstronomicalUnit, 1.01673, 3e-4);
}

TEST(Eclipse, GeometryBasics) {
  const Vec3 sun = orb::sun_position_eci(2461406.5);
  const Vec3 s = (1.0 / orb::norm(sun)) * sun;
  // Day side, night side, and inside the Earth.
  EXPECT_EQ(orb::eclipse_fraction(kA * s, sun), 0.0);
  EXPECT_EQ(orb::eclipse_fraction(-kA * s, sun), 1.0);
  EXPECT_EQ(orb::eclipse_fraction(0.5 * orb::kWgs84A * s, sun), 1.0);
  EXPECT_EQ(orb::eclipse_fraction_cylindrical(kA * s, sun), 0.0);
  EXPECT_EQ(orb::eclipse_fraction_cylindrical(-kA * s, sun), 1.0);

  // Crossing the shadow's edge behind the Earth, sideways: the fraction
  // rises monotonically from 0 to 1 over the penumbra, and the cylinder's
  // edge (at R) lies inside the penumbra.
  const Vec3 side = orb::cross(s, Vec3{0, 0, 1});
  const Vec3 u = (1.0 / orb::norm(side)) * side;
  const double behind = std::sqrt(kA * kA - orb::kWgs84A * orb::kWgs84A);
  double prev = 1.0;
  double first_partial = -1, last_partial = -1;
  for (double d = orb::kWgs84A - 60e3; d <= orb::kWgs84A + 60e3; d += 100.0) {
    const double f = orb::eclipse_fraction(-behind * s + d * u, sun);
    EXPECT_LE(f, prev + 1e-12);
    prev = f;
    if (f > 0 && f < 1) {
      if (first_partial < 0) first_partial = d;
      last_partial = d;
    }
  }
  EXPECT_EQ(prev, 0.0);
  ASSERT_GT(first_partial, 0);
  EXPECT_LT(first_partial, orb::kWgs84A);
  EXPECT_GT(last_partial, orb::kWgs84A);
  // Penumbra width at ~2300 km behind the limb: 2 · 2300 km · tan(0.267°) ≈ 21 km
  // plus the Sun's offset; tens of km.
  EXPECT_GT(last_partial - first_partial, 10e3);
  EXPECT_LT(last_partial - first_partial, 60e3);
}

struct EclipseStats {
  double umbra_s = 0;      // fraction == 1
  double penumbra_s = 0;   // 0 < fraction < 1
  double shadow_s = 0;     // ∫ fraction dt
  double cylinder_s = 0;   // cylindrical shadow
  double period_s = 0;
  double beta_rad = 0;
};

EclipseStats fly_one_orbit(const orb::ClassicalElements& el, double jd0) {
  EclipseStats st;
  st.period_s = orb::orbital_period_s(el.a_m);
  orb::TwoBodyJ2Propagator p(el, {1.0, false});
  const orb::StateVector s0 = p.state_at(0);
  st.beta_rad = orb::beta_angle_rad(s0.r, s0.v, orb::sun_direction_eci(jd0));
  const double h = 1.0;
  for (double t = 0; t < st.period_s; t += h) {
    const double jd = orb::julian_date_after(jd0, t);
    const Vec3 r = p.position_at(t);
    const Vec3 sun = orb::sun_position_eci(jd);
    const double f = orb::eclipse_fraction(r, sun);
    st.shadow_s += f * h;
    if (f >= 1.0) st.umbra_s += h;
    else if (f > 0) st.penumbra_s += h;
    st.cylinder_s += orb::eclipse_fraction_cylindrical(r, sun) * h;
  }
  return st;
}

// Analytic shadow time of a circular orbit in the cylindrical model:
// (P/π) · acos( sqrt(h² + 2Rh) / ((R + h) cos β) ).
double cylinder_eclipse_s(double period_s, double beta_rad) {
  const double r = orb::kWgs84A, h = kAlt;
  const double x = std::sqrt(h * h + 2 * r * h) / ((r + h) * std::cos(beta_rad));
  return x >= 1 ? 0.0 : period_s / orb::kPi * std::acos(x);
}

// A 525 km sun-synchronous orbit whose node is at the Sun's right
// ascension (a noon-midnight orbit): β ≈ 3° on 2027-01-01. Eclipse ≈ 35.6
// min of the 95.1 min orbit; the penumbra ≈ 8-9 s on each side.
TEST(Eclipse, NightSideOf525kmOrbitLasts35Minutes) {
  const double jd0 = 2461406.5;  // 2027-01-01 00:00 UTC
  const orb::SunEphemeris sun = orb::sun_ephemeris(jd0);
  orb::ClassicalElements el{kA, 0.0, 97.5 * kDegToRad, sun.right_ascension_rad, 0.0, 0.0};
  const EclipseStats st = fly_one_orbit(el, jd0);
  EXPECT_NEAR(st.period_s / 60.0, 95.1, 0.1);
  EXPECT_LT(std::fabs(st.beta_rad * kRadToDeg), 5.0);
  const double expect_s = cylinder_eclipse_s(st.period_s, st.beta_rad);
  EXPECT_NEAR(expect_s / 60.0, 35.6, 0.3);
  EXPECT_NEAR(st.cylinder_s, expect_s, 3.0);       // 1 s sampling
  EXPECT_NEAR(st.shadow_s, st.cylinder_s, 6.0);    // the cone's mean shadow ≈ the cylinder's
  EXPECT_NEAR(st.umbra_s / 60.0, 35.3, 0.5);
  EXPECT_GT(st.penumbra_s, 12.0);                  // two penumbra crossings
  EXPECT_LT(st.penumbra_s, 24.0);
  std::printf("525 km, beta %.2f deg: period %.2f min, umbra %.2f min, penumbra %.0f s, "
              "cylinder %.2f min (analytic %.2f)\n",
              st.beta_rad * kRadToDeg, st.period_s / 60, st.umbra_s / 60, st.penumbra_s, st.cylinder_s / 60,
              expect_s / 60);
}

// At β = 30° the shadow shortens to ~33.7 min; above β* = asin(R/(R+h)) =
// 67.5° there is none (a dawn-dusk orbit with its normal on the Sun).
TEST(Eclipse, ShortensWithBetaAndVanishesAboveBetaStar) {
  const double jd0 = 2461406.5;
  const Vec3 s = orb::sun_direction_eci(jd0);
  // Orbit normal n = (sin i sin Ω, −sin i cos Ω, cos i) placed on a chosen
  // direction: i = acos(n_z), Ω = atan2(n_x, −n_y).
  auto orbit_with_normal = [&](Vec3 n) {
    n = (1.0 / orb::norm(n)) * n;
    return orb::ClassicalElements{kA, 0.0, std::acos(n.z), std::atan2(n.x, -n.y), 0.0, 0.0};
  };
  // Normal tilted 60° from the Sun (β = 30°), within the plane of s and z.
  const Vec3 z{0, 0, 1};
  Vec3 perp = orb::cross(orb::cross(s, z), s);
  perp = (1.0 / orb::norm(perp)) * perp;
  const Vec3 n30 = std::cos(60 * kDegToRad) * s + std::sin(60 * kDegToRad) * perp;
  const EclipseStats b30 = fly_one_orbit(orbit_with_normal(n30), jd0);
  EXPECT_NEAR(b30.beta_rad * kRadToDeg, 30.0, 0.1);
  EXPECT_NEAR(b30.cylinder_s, cylinder_eclipse_s(b30.period_s, b30.beta_rad), 3.0);
  EXPECT_NEAR(b30.shadow_s / 60.0, 33.7, 0.2);
  std::printf("beta %.2f deg: shadow %.2f min, umbra %.2f min, penumbra %.0f s, cylinder %.2f min (analytic %.2f)\n",
              b30.beta_rad * kRadToDeg, b30.shadow_s / 60, b30.umbra_s / 60, b30.penumbra_s, b30.cylinder_s / 60,
              cylinder_eclipse_s(b30.period_s, b30.beta_rad) / 60);

  const EclipseStats b90 = fly_one_orbit(orbit_with_normal(s), jd0);
  EXPECT_NEAR(b90.beta_rad * kRadToDeg, 90.0, 0.1);
  EXPECT_EQ(b90.shadow_s, 0.0);
  EXPECT_EQ(b90.cylinder_s, 0.0);
}

}  // namespace
