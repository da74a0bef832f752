// firmware/app/power_policy: the low-power state machine on its own, samples
// in, decisions out. Thresholds, debounce (a dip shorter than the hold does
// nothing), hysteresis (no chatter in or across the band), the median
// filter, failed reads, the ground-command precedence, the battery latch.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "firmware/app/power_policy.hpp"

namespace {

using swarmsat::app::MedianFilter;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
using swarmsat::app::PowerDecision;
using swarmsat::app::PowerPolicy;
using swarmsat::app::PowerPolicyConfig;

constexpr uint64_t kS = 1'000'000;
constexpr uint64_t kStep = 10 * kS;  // the power task's default period

// Feeds one sample every 10 s from `t` on; returns the time after the last.
uint64_t feed(PowerPolicy& p, uint64_t t, uint32_t mv, int n) {
  for (int i = 0; i < n; ++i, t += kStep) p.sample(t, mv);
  return t;
}

// The first sample time at which decide(mode, reason) is not none, feeding
// `mv` every 10 s from t for at most n samples; ~0 if never.
uint64_t first_decision(PowerPolicy& p, uint64_t t, uint32_t mv, int n, Mode m, ModeReason r) {
  for (int i = 0; i < n; ++i, t += kStep) {
    p.sample(t, mv);
    if (p.decide(m, r) != PowerDecision::none) return t;
  }
  return ~uint64_t{0};
}

// ----------------------------------------------------------------- filter

TEST(MedianFilter, MedianOfWhatIsThereThenOfTheLastFive) {
  MedianFilter f;
  EXPECT_TRUE(f.empty());
  EXPECT_EQ(f.value(), 0u);
  f.push(7000);
  EXPECT_EQ(f.value(), 7000u);
  f.push(7400);
  EXPECT_EQ(f.value(), 7400u);  // the upper middle of two
  f.push(7200);
  EXPECT_EQ(f.value(), 7200u);
  for (uint32_t v : {8000u, 8000u, 8000u}) f.push(v);  // 7400 7200 8000 8000 8000
  EXPECT_EQ(f.size(), 5);
  EXPECT_EQ(f.value(), 8000u);
}

TEST(MedianFilter, TwoSpikesInFiveAreRejectedCompletely) {
  MedianFilter f;
  for (int i = 0; i < 5; ++i) f.push(7500);
  f.push(5000);  // a sag
  EXPECT_EQ(f.value(), 7500u);
  f.push(9000);  // a glitch the other way
  EXPECT_EQ(f.value(), 7500u);
  f.push(5000);
  f.push(5000);  // three of five: a real step
  EXPECT_EQ(f.value(), 5000u);
}

TEST(MedianFilter, DroppingTheOldestEmptiesItAfterFive) {
  MedianFilter f;
  for (uint32_t v : {1u, 2u, 3u, 4u, 5u}) f.push(v);
  f.drop_oldest();  // 2 3 4 5
  EXPECT_EQ(f.value(), 4u);
  for (int i = 0; i < 4; ++i) f.drop_oldest();
  EXPECT_TRUE(f.empty());
  f.drop_oldest();  // harmless
  EXPECT_TRUE(f.empty());
  f.push(9);
  EXPECT_EQ(f.value(), 9u);
}

// ------------------------------------------------------------- thresholds

TEST(PowerPolicy, DefaultsAreTheTwoCellPack) {
  const PowerPolicyConfig c;
  EXPECT_EQ(c.enter_mv, 7200u);
  EXPECT_EQ(c.enter_hold_s, 60u);
  EXPECT_EQ(c.exit_mv, 7600u);
  EXPECT_EQ(c.exit_hold_s, 300u);
  EXPECT_TRUE(c.valid());
}

TEST(PowerPolicy, NoSamplesNoDecision) {
  const PowerPolicy p;
  for (Mode m : {Mode::deploy, Mode::nominal, Mode::low_power, Mode::downlink, Mode::safe})
    EXPECT_EQ(p.decide(m, ModeReason::battery_low), PowerDecision::none);
  EXPECT_TRUE(p.allows_ground_exit());
  EXPECT_FALSE(p.battery_low());
}

TEST(PowerPolicy, EntersWhenBelowTheThresholdHeldForTheDebounce) {
  PowerPolicy p;
  // Low from the first sample: held once the newest sample is 60 s after
  // the first (t = 0 .. 60 s, the seventh sample).
  EXPECT_EQ(first_decision(p, 0, 7100, 20, Mode::nominal, ModeReason::boot), 60 * kS);
  EXPECT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::enter_low_power);
  EXPECT_EQ(p.decide(Mode::downlink, ModeReason::ground_command), PowerDecision::enter_low_power);
  EXPECT_TRUE(p.low_held());
  EXPECT_TRUE(p.battery_low());
  EXPECT_EQ(p.filtered_mv(), 7100u);
}

