// The on-board range calibration (firmware/nav/range_calibration): the
// recursive least-squares fit of true = a * raw + b recovers an injected
// affine error from noisy exchanges against noisy reference distances, says
// how well it knows it, rejects outliers once it has a fit, follows a drift
// with forgetting, and takes a fit set by command only when it is sound.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "firmware/nav/range_calibration.hpp"

namespace {

using swarmsat::nav::RangeCalibrationConfig;
using swarmsat::nav::RangeCalibrator;
using swarmsat::nav::RangeFit;

// A unit with scale error a and offset b (true = a * raw + b), ranging at
// distances across 1..30 km with 0.5 m noise; the reference distance (from
// both ends' orbit filters) has sigma_ref of noise.
struct Link {
  double a, b, sigma_ref;
  std::mt19937_64 rng;
  Link(double a_, double b_, double sref, uint64_t seed) : a(a_), b(b_), sigma_ref(sref), rng(seed) {}
  struct Pair {
    double truth, raw, reference;
  };
  Pair next() {
    std::uniform_real_distribution<double> d(1000, 30000);
    std::normal_distribution<double> n(0, 1);
    const double t = d(rng);
    return {t, (t - b) / a + 0.5 * n(rng), t + sigma_ref * n(rng)};
  }
};

TEST(RangeCalibration, RecoversAnInjectedAffineErrorWithAnHonestUncertainty) {
  RangeCalibrator cal;
  Link link(1.012, -42.5, 2.0, 7);
  for (int i = 0; i < 500; ++i) {
    const auto p = link.next();
    ASSERT_TRUE(cal.add(p.raw, p.reference, 4.0));
  }
  const RangeFit& f = cal.fit();
  EXPECT_NEAR(f.a, 1.012, 3 * std::sqrt(f.var_a));
  EXPECT_NEAR(f.b, -42.5, 3 * std::sqrt(f.var_b));
  EXPECT_LT(std::fabs(f.a - 1.012), 2e-4);
  EXPECT_LT(std::fabs(f.b + 42.5), 3.0);
  // Calibrated ranges on fresh exchanges: close to the raw noise alone.
  double sq = 0, raw_sq = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto p = link.next();
    sq += std::pow(cal.calibrated(p.raw) - p.truth, 2);
    raw_sq += std::pow(p.raw - p.truth, 2);
  }
  EXPECT_LT(std::sqrt(sq / 1000), 1.0);        // the goal: <= 1 m RMS
  EXPECT_GT(std::sqrt(raw_sq / 1000), 100.0);  // uncalibrated: 1.2 % of 15 km plus 42 m
  EXPECT_NEAR(cal.residual_rms_m(), std::sqrt(0.25 * 1.012 * 1.012 + 4.0), 1.0);
  EXPECT_EQ(cal.stats().accepted, 500u);
}

// Over many units, the stated sigma of a and b covers the error as a normal
// distribution should (about 95 % within two sigma).
TEST(RangeCalibration, ItsSigmaCoversTheErrorOverManyUnits) {
  int within_a = 0, within_b = 0;
  constexpr int kUnits = 200;
  for (int u = 0; u < kUnits; ++u) {
    std::mt19937_64 pick(1000 + u);
    const double a = std::uniform_real_distribution<double>(0.98, 1.02)(pick);
    const double b = std::uniform_real_distribution<double>(-80, 80)(pick);
    RangeCalibrator cal;
    Link link(a, b, 2.0, 5000 + u);
    for (int i = 0; i < 60; ++i) {
      const auto p = link.next();
      cal.add(p.raw, p.reference, 4.0);
    }
    within_a += std::fabs(cal.fit().a - a) < 2 * std::sqrt(cal.fit().var_a);
    within_b += std::fabs(cal.fit().b - b) < 2 * std::sqrt(cal.fit().var_b);
  }
  EXPECT_GE(within_a, kUnits * 88 / 100);
  EXPECT_GE(within_b, kUnits * 88 / 100);
  EXPECT_LE(within_a, kUnits * 99 / 100);  // not over-cautious either
}

