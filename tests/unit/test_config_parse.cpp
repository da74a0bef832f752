// firmware/app/config_parse.hpp: "key=value key=value" into an AppConfig.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "firmware/app/config_parse.hpp"

namespace {

using swarmsat::app::AppConfig;
using swarmsat::app::parse_config;

void expect_defaults(const AppConfig& c) {
  const AppConfig d;
  EXPECT_STREQ(c.name, d.name);
  EXPECT_EQ(c.deploy_wait_s, d.deploy_wait_s);
  EXPECT_EQ(c.safe_dwell_s, d.safe_dwell_s);
  EXPECT_EQ(c.heartbeat_period_s, d.heartbeat_period_s);
  EXPECT_EQ(c.health_period_ms, d.health_period_ms);
  EXPECT_EQ(c.battery_sample_s, d.battery_sample_s);
  EXPECT_EQ(c.watchdog_timeout_ms, d.watchdog_timeout_ms);
  EXPECT_EQ(c.inject_selftest_fault, d.inject_selftest_fault);
}

struct Parsed {
  AppConfig cfg;
  char name[16] = {};
  unsigned applied = 0, rejected = 0;
};

Parsed parse(const char* text) {
  Parsed p;
  const auto r = parse_config(text, p.cfg, p.name, sizeof(p.name));
  p.applied = r.applied;
  p.rejected = r.rejected;
  return p;
}

TEST(ConfigParse, EmptyAndNullLeaveTheDefaults) {
  for (const char* text : {static_cast<const char*>(nullptr), "", "   "}) {
    const Parsed p = parse(text);
    EXPECT_EQ(p.applied, 0u);
    EXPECT_EQ(p.rejected, 0u);
    expect_defaults(p.cfg);
  }
}

TEST(ConfigParse, EveryKey) {
  const Parsed p = parse(
      "name=sat-2 deploy_wait_s=5 safe_dwell_s=7 heartbeat_period_s=3 health_period_ms=250 "
      "battery_sample_s=4 watchdog_timeout_ms=2000 inject_selftest_fault=1 satellite_id=59 "
      "beacon_period_s=60 beacon_offset_s=20 command_window_s=8");
  EXPECT_EQ(p.applied, 12u);
  EXPECT_EQ(p.rejected, 0u);
  EXPECT_STREQ(p.cfg.name, "sat-2");
  EXPECT_EQ(p.cfg.name, p.name);  // the config points into the caller's buffer
  EXPECT_EQ(p.cfg.deploy_wait_s, 5u);
  EXPECT_EQ(p.cfg.safe_dwell_s, 7u);
  EXPECT_EQ(p.cfg.heartbeat_period_s, 3u);
  EXPECT_EQ(p.cfg.health_period_ms, 250u);
  EXPECT_EQ(p.cfg.battery_sample_s, 4u);
  EXPECT_EQ(p.cfg.watchdog_timeout_ms, 2000u);
  EXPECT_TRUE(p.cfg.inject_selftest_fault);
  EXPECT_EQ(p.cfg.satellite_id, 59u);
  EXPECT_EQ(p.cfg.beacon_period_s, 60u);
  EXPECT_EQ(p.cfg.beacon_offset_s, 20u);
  EXPECT_EQ(p.cfg.command_window_s, 8u);
}

// The S-band and relative-navigation keys (issue 7): the preferred leader,
// the ranging noise, the share tolerance and the chaser's GPS phase.
TEST(ConfigParse, SbandAndChaserKeys) {
  const Parsed d = parse("");
  EXPECT_EQ(d.cfg.chaser_after_s, 0u);  // a GPS satellite unless told
  EXPECT_EQ(d.cfg.sband_leader, 0u);
  const Parsed p =
      parse("sband_leader=60 range_sigma_cm=50 share_tolerance_cm=100 chaser_after_s=7200 gps_sigma_cm=10");
  EXPECT_EQ(p.applied, 5u);
  EXPECT_EQ(p.cfg.gps_sigma_cm, 10u);
  EXPECT_EQ(p.rejected, 0u);
  EXPECT_EQ(p.cfg.sband_leader, 60u);
  EXPECT_EQ(p.cfg.range_sigma_cm, 50u);
  EXPECT_EQ(p.cfg.share_tolerance_cm, 100u);
  EXPECT_EQ(p.cfg.chaser_after_s, 7200u);
  const Parsed bad = parse("sband_leader=256 range_sigma_cm=0 share_tolerance_cm=0 chaser_after_s=x");
  EXPECT_EQ(bad.rejected, 4u);
  EXPECT_EQ(bad.cfg.sband_leader, 0u);
  EXPECT_EQ(bad.cfg.range_sigma_cm, AppConfig{}.range_sigma_cm);
  EXPECT_EQ(bad.cfg.share_tolerance_cm, AppConfig{}.share_tolerance_cm);
  EXPECT_EQ(bad.cfg.chaser_after_s, 0u);
}

TEST(ConfigParse, SelfTestFaultZeroClearsIt) {
  AppConfig cfg;
  cfg.inject_selftest_fault = true;
  char name[8];
  const auto r = parse_config("inject_selftest_fault=0", cfg, name, sizeof(name));
  EXPECT_EQ(r.applied, 1u);
  EXPECT_FALSE(cfg.inject_selftest_fault);
}

TEST(ConfigParse, ExtraSpacesAreSkipped) {
  const Parsed p = parse("   deploy_wait_s=5     safe_dwell_s=6   ");
  EXPECT_EQ(p.applied, 2u);
  EXPECT_EQ(p.rejected, 0u);
  EXPECT_EQ(p.cfg.deploy_wait_s, 5u);
  EXPECT_EQ(p.cfg.safe_dwell_s, 6u);
}

TEST(ConfigParse, UnknownKeysAreCountedAndTheRestStillApplies) {
  const Parsed p = parse("colour=blue deploy_wait_s=9 deploy_wait=1 deploy_wait_s_x=2 Name=x name2=y");
  EXPECT_EQ(p.applied, 1u);
  EXPECT_EQ(p.rejected, 5u);
  EXPECT_EQ(p.cfg.deploy_wait_s, 9u);
  EXPECT_STREQ(p.cfg.name, AppConfig{}.name);
}

TEST(ConfigParse, MalformedValuesAreRejectedAndTheDefaultStays) {
  const char* bad[] = {
      "deploy_wait_s=",            "deploy_wait_s=abc",       "deploy_wait_s=12x",
      "deploy_wait_s=-1",          "deploy_wait_s=+1",        "deploy_wait_s=4294967296",
      "deploy_wait_s=99999999999", "deploy_wait_s=1.5",       "heartbeat_period_s=0",
      "health_period_ms=0",        "battery_sample_s=0",      "watchdog_timeout_ms=0",
      "inject_selftest_fault=2",   "inject_selftest_fault=yes", "deploy_wait_s",
      "=5",                        "name=",
  };
  for (const char* text : bad) {
    const Parsed p = parse(text);
    EXPECT_EQ(p.applied, 0u) << text;
    EXPECT_EQ(p.rejected, 1u) << text;
    expect_defaults(p.cfg);
  }
}

TEST(ConfigParse, LimitsOfANumber) {
  Parsed p = parse("deploy_wait_s=4294967295 safe_dwell_s=0");
  EXPECT_EQ(p.applied, 2u);
  EXPECT_EQ(p.cfg.deploy_wait_s, 4294967295u);
  EXPECT_EQ(p.cfg.safe_dwell_s, 0u);  // zero is a valid dwell (leave at once)
  p = parse("deploy_wait_s=0000000012");
  EXPECT_EQ(p.applied, 1u);
  EXPECT_EQ(p.cfg.deploy_wait_s, 12u);
}

TEST(ConfigParse, KeyWithoutValueDoesNotSwallowTheNextPair) {
  const Parsed p = parse("deploy_wait_s safe_dwell_s=6");
  EXPECT_EQ(p.rejected, 1u);
  EXPECT_EQ(p.applied, 1u);
  EXPECT_EQ(p.cfg.safe_dwell_s, 6u);
  EXPECT_EQ(p.cfg.deploy_wait_s, AppConfig{}.deploy_wait_s);
}

TEST(ConfigParse, LaterValuesWin) {
  const Parsed p = parse("deploy_wait_s=1 deploy_wait_s=2 name=a name=bb");
  EXPECT_EQ(p.applied, 4u);
  EXPECT_EQ(p.cfg.deploy_wait_s, 2u);
  EXPECT_STREQ(p.cfg.name, "bb");
}

TEST(ConfigParse, NameMustFitTheBufferWithItsTerminator) {
  AppConfig cfg;
  char buf[10];
  std::memset(buf, '#', sizeof(buf));
  // Capacity 8 of the 10 bytes: 7 characters fit, 8 do not.
  auto r = parse_config("name=abcdefgh", cfg, buf, 8);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_STREQ(cfg.name, AppConfig{}.name);
  EXPECT_EQ(std::string(buf, sizeof(buf)), std::string(10, '#'));  // untouched
  r = parse_config("name=abcdefg", cfg, buf, 8);
  EXPECT_EQ(r.applied, 1u);
  EXPECT_STREQ(cfg.name, "abcdefg");
  EXPECT_EQ(buf[8], '#');  // nothing written past the capacity
  EXPECT_EQ(buf[9], '#');
}

TEST(ConfigParse, NameWithoutABufferIsRejected) {
  AppConfig cfg;
  const auto r = parse_config("name=x deploy_wait_s=3", cfg, nullptr, 0);
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_EQ(r.applied, 1u);
  EXPECT_STREQ(cfg.name, AppConfig{}.name);
  EXPECT_EQ(cfg.deploy_wait_s, 3u);
}

TEST(ConfigParse, ValueMayContainAnEqualsSign) {
  const Parsed p = parse("name=a=b");
  EXPECT_EQ(p.applied, 1u);
  EXPECT_STREQ(p.cfg.name, "a=b");
}

TEST(ConfigParse, WhatTheSimulatorSends) {
  // simulator.cpp builds "name=<n>" then " key=value" for each scenario key.
  const Parsed p = parse("name=vr3x-1 deploy_wait_s=60 heartbeat_period_s=30");
  EXPECT_EQ(p.applied, 3u);
  EXPECT_EQ(p.rejected, 0u);
  EXPECT_STREQ(p.cfg.name, "vr3x-1");
  EXPECT_EQ(p.cfg.deploy_wait_s, 60u);
  EXPECT_EQ(p.cfg.heartbeat_period_s, 30u);
}

}  // namespace