TEST(PowerPolicy, AFallingBatteryIsSeenAfterThreeSamplesThenHeld) {
  PowerPolicy p;
  uint64_t t = feed(p, 0, 7500, 10);  // 0..90 s
  // 7000 from t = 100 s: the median turns at the third low sample (120 s),
  // the run is held 60 s later.
  EXPECT_EQ(first_decision(p, t, 7000, 30, Mode::nominal, ModeReason::boot), 180 * kS);
}

TEST(PowerPolicy, AtTheThresholdIsInsideTheBand) {
  PowerPolicy p;
  EXPECT_EQ(first_decision(p, 0, 7200, 100, Mode::nominal, ModeReason::boot), ~uint64_t{0});
  PowerPolicy q;
  EXPECT_EQ(first_decision(q, 0, 7600, 100, Mode::low_power, ModeReason::battery_low), ~uint64_t{0});
  // Above by a millivolt: the median turns at the third sample, held 300 s later.
  EXPECT_EQ(first_decision(q, 1000 * kS, 7601, 100, Mode::low_power, ModeReason::battery_low),
            1320 * kS);
}

TEST(PowerPolicy, ADipShorterThanTheDebounceDoesNothing) {
  // Raw dips of 6 samples (the battery low for 60 s: the filtered run spans
  // 50 s) never enter, however often they come; 7 samples do.
  PowerPolicy p;
  uint64_t t = feed(p, 0, 7400, 5);
  for (int dip = 0; dip < 20; ++dip) {
    for (int i = 0; i < 6; ++i, t += kStep) {
      p.sample(t, 6800);
      EXPECT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::none) << "dip " << dip;
    }
    for (int i = 0; i < 5; ++i, t += kStep) {
      p.sample(t, 7400);
      EXPECT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::none) << "dip " << dip;
    }
  }
  EXPECT_FALSE(p.battery_low());
  bool entered = false;
  for (int i = 0; i < 7; ++i, t += kStep) {
    p.sample(t, 6800);
    entered = entered || p.decide(Mode::nominal, ModeReason::boot) != PowerDecision::none;
  }
  for (int i = 0; i < 2; ++i, t += kStep) {  // the filter's tail
    p.sample(t, 7400);
    entered = entered || p.decide(Mode::nominal, ModeReason::boot) != PowerDecision::none;
  }
  EXPECT_TRUE(entered);
}

TEST(PowerPolicy, IsolatedSagsNeverCountEvenLongOnes) {
  // One 6.0 V sample in every three (a transmitter's sag on a fine battery)
  // never moves the median below the threshold.
  PowerPolicy p;
  uint64_t t = 0;
  for (int i = 0; i < 300; ++i, t += kStep) {
    p.sample(t, i % 3 == 0 ? 6000 : 7400);
    ASSERT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::none) << i;
  }
}

TEST(PowerPolicy, LeavesWhenAboveTheHigherThresholdHeldForItsDebounce) {
  PowerPolicy p;
  uint64_t t = feed(p, 0, 7000, 10);
  ASSERT_TRUE(p.battery_low());
  // Charging to 7.7 V from t = 100 s: the median turns at 120 s, held at 420 s.
  EXPECT_EQ(first_decision(p, t, 7700, 60, Mode::low_power, ModeReason::battery_low), 420 * kS);
  EXPECT_EQ(p.decide(Mode::low_power, ModeReason::battery_low), PowerDecision::leave_low_power);
  EXPECT_FALSE(p.battery_low());
}

TEST(PowerPolicy, HysteresisNoChatterBetweenTheThresholds) {
  // In the band (7.2 .. 7.6 V) nothing happens, whatever the mode, for a day.
  PowerPolicy p;
  uint64_t t = 0;
  for (int i = 0; i < 8640; ++i, t += kStep) {
    p.sample(t, i % 2 ? 7250 : 7550);
    ASSERT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::none);
    ASSERT_EQ(p.decide(Mode::low_power, ModeReason::battery_low), PowerDecision::none);
  }
  // Flickering across the entry threshold every sample breaks every run.
  for (int i = 0; i < 8640; ++i, t += kStep) {
    p.sample(t, i % 2 ? 7150 : 7250);
    ASSERT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::none);
  }
  // After an entry, a recovery into the band only is not a recovery.
  t = feed(p, t, 7000, 10);
  ASSERT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::enter_low_power);
  EXPECT_EQ(first_decision(p, t, 7500, 360, Mode::low_power, ModeReason::battery_low),
            ~uint64_t{0});
  EXPECT_TRUE(p.battery_low());
}

TEST(PowerPolicy, OnlyNominalAndDownlinkAreMovedIntoLowPower) {
  PowerPolicy p;
  feed(p, 0, 6900, 20);
  ASSERT_TRUE(p.low_held());
  EXPECT_EQ(p.decide(Mode::nominal, ModeReason::deploy_timer), PowerDecision::enter_low_power);
  EXPECT_EQ(p.decide(Mode::downlink, ModeReason::ground_command), PowerDecision::enter_low_power);
  EXPECT_EQ(p.decide(Mode::deploy, ModeReason::first_boot), PowerDecision::none);
  EXPECT_EQ(p.decide(Mode::safe, ModeReason::unexpected_reset), PowerDecision::none);
  EXPECT_EQ(p.decide(Mode::safe, ModeReason::selftest_failed), PowerDecision::none);
  EXPECT_EQ(p.decide(Mode::low_power, ModeReason::battery_low), PowerDecision::none);
}

