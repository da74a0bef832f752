// The on-board orbit EKF (firmware/nav) against the simulator's
// high-fidelity truth (port_host/sim/orbit/truth_propagator: EGM96 8x8,
// Harris-Priester drag, SRP with a conical shadow, Sun and Moon, DOP853),
// with the filter's model (J2, exponential drag) a level below: the issue 6
// acceptance with fixes at 1 Hz, in the Browne thesis' two noise cases
// (10 m / 0.3 m/s and 100 m / 1 m/s, 1 sigma per axis):
//  - the estimate beats the raw fix >= 92 % of the time in position after
//    half an orbit of warm-up (thesis T2: 92.24 % with 15 s fixes);
//  - position-only fixes converge within half an orbit;
//  - a 20-minute outage, then recovery within a quarter orbit;
//  - 30 orbits without divergence, the covariance symmetric and positive
//    definite and its position sigma consistent with the actual error.
// The truth is tabulated once per process at 1 s (grown on demand, shared
// by the flights), and each 30-orbit flight is checked by one test.
// docs/navigation.md, "Against the high-fidelity truth", has the figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "firmware/nav/constants.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"
#include "port_host/sim/orbit/truth_propagator.hpp"

namespace {

namespace o = swarmsat::sim::orbit;
using namespace swarmsat::nav;

// ------------------------------------------------------------------ truth

// The high-fidelity orbit (525 km sun-synchronous, the thesis' 3U) at every
// second, with the Sun and Moon the filter is given (refreshed each minute,
// as the nav task does).
class HfTruth {
 public:
  static HfTruth& get() {
    static HfTruth t;
    return t;
  }
  double period_s() const { return period_; }
  // Tabulates seconds 0 .. n-1 (once).
  void ensure(size_t n) {
    while (r_.size() < n) {
      const size_t s = r_.size();
      const double jd = cfg_.epoch_jd + static_cast<double>(s) / 86400.0;
      if (s % 60 == 0) env_ = {sun_position(jd), moon_position(jd)};
      const o::StateVector x = prop_->state_at(static_cast<double>(s));
      r_.push_back({x.r.x, x.r.y, x.r.z});
      v_.push_back({x.v.x, x.v.y, x.v.z});
      env_at_.push_back(env_);
      if (s % 3600 == 0) prop_->forget_before(static_cast<double>(s) - 10.0);
    }
  }
  const Vec3& r(size_t s) const { return r_[s]; }
  const Vec3& v(size_t s) const { return v_[s]; }
  const ForceEnv& env(size_t s) const { return env_at_[s]; }