TEST(RangeCalibration, RejectsOutliersOnceItHasAFit) {
  RangeCalibrator cal;
  Link link(0.995, 30.0, 2.0, 11);
  int outliers = 0;
  for (int i = 0; i < 400; ++i) {
    auto p = link.next();
    const bool bad = i >= 20 && i % 10 == 0;  // a multipath: 300 m long
    if (bad) {
      p.raw += 300.0;
      ++outliers;
    }
    const bool took = cal.add(p.raw, p.reference, 4.0);
    if (bad) {
      EXPECT_FALSE(took) << i;
    }
  }
  EXPECT_EQ(cal.stats().rejected, static_cast<uint32_t>(outliers));
  EXPECT_NEAR(cal.fit().a, 0.995, 3e-4);
  EXPECT_NEAR(cal.fit().b, 30.0, 3.0);
  // Nonsense is counted, never used.
  EXPECT_FALSE(cal.add(std::numeric_limits<double>::quiet_NaN(), 1000, 4));
  EXPECT_FALSE(cal.add(1000, 1000, -1));
  EXPECT_EQ(cal.stats().invalid, 2u);
}

// The offset drifts by 10 m over 300 exchanges (the board warming up): with
// forgetting the fit follows it, without it lags half-way behind.
TEST(RangeCalibration, ForgettingFollowsADrift) {
  RangeCalibrationConfig fast;
  fast.forgetting = 0.98;
  RangeCalibrator keep, follow(fast);
  Link link(1.0, -40.0, 1.0, 3);
  for (int i = 0; i < 600; ++i) {
    link.b = i < 300 ? -40.0 + 10.0 * i / 300.0 : -30.0;
    const auto p = link.next();
    keep.add(p.raw, p.reference, 1.0);
    follow.add(p.raw, p.reference, 1.0);
    if (i == 299) {
      EXPECT_NEAR(follow.fit().b, -30.0, 2.0);
      EXPECT_GT(std::fabs(keep.fit().b + 30.0), 3.0);
    }
  }
  EXPECT_NEAR(follow.fit().b, -30.0, 1.0);
  EXPECT_EQ(follow.stats().rejected, 0u);
}

// A step beyond the gate (a unit swapped, a firmware setting changed): the
// first pairs after it are rejected, then the fit reopens and finds the new
// offset instead of refusing every pair for ever.
TEST(RangeCalibration, ReopensAfterAStepBeyondTheGate) {
  RangeCalibrator cal;
  Link link(1.0, -40.0, 1.0, 5);
  for (int i = 0; i < 200; ++i) {
    const auto p = link.next();
    cal.add(p.raw, p.reference, 1.0);
  }
  link.b = -10.0;
  for (int i = 0; i < 200; ++i) {
    const auto p = link.next();
    cal.add(p.raw, p.reference, 1.0);
  }
  EXPECT_EQ(cal.stats().reopened, 1u);
  EXPECT_EQ(cal.stats().rejected, 8u);
  EXPECT_NEAR(cal.fit().b, -10.0, 2.0);
}

TEST(RangeCalibration, SetByCommandOnlyWhenSound) {
  RangeCalibrator cal;
  RangeFit f;
  f.a = 1.003;
  f.b = -12.0;
  f.var_a = 1e-8;
  f.var_b = 0.25;
  f.cov_ab = -1e-5;
  ASSERT_TRUE(cal.set(f));
  EXPECT_DOUBLE_EQ(cal.calibrated(10000), 1.003 * 10000 - 12.0);
  EXPECT_NEAR(cal.calibrated_variance(10000), 1e4 * 1e4 * 1e-8 - 2e4 * 1e-5 + 0.25, 1e-9);
  EXPECT_EQ(cal.stats().set_by_command, 1u);
  RangeFit bad = f;
  bad.a = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(cal.set(bad));
  bad = f;
  bad.a = 0.1;  // not a ranging unit's scale
  EXPECT_FALSE(cal.set(bad));
  bad = f;
  bad.cov_ab = 1.0;  // not positive definite
  EXPECT_FALSE(cal.set(bad));
  bad = f;
  bad.var_b = -1;
  EXPECT_FALSE(cal.set(bad));
  bad = f;
  bad.var_a = bad.var_b = bad.cov_ab = 0;  // singular: the fit could never move again
  EXPECT_FALSE(cal.set(bad));
  bad = f;
  bad.cov_ab = -std::sqrt(f.var_a * f.var_b);  // correlation exactly -1
  EXPECT_FALSE(cal.set(bad));
  EXPECT_DOUBLE_EQ(cal.fit().a, 1.003);  // the refused ones changed nothing
  cal.reset();
  EXPECT_DOUBLE_EQ(cal.fit().a, 1.0);
}

}  // namespace
