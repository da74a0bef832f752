// On-board navigation (issue 6 item 4, firmware/nav): the force model's
// pieces, time and frames, and the orbit EKF against same-model truth with
// the Browne thesis' noise (10 m / 1 m/s), the float filter against its
// double oracle, position-only fixes, a 20-minute outage and a 30-orbit run.
// Truth here is the filter's own force model integrated with RK4 at 1 s in
// double (the thesis' T1 case); the high-fidelity truth of the simulator is
// the scenario-level test.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "firmware/nav/atmosphere.hpp"
#include "firmware/nav/constants.hpp"
#include "firmware/nav/force_model.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"
#include "firmware/nav/time_frames.hpp"
#include "support/same_model_truth.hpp"

namespace {

using namespace swarmsat::nav;

constexpr double kDeg = kPi / 180.0;
constexpr double kJd0 = 2461406.5;  // 2027-01-01T00:00Z

// ------------------------------------------------------------------ pieces

TEST(NavPieces, DensityTableAndContinuity) {
  EXPECT_NEAR(exponential_density(500e3), 6.967e-13, 1e-16);
  EXPECT_NEAR(exponential_density(0.0), 1.225, 1e-12);
  EXPECT_NEAR(exponential_density(500e3f) / 6.967e-13f, 1.0f, 1e-5f);  // the float version
  // Every band joins the next within 0.15 % once 130 km is 8.484e-9 (digest §10.2).
  const double edges[] = {25, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 180, 200, 250,
                          300, 350, 400, 450, 500, 600, 700, 800, 900, 1000};
  for (double e : edges) {
    const double below = exponential_density(e * 1000 - 1e-3), above = exponential_density(e * 1000);
    EXPECT_NEAR(below / above, 1.0, 0.0015) << e << " km";
  }
}

TEST(NavPieces, GmstAndFramesRoundTrip) {
  EXPECT_NEAR(gmst_rad(kJ2000Jd) / kDeg, 280.46061837, 1e-8);
  EXPECT_NEAR(julian_date_of_gps(0, 18.0), kGpsEpochJd, 1e-12);  // GPS epoch, 18 leap seconds later in UTC terms
  const Vec3 r{6.9e6, -1.2e6, 0.4e6}, v{1200, 7000, 1500};
  Vec3 ri, vi, re, ve;
  ecef_to_eci(1.234, r, v, ri, vi);
  eci_to_ecef(1.234, ri, vi, re, ve);
  EXPECT_NEAR(norm(re - r), 0, 1e-6);
  EXPECT_NEAR(norm(ve - v), 0, 1e-9);
  // A point fixed on the Earth moves at w x r in the inertial frame.
  ecef_to_eci(0, {kEarthRadius, 0, 0}, {0, 0, 0}, ri, vi);
  EXPECT_NEAR(vi.y, kEarthRate * kEarthRadius, 1e-9);
}

TEST(NavPieces, SunAndMoonPositions) {
  // The Sun at J2000.0: RA 281.3 deg, dec -23.0 deg, 0.9833 AU (Astronomical Almanac).
  const Vec3 s = sun_position(kJ2000Jd);
  EXPECT_NEAR(norm(s) / kAu, 0.9833, 0.0005);
  EXPECT_NEAR(std::atan2(s.y, s.x) / kDeg + 360, 281.3, 0.2);
  EXPECT_NEAR(std::asin(s.z / norm(s)) / kDeg, -23.0, 0.2);
  // The Moon: 356 000 .. 407 000 km, about 13.2 deg per day along its orbit.
  for (int d = 0; d < 30; ++d) {
    const Vec3 m0 = moon_position(kJd0 + d), m1 = moon_position(kJd0 + d + 1);
    EXPECT_GT(norm(m0), 3.55e8);
    EXPECT_LT(norm(m0), 4.08e8);
    const double ang = std::acos(dot(m0, m1) / (norm(m0) * norm(m1))) / kDeg;
    EXPECT_GT(ang, 11.0);
    EXPECT_LT(ang, 15.5);
  }
}

TEST(NavPieces, ForceModelTermsHaveTheirSizes) {
  const ForceEnv env{sun_position(kJd0), moon_position(kJd0)};
  const Vec3 r{kEarthRadius + 525e3, 0, 0}, v{0, 7600, 0};
  ForceTerms only_kepler{false, false, false, false};
  const ForceParams p{0.01, 5e-8};
  const double g = norm(acceleration(r, v, p, env, only_kepler).total);
  EXPECT_NEAR(g, kMuEarth / dot(r, r), 1e-9);
  // J2 at the equator: 1.5 J2 (R/r)^2 g ~ 1.4e-2 m/s^2.
  ForceTerms j2{true, false, false, false};
  const double aj2 = norm(acceleration(r, v, p, env, j2).total - acceleration(r, v, p, env, only_kepler).total);
  EXPECT_NEAR(aj2, 1.5 * kJ2 * g * std::pow(kEarthRadius / norm(r), 2), 1e-6);
  // Drag per unit B at 525 km: 0.5 rho v^2 ~ 1.6e-5 (m/s^2 per m^2/kg), against the motion.
  const Acceleration a = acceleration(r, v, p, env);
  EXPECT_GT(norm(a.per_drag_b), 5e-6);
  EXPECT_LT(norm(a.per_drag_b), 5e-5);
  EXPECT_LT(dot(a.per_drag_b, v), 0);
  // SRP per unit C is a unit vector away from the Sun when sunlit; nothing in the umbra.
  if (a.sunlit) {
    EXPECT_NEAR(norm(a.per_srp_c), 1.0, 1e-12);
  }
  const Vec3 shadow = sun_position(kJd0) * (-(kEarthRadius + 525e3) / norm(sun_position(kJd0)));
  EXPECT_FALSE(sunlit(shadow, env.sun));
  EXPECT_EQ(norm(acceleration(shadow, v, p, env).per_srp_c), 0.0);
}

// --------------------------------------------------------------- the filter

struct Truth {
  std::vector<Vec3> r, v;  // at t = 0, 1, 2, ... s
};

Vec3 sso_position() { return {kEarthRadius + 525e3, 0, 0}; }
Vec3 sso_velocity() {
  const double a = kEarthRadius + 525e3, vc = std::sqrt(kMuEarth / a), i = 97.5 * kDeg;
  return {0, vc * std::cos(i), vc * std::sin(i)};
}
double period_s() { return 2 * kPi * std::sqrt(std::pow(kEarthRadius + 525e3, 3) / kMuEarth); }

ForceEnv env_at(double t) { return {sun_position(kJd0 + t / 86400), moon_position(kJd0 + t / 86400)}; }

// The same model, RK4 at 1 s in double with the whole acceleration at every
// stage (not the filter's split), with the "true" parameters.
Truth make_truth(double seconds, const ForceParams& p) {
  Truth t;
  Vec3 r = sso_position(), v = sso_velocity();
  ForceEnv env = env_at(0);
  for (int s = 0; s <= static_cast<int>(seconds); ++s) {
    if (s % 60 == 0) env = env_at(s);
    t.r.push_back(r);
    t.v.push_back(v);
    swarmsat::test::same_model_rk4_step(r, v, p, env);
  }
  return t;
}

const ForceParams kTrueParams{0.015, 6.5e-8};  // B = 2.2 * 0.03 m^2 / 4.4 kg; C_srp for 0.03 m^2, c_R 1.4

struct RunOptions {
  bool velocity = true;
  double outage_from_s = -1, outage_to_s = -1;
};

struct RunResult {
  std::vector<double> est_err, raw_err;  // per second, position, m
  std::vector<Vec3> est;
  double drag_b = 0, srp_c = 0;
  uint32_t rejected = 0;
};

template <class T>
RunResult run_filter(const Truth& truth, const RunOptions& o, uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  EkfConfig c;  // a priori B and C_srp off: 0.01 and 5e-8 against 0.015 and 6.5e-8
  OrbitEkf<T> f(c);
  RunResult out;
  ForceEnv env = env_at(0);
  for (size_t s = 0; s < truth.r.size(); ++s) {
    if (s % 60 == 0) env = env_at(static_cast<double>(s));
    const Vec3 zr = truth.r[s] + Vec3{n01(rng), n01(rng), n01(rng)} * c.sigma_pos_m;
    const Vec3 zv = truth.v[s] + Vec3{n01(rng), n01(rng), n01(rng)} * c.sigma_vel_mps;
    const bool out_of_view = static_cast<double>(s) >= o.outage_from_s && static_cast<double>(s) < o.outage_to_s;
    if (!f.initialised()) {
      f.initialise(static_cast<double>(s), zr, o.velocity ? zv : sso_velocity() * 1.01, o.velocity);
    } else {
      f.predict_to(static_cast<double>(s), env);
      if (!out_of_view) f.update(zr, o.velocity ? &zv : nullptr);
    }
    out.est_err.push_back(norm(f.position() - truth.r[s]));
    out.raw_err.push_back(norm(zr - truth.r[s]));
    out.est.push_back(f.position());
  }
  out.drag_b = f.params().drag_b;
  out.srp_c = f.params().srp_c;
  out.rejected = f.stats().rejected;
  return out;
}

double mean(const std::vector<double>& v, size_t from, size_t to) {
  double s = 0;
  for (size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}
double beats_fraction(const RunResult& r, size_t from, size_t to) {
  size_t n = 0;
  for (size_t i = from; i < to; ++i) n += r.est_err[i] < r.raw_err[i] ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(to - from);
}

class NavFilter : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { truth_ = new Truth(make_truth(10 * period_s(), kTrueParams)); }
  static void TearDownTestSuite() { delete truth_; }
  static Truth* truth_;
};
Truth* NavFilter::truth_ = nullptr;

TEST_F(NavFilter, PositionAndVelocityFixesBeatTheRawFixesAfterAQuarterOrbit) {
  const RunResult r = run_filter<float>(*truth_, {});
  const size_t warm = static_cast<size_t>(period_s() / 4), end = r.est_err.size();
  const double est = mean(r.est_err, warm, end), raw = mean(r.raw_err, warm, end);
  const double beats = beats_fraction(r, warm, end);
  RecordProperty("mean_est_m", std::to_string(est));
  RecordProperty("beats", std::to_string(beats));
  std::printf("pos+vel, float: mean error %.2f m vs raw %.2f m (%.1fx), beats raw %.2f %% over 10 orbits\n", est,
              raw, raw / est, 100 * beats);
  EXPECT_LE(est, raw / 5);  // the thesis: about 5x below the sensor
  EXPECT_GE(beats, 0.96);   // thesis T1: 96.04 %
}

TEST_F(NavFilter, FloatFilterAgreesWithItsDoubleOracle) {
  const RunResult f = run_filter<float>(*truth_, {});
  const RunResult d = run_filter<double>(*truth_, {});
  double sum = 0, worst = 0;
  for (size_t i = 0; i < f.est.size(); ++i) {
    const double e = norm(f.est[i] - d.est[i]);
    sum += e * e;
    worst = std::max(worst, e);
  }
  const double rms = std::sqrt(sum / static_cast<double>(f.est.size()));
  std::printf("float vs double oracle over 10 orbits: RMS %.2e m, worst %.2e m; B %.6f vs %.6f\n", rms, worst,
              f.drag_b, d.drag_b);
  EXPECT_LT(rms, 0.5);
  EXPECT_LT(worst, 2.0);
}

TEST_F(NavFilter, PositionOnlyFixesConvergeWithinHalfAnOrbit) {
  RunOptions o;
  o.velocity = false;
  const RunResult r = run_filter<float>(*truth_, o);
  const size_t half = static_cast<size_t>(period_s() / 2), end = r.est_err.size();
  const double est = mean(r.est_err, half, end), raw = mean(r.raw_err, half, end);
  std::printf("position only: mean error %.2f m vs raw %.2f m after half an orbit\n", est, raw);
  EXPECT_LE(est, raw / 2);  // the thesis: 1/3 to 1/2 of raw
}

TEST_F(NavFilter, RecoversWithinAQuarterOrbitAfterATwentyMinuteOutage) {
  RunOptions o;
  o.outage_from_s = 2 * period_s();
  o.outage_to_s = o.outage_from_s + 1200;
  const RunResult r = run_filter<float>(*truth_, o);
  const size_t back = static_cast<size_t>(o.outage_to_s + period_s() / 4);
  const double est = mean(r.est_err, back, back + 1000), raw = mean(r.raw_err, back, back + 1000);
  const double coast = r.est_err[static_cast<size_t>(o.outage_to_s) - 1];
  std::printf("outage: %.1f m after 20 min coasting; %.2f m vs raw %.2f m a quarter orbit after\n", coast, est, raw);
  EXPECT_LE(est, raw / 4);
  EXPECT_EQ(r.rejected, 0u);
}

TEST(NavFilterLong, StableOverThirtyOrbits) {
  const Truth t = make_truth(30 * period_s(), kTrueParams);
  const RunResult r = run_filter<float>(t, {}, 11);
  const size_t p = static_cast<size_t>(period_s()), end = r.est_err.size();
  const double first = mean(r.est_err, p / 4, p), last = mean(r.est_err, end - p, end);
  const double raw = mean(r.raw_err, end - p, end);
  std::printf("30 orbits: mean error %.2f m in orbit 1, %.2f m in orbit 30 (raw %.2f m); B %.6f, C_srp %.4g\n", first,
              last, raw, r.drag_b, r.srp_c);
  EXPECT_LE(last, raw / 5);
  EXPECT_LE(last, 2 * first + 1.0);  // no divergence
}

}  // namespace