 private:
  HfTruth() {
    o::ClassicalElements el{};
    el.a_m = 6378137.0 + 525e3;
    el.i_rad = 97.5 * kPi / 180;
    el.raan_rad = 30 * kPi / 180;
    prop_ = std::make_unique<o::TruthPropagator>(el, cfg_);
    period_ = 2 * kPi * std::sqrt(el.a_m * el.a_m * el.a_m / kMuEarth);
  }
  o::TruthConfig cfg_;
  std::unique_ptr<o::TruthPropagator> prop_;
  double period_ = 0;
  ForceEnv env_{};
  std::vector<Vec3> r_, v_;
  std::vector<ForceEnv> env_at_;
};

double period_s() { return HfTruth::get().period_s(); }
size_t orbits_s(double k) { return static_cast<size_t>(k * period_s()); }

// ----------------------------------------------------------------- flights

struct Noise {
  double pos_m, vel_mps;  // 1 sigma per axis
  const char* name;
};
void PrintTo(const Noise& n, std::ostream* os) { *os << n.name; }  // test names in ctest
const Noise kNoise10m{10.0, 0.3, "gps_10m"};
const Noise kNoise100m{100.0, 1.0, "gps_100m"};

struct Flight {
  Noise noise = kNoise10m;
  bool velocity_fixes = true;
  double orbits = 5;
  uint64_t seed = 3;
  size_t outage_from = 0, outage_to = 0;  // no fixes in [from, to) s
};

// Per second s (after that second's fix): the position error against the
// truth (+inf before the filter has an estimate), the raw fix's, the
// filter's position sigma sqrt(trace P_rr), the velocity error and the raw
// velocity fix's, the scalars gated out.
struct Track {
  std::vector<double> err, raw, sigma, verr, vraw;
  std::vector<uint8_t> rejected;  // scalar measurements gated out at that second
  uint32_t clamped = 0;
  bool symmetric = true;
  size_t not_positive = 0;  // seconds at which the covariance was not positive definite
  double drag_b_min = std::numeric_limits<double>::infinity(), drag_b_max = -drag_b_min;
  double srp_c_min = drag_b_min, srp_c_max = -drag_b_min;
};

// Cholesky of the covariance, scaled to unit diagonal (its entries span
// 20 orders of magnitude), in double.
bool positive_definite(const OrbitEkf<float>& f) {
  constexpr int n = OrbitEkf<float>::kN;
  double a[n][n];
  for (int i = 0; i < n; ++i)
    if (!(f.covariance(i, i) > 0)) return false;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      a[i][j] = f.covariance(i, j) / std::sqrt(static_cast<double>(f.covariance(i, i)) * f.covariance(j, j));
  for (int k = 0; k < n; ++k) {
    double d = a[k][k];
    for (int l = 0; l < k; ++l) d -= a[k][l] * a[k][l];
    if (!(d > 1e-12)) return false;
    a[k][k] = std::sqrt(d);
    for (int i = k + 1; i < n; ++i) {
      double s = a[i][k];
      for (int l = 0; l < k; ++l) s -= a[i][l] * a[k][l];
      a[i][k] = s / a[k][k];
    }
  }
  return true;
}

Track fly(const Flight& fl) {
  HfTruth& truth = HfTruth::get();
  const size_t steps = orbits_s(fl.orbits);
  truth.ensure(steps);
  EkfConfig c;
  c.sigma_pos_m = fl.noise.pos_m;
  c.sigma_vel_mps = fl.noise.vel_mps;
  OrbitEkf<float> f(c);
  std::mt19937_64 rng(fl.seed);
  std::normal_distribution<double> n01(0, 1);
  Track t;
  Vec3 previous_fix{};
  for (size_t s = 0; s < steps; ++s) {
    const double ts = static_cast<double>(s);
    const Vec3 zr = truth.r(s) + Vec3{n01(rng), n01(rng), n01(rng)} * fl.noise.pos_m;
    const Vec3 zv = truth.v(s) + Vec3{n01(rng), n01(rng), n01(rng)} * fl.noise.vel_mps;
    const bool fix = s < fl.outage_from || s >= fl.outage_to;
    const uint32_t rejected_before = f.stats().rejected;
    if (!f.initialised()) {
      // Without velocity fixes the first velocity is the difference of the
      // first two positions (~sqrt(2) sigma_pos per axis, plus ~4 m/s from
      // the half-second of gravity it spans).
      if (fl.velocity_fixes) {
        f.initialise(ts, zr, zv, true);
      } else if (s == 1) {
        f.initialise(ts, zr, zr - previous_fix, false);
      }
    } else {
      f.predict_to(ts, truth.env(s));
      if (fix) f.update(zr, fl.velocity_fixes ? &zv : nullptr);
    }
    previous_fix = zr;
    t.raw.push_back(norm(zr - truth.r(s)));
    t.vraw.push_back(norm(zv - truth.v(s)));
    t.rejected.push_back(static_cast<uint8_t>(f.stats().rejected - rejected_before));
    if (!f.initialised()) {
      t.err.push_back(std::numeric_limits<double>::infinity());
      t.sigma.push_back(std::numeric_limits<double>::infinity());
      t.verr.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    t.err.push_back(norm(f.position() - truth.r(s)));
    t.verr.push_back(norm(f.velocity() - truth.v(s)));
    t.sigma.push_back(
        std::sqrt(static_cast<double>(f.covariance(0, 0)) + f.covariance(1, 1) + f.covariance(2, 2)));
    for (int i = 0; i < OrbitEkf<float>::kN; ++i)
      for (int j = 0; j < i; ++j) t.symmetric = t.symmetric && f.covariance(i, j) == f.covariance(j, i);
    t.not_positive += positive_definite(f) ? 0 : 1;
    t.drag_b_min = std::min(t.drag_b_min, f.params().drag_b);
    t.drag_b_max = std::max(t.drag_b_max, f.params().drag_b);
    t.srp_c_min = std::min(t.srp_c_min, f.params().srp_c);
    t.srp_c_max = std::max(t.srp_c_max, f.params().srp_c);
  }
  t.clamped = f.stats().clamped;
  return t;
}

double mean(const std::vector<double>& v, size_t from, size_t to) {
  double s = 0;
  for (size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}
double rms(const std::vector<double>& v, size_t from, size_t to) {
  double s = 0;
  for (size_t i = from; i < to; ++i) s += v[i] * v[i];
  return std::sqrt(s / static_cast<double>(to - from));
}
double worst(const std::vector<double>& v, size_t from, size_t to) {
  return *std::max_element(v.begin() + static_cast<std::ptrdiff_t>(from),
                           v.begin() + static_cast<std::ptrdiff_t>(to));
}
double beats_fraction(const std::vector<double>& est, const std::vector<double>& raw, size_t from,
                      size_t to) {
  size_t n = 0;
  for (size_t i = from; i < to; ++i) n += est[i] < raw[i] ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(to - from);
}
double beats_fraction(const Track& t, size_t from, size_t to) {
  return beats_fraction(t.err, t.raw, from, to);
}

// Settling time: seconds from `from` to the first second u after which the
// mean position error over every `window` seconds, to the end of the track,
// is below `fraction` of the raw fixes' mean error over the same seconds.
size_t settling_time(const Track& t, size_t from, size_t window, double fraction) {
  size_t settled = from;
  for (size_t u = from; u + window <= t.err.size(); ++u)
    if (!(mean(t.err, u, u + window) < fraction * mean(t.raw, u, u + window))) settled = u + 1;
  return settled - from;
}

// Seconds from `from` until v stays below `bound` to the end of the track.
size_t time_below(const std::vector<double>& v, size_t from, double bound) {
  size_t settled = from;
  for (size_t u = from; u < v.size(); ++u)
    if (!(v[u] < bound)) settled = u + 1;
  return settled - from;
}

class NavTruth : public ::testing::TestWithParam<Noise> {};

// ------------------------------------------------------ 1. beats the fixes

// Five orbits of position and velocity fixes; after half an orbit the
// estimate must beat the raw fix >= 92 % of the time in position (the
// acceptance; thesis T2: 92.24 %) and in velocity (T2: 93.98 %), and its
// mean position error be below 1/3 of the raw fixes'.
TEST_P(NavTruth, BeatsTheRawFixesAfterHalfAnOrbit) {
  const Track t = fly({GetParam()});
  const size_t warm = orbits_s(0.5), end = t.err.size();
  const double est = mean(t.err, warm, end), raw = mean(t.raw, warm, end);
  const double beats = beats_fraction(t, warm, end), vel_beats = beats_fraction(t.verr, t.vraw, warm, end);
  std::printf("%s, 5 orbits: mean error %.2f m (RMS %.2f, worst %.2f) vs raw %.2f m, beats raw %.2f %%;",
              GetParam().name, est, rms(t.err, warm, end), worst(t.err, warm, end), raw, 100 * beats);
  std::printf(" velocity RMS %.3f m/s vs raw %.3f, beats raw %.2f %%\n", rms(t.verr, warm, end),
              rms(t.vraw, warm, end), 100 * vel_beats);
  EXPECT_GE(beats, 0.92);
  EXPECT_GE(vel_beats, 0.92);
  EXPECT_LE(est, raw / 3);
}

// --------------------------------------------- 2. position-only fixes

// Converged: from some second on, the mean position error over every
// following 10 minutes stays below 1/3 of the raw fixes' (the thesis' lower
// bound for position-only fixes, digest: 1/3 to 1/2 of raw); that second
// must come within half an orbit of the first fix. The velocity, never
// measured, must come out of the dynamics better than a third of what a
// velocity fix would give.
TEST_P(NavTruth, PositionOnlyFixesConvergeWithinHalfAnOrbit) {
  Flight fl{GetParam()};
  fl.velocity_fixes = false;
  const Track t = fly(fl);
  const size_t half = orbits_s(0.5), end = t.err.size();
  const size_t settle = settling_time(t, 0, 600, 1.0 / 3);
  const double est = mean(t.err, half, end), raw = mean(t.raw, half, end);
  const double vel = rms(t.verr, half, end), beats = beats_fraction(t, half, end);
  const size_t vel_settle = time_below(t.verr, 0, GetParam().vel_mps / 3);
  std::printf("%s, position only: converged %zu s after the first fix", GetParam().name, settle);
  std::printf(" (velocity error below %.2f m/s for good after %zu s);", GetParam().vel_mps / 3, vel_settle);
  std::printf(" after half an orbit mean error %.2f m (RMS %.2f, worst %.2f) vs raw %.2f m,", est,
              rms(t.err, half, end), worst(t.err, half, end), raw);
  std::printf(" beats raw %.2f %%, velocity RMS %.3f m/s\n", 100 * beats, vel);
  EXPECT_LE(settle, half);
  EXPECT_GE(beats, 0.92);
  EXPECT_LE(vel, GetParam().vel_mps / 3);
}

// ------------------------------------------------------ 3. thirty orbits

// Orbit k after the half-orbit warm-up: [P/2 + kP, P/2 + (k+1)P) for
// k < 29; the 30th, k = 29, is the run's last orbit [29P, 30P).
std::pair<size_t, size_t> orbit_span(int k) {
  if (k == 29) return {orbits_s(29), orbits_s(30)};
  return {orbits_s(0.5 + k), orbits_s(1.5 + k)};
}
double orbits_mean(const Track& t, int from, int to) {
  double s = 0;
  for (int k = from; k < to; ++k) s += mean(t.err, orbit_span(k).first, orbit_span(k).second);
  return s / (to - from);
}

// One 30-orbit flight per noise case, checked three ways.
//  No divergence: a diverging filter's error grows without bound, while a
//  stable one's per-orbit mean error spreads with the noise and with the
//  geometry of the unmodelled field against the orbit (over ten seeds,
//  10 m: 1.8..2.5 m; 100 m: 9..17 m, up to 1.8x between two orbits). So the 30th
//  orbit within 2x the first post-warm-up orbit, every orbit within 2x and
//  the last five within 1.5x the first five's mean; the 30th still below
//  1/3 of raw and beating the fixes >= 92 % of the time; B and C_srp never
//  beyond 5 a priori sigmas of their a priori values.
//  The covariance, after every fix: exactly symmetric, positive definite
//  (Cholesky in double), never clamped.
//  Sigma consistent with the error: the RMS position error over the run
//  within 1.5x (either way) of the filter's RMS position sigma sqrt(trace
//  P_rr), and within 2x in every orbit (1 for a perfectly consistent
//  filter; its white process noise stands in for a correlated model error,
//  hence factors, not a chi-square bound).
TEST_P(NavTruth, StableOverThirtyOrbits) {
  Flight fl{GetParam()};
  fl.orbits = 30;
  fl.seed = 11;
  const Track t = fly(fl);
  const EkfConfig c;
  const auto [f0, f1] = orbit_span(0);
  const auto [l0, l1] = orbit_span(29);
  const double first = mean(t.err, f0, f1), last = mean(t.err, l0, l1), raw = mean(t.raw, l0, l1);
  const double first5 = orbits_mean(t, 0, 5), last5 = orbits_mean(t, 25, 30);
  double orbit_worst = 0, lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (int k = 0; k < 30; ++k) {
    const auto [a, b] = orbit_span(k);
    orbit_worst = std::max(orbit_worst, mean(t.err, a, b));
    const double ratio = rms(t.err, a, b) / rms(t.sigma, a, b);
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
  }
  const double consistency = rms(t.err, f0, l1) / rms(t.sigma, f0, l1);
  std::printf("%s, 30 orbits: mean error %.2f m (RMS %.2f) in the first orbit after warm-up,",
              GetParam().name, first, rms(t.err, f0, f1));
  std::printf(" %.2f m (RMS %.2f) in the 30th (raw %.2f m, beats raw %.2f %%);", last, rms(t.err, l0, l1),
              raw, 100 * beats_fraction(t, l0, l1));
  std::printf(" first five %.2f m, last five %.2f m, worst orbit %.2f m;", first5, last5, orbit_worst);
  std::printf(" B %.5f..%.5f, C_srp %.3g..%.3g\n", t.drag_b_min, t.drag_b_max, t.srp_c_min, t.srp_c_max);
  std::printf("%s, 30 orbits: RMS error / RMS sigma %.2f over the run, %.2f..%.2f per orbit (sigma %.2f m)\n",
              GetParam().name, consistency, lo, hi, rms(t.sigma, f0, l1));
  {
    SCOPED_TRACE("no divergence");
    EXPECT_LE(last, 2 * first);
    EXPECT_LE(orbit_worst, 2 * first5);
    EXPECT_LE(last5, 1.5 * first5);
    EXPECT_LE(last, raw / 3);
    EXPECT_GE(beats_fraction(t, l0, l1), 0.92);
    EXPECT_GE(t.drag_b_min, c.params0.drag_b - 5 * c.sigma0_drag);
    EXPECT_LE(t.drag_b_max, c.params0.drag_b + 5 * c.sigma0_drag);
    EXPECT_GE(t.srp_c_min, c.params0.srp_c - 5 * c.sigma0_srp);
    EXPECT_LE(t.srp_c_max, c.params0.srp_c + 5 * c.sigma0_srp);
  }
  {
    SCOPED_TRACE("covariance symmetric and positive");
    EXPECT_TRUE(t.symmetric);
    EXPECT_EQ(t.not_positive, 0u);
    EXPECT_EQ(t.clamped, 0u);
  }
  {
    SCOPED_TRACE("sigma consistent with the error");
    EXPECT_GE(consistency, 1 / 1.5);
    EXPECT_LE(consistency, 1.5);
    EXPECT_GE(lo, 0.5);
    EXPECT_LE(hi, 2.0);
  }
}

// ------------------------------------------------- 4. a 20-minute outage

// No fixes for 20 minutes from the second orbit on. Coasting, the error
// grows with the field the filter does not model (1.5e-4 m/s^2 RMS along
// this orbit, 3.8e-4 at worst: 1/2 a t^2 = 108 m, 274 m at worst, in 20
// minutes) and with its velocity error at the start (0.02..0.06 m/s RMS:
// 24..72 m); beyond 400 m would be a coasting defect. The returning fixes
// must not be gated out (none rejected in the quarter orbit after their
// return: a covariance grown too little while coasting would reject them);
// within that quarter orbit the error, averaged over a minute, must be back
// below 1/3 of the raw fixes' and stay there; the orbit after that must be
// as good as the orbit before the outage (within 2x, the spread of single
// orbits' means in the 30-orbit runs) and never worse than one GPS sigma.
TEST_P(NavTruth, RecoversWithinAQuarterOrbitAfterATwentyMinuteOutage) {
  Flight fl{GetParam()};
  fl.outage_from = orbits_s(2);
  fl.outage_to = fl.outage_from + 1200;
  const Track t = fly(fl);
  const size_t back = fl.outage_to, quarter = orbits_s(0.25), orbit = orbits_s(1), end = t.err.size();
  const double coast = t.err[back - 1], coast_sigma = t.sigma[back - 1];
  const size_t recovered = settling_time(t, back, 60, 1.0 / 3);
  const double before = mean(t.err, fl.outage_from - orbit, fl.outage_from);
  const double after = mean(t.err, back + quarter, back + quarter + orbit);
  const double after_worst = worst(t.err, back + quarter, end);
  const double first_minute = mean(t.err, back, back + 60);
  const size_t below_sigma = time_below(t.err, back, GetParam().pos_m);
  unsigned rejected = 0;
  for (size_t u = back; u < back + quarter; ++u) rejected += t.rejected[u];
  std::printf("%s, 20 min outage: %.1f m after coasting (sigma %.1f m);", GetParam().name, coast,
              coast_sigma);
  std::printf(" the 1-min mean below raw/3 for good %zu s after the fixes return,", recovered);
  std::printf(" the error below %.0f m for good after %zu s (first minute mean %.2f m);", GetParam().pos_m,
              below_sigma, first_minute);
  std::printf(
      " orbit before %.2f m, from a quarter orbit after %.2f m, worst after %.2f m; %u rejected in the "
      "quarter orbit\n",
      before, after, after_worst, rejected);
  EXPECT_LT(coast, 400.0);
  EXPECT_EQ(rejected, 0u);
  EXPECT_LE(recovered, quarter);
  EXPECT_LE(after, 2 * before);
  EXPECT_LT(after_worst, GetParam().pos_m);
}

INSTANTIATE_TEST_SUITE_P(Noise, NavTruth, ::testing::Values(kNoise10m, kNoise100m),
                         [](const ::testing::TestParamInfo<Noise>& i) { return std::string(i.param.name); });

}  // namespace