TEST(PowerPolicy, GroundCommandedLowPowerIsNeverUndone) {
  PowerPolicy p;
  feed(p, 0, 8400, 8640);  // a full battery for a day
  ASSERT_TRUE(p.high_held());
  EXPECT_EQ(p.decide(Mode::low_power, ModeReason::ground_command), PowerDecision::none);
  EXPECT_EQ(p.decide(Mode::low_power, ModeReason::boot), PowerDecision::none);
  EXPECT_EQ(p.decide(Mode::low_power, ModeReason::battery_low), PowerDecision::leave_low_power);
}

TEST(PowerPolicy, GroundExitRefusedOnlyBelowTheEntryThreshold) {
  PowerPolicy p;
  p.sample(0, 7199);
  EXPECT_FALSE(p.allows_ground_exit());  // below: refused at once, held or not
  PowerPolicy q;
  q.sample(0, 7200);
  EXPECT_TRUE(q.allows_ground_exit());  // at the threshold: the band
  PowerPolicy r;
  r.sample(0, 7400);
  EXPECT_TRUE(r.allows_ground_exit());  // in the band, not yet recovered
  PowerPolicy s;
  feed(s, 0, 7000, 10);
  s.sample_failed(100 * kS);
  EXPECT_FALSE(s.allows_ground_exit());  // the filter still has samples
  for (int i = 0; i < 4; ++i) s.sample_failed((101 + i) * kS);
  EXPECT_TRUE(s.allows_ground_exit());  // a dead sensor keeps nobody in low power
}

TEST(PowerPolicy, AfterAGroundExitInTheBandAFullNewDebounceIsNeeded) {
  PowerPolicy p;
  uint64_t t = feed(p, 0, 7000, 10);
  ASSERT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::enter_low_power);
  t = feed(p, t, 7300, 5);  // into the band: the ground may take it out
  ASSERT_TRUE(p.allows_ground_exit());
  EXPECT_EQ(p.decide(Mode::nominal, ModeReason::ground_command), PowerDecision::none);
  // Below again: the whole debounce from the new run's start.
  const uint64_t start = t;
  const uint64_t at = first_decision(p, t, 7000, 30, Mode::nominal, ModeReason::ground_command);
  EXPECT_EQ(at, start + 20 * kS + 60 * kS);
}

TEST(PowerPolicy, AFailedReadBreaksARunAndFiveEmptyTheFilter) {
  PowerPolicy p;
  uint64_t t = feed(p, 0, 7000, 5);  // 0..40 s low
  p.sample_failed(t);
  t += kStep;
  // The run restarts at the next sample (60 s): held at 120 s.
  EXPECT_EQ(first_decision(p, t, 7000, 20, Mode::nominal, ModeReason::boot), 120 * kS);
  for (int i = 0; i < 5; ++i) p.sample_failed(200 * kS + i * kStep);
  EXPECT_FALSE(p.has_filtered());
  EXPECT_EQ(p.decide(Mode::nominal, ModeReason::boot), PowerDecision::none);
  EXPECT_TRUE(p.battery_low());  // the latch keeps the last known state
}

TEST(PowerPolicy, ConfigurableThresholdsAndHolds) {
  PowerPolicyConfig c;
  c.enter_mv = 3500;
  c.enter_hold_s = 20;
  c.exit_mv = 3900;
  c.exit_hold_s = 30;
  PowerPolicy p(c);
  EXPECT_EQ(first_decision(p, 0, 3499, 10, Mode::nominal, ModeReason::boot), 20 * kS);
  EXPECT_EQ(first_decision(p, 100 * kS, 3901, 10, Mode::low_power, ModeReason::battery_low),
            (100 + 20 + 30) * kS);
}

TEST(PowerPolicy, AnInvalidBandFallsBackToTheDefaults) {
  PowerPolicyConfig c;
  c.enter_mv = 7600;
  c.exit_mv = 7600;
  EXPECT_FALSE(c.valid());
  const PowerPolicy p(c);
  EXPECT_EQ(p.config().enter_mv, 7200u);
  EXPECT_EQ(p.config().exit_mv, 7600u);
  EXPECT_EQ(p.config().enter_hold_s, 60u);
}

TEST(PowerPolicy, ALowPowerResumedForTheBatteryStartsLatched) {
  PowerPolicy p;
  p.assume_low(true);
  EXPECT_TRUE(p.battery_low());
  p.sample(0, 7400);  // the band: still low
  EXPECT_TRUE(p.battery_low());
  // From 10 s the median of two is the upper one: above from 10 s, held at 310 s.
  EXPECT_EQ(first_decision(p, 10 * kS, 7800, 40, Mode::low_power, ModeReason::battery_low),
            (10 + 300) * kS);
  EXPECT_FALSE(p.battery_low());
}

}  // namespace
