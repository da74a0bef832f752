// firmware/app/modes.hpp (the transition table) and the App's mode machine,
// boot sequence, console lines and watchdog, on fake HAL objects.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/boot_record.hpp"
#include "firmware/app/modes.hpp"
#include "firmware/app/task_table.hpp"
#include "support/fake_hal.hpp"

namespace {

using swarmsat::Status;
using swarmsat::app::App;
using swarmsat::app::AppConfig;
using swarmsat::app::BootRecord;
using swarmsat::app::BootRecordStore;
using swarmsat::app::kModeCount;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
using swarmsat::app::transition_allowed;
using swarmsat::test::FakeAdc;
using swarmsat::test::FakeClock;
using swarmsat::test::FakePower;
using swarmsat::test::FakeResetInfo;
using swarmsat::test::FakeStorage;
using swarmsat::test::FakeUart;
using swarmsat::test::FakeWatchdog;

constexpr Mode kAllModes[] = {Mode::deploy, Mode::nominal, Mode::low_power, Mode::downlink,
                              Mode::safe};
constexpr uint64_t kSecond = 1000000;

std::string name_of(Mode m) { return swarmsat::app::to_string(m); }

// ------------------------------------------------------------ the data table

// Written out by hand from DESIGN.md §4 and the table, so a change to
// kModeTable has to be made twice, on purpose.
const std::set<std::pair<Mode, Mode>> kAllowed = {
    {Mode::deploy, Mode::nominal},     {Mode::deploy, Mode::low_power},
    {Mode::deploy, Mode::safe},        {Mode::nominal, Mode::low_power},
    {Mode::nominal, Mode::downlink},   {Mode::nominal, Mode::safe},
    {Mode::low_power, Mode::nominal},  {Mode::low_power, Mode::safe},
    {Mode::downlink, Mode::nominal},   {Mode::downlink, Mode::low_power},
    {Mode::downlink, Mode::safe},      {Mode::safe, Mode::nominal},
    {Mode::safe, Mode::low_power},
};

TEST(ModeTable, EveryListedTransitionIsAllowed) {
  for (const auto& [from, to] : kAllowed)
    EXPECT_TRUE(transition_allowed(from, to)) << name_of(from) << " -> " << name_of(to);
}

TEST(ModeTable, EveryOtherTransitionIsRefused) {
  int refused = 0;
  for (Mode from : kAllModes)
    for (Mode to : kAllModes) {
      if (kAllowed.count({from, to})) continue;
      EXPECT_FALSE(transition_allowed(from, to)) << name_of(from) << " -> " << name_of(to);
      ++refused;
    }
  EXPECT_EQ(refused, 25 - 13);
}

TEST(ModeTable, NamedForbiddenTransitions) {
  EXPECT_FALSE(transition_allowed(Mode::low_power, Mode::downlink));
  EXPECT_FALSE(transition_allowed(Mode::safe, Mode::downlink));
  EXPECT_FALSE(transition_allowed(Mode::downlink, Mode::deploy));
  for (Mode from : kAllModes) EXPECT_FALSE(transition_allowed(from, Mode::deploy)) << name_of(from);
}

TEST(ModeTable, OutOfRangeModesAreRefused) {
  const auto bogus = static_cast<Mode>(kModeCount);
  EXPECT_FALSE(transition_allowed(bogus, Mode::nominal));
  EXPECT_FALSE(transition_allowed(Mode::nominal, bogus));
  EXPECT_FALSE(transition_allowed(static_cast<Mode>(200), static_cast<Mode>(201)));
}

TEST(ModeTable, TableRowsAreInModeOrder) {
  for (uint8_t i = 0; i < kModeCount; ++i)
    EXPECT_EQ(static_cast<uint8_t>(swarmsat::app::kModeTable[i].mode), i);
}

TEST(ModeTable, Names) {
  EXPECT_EQ(name_of(Mode::low_power), "low_power");
  EXPECT_STREQ(swarmsat::app::to_string(ModeReason::safe_dwell_elapsed), "safe_dwell_elapsed");
  EXPECT_STREQ(swarmsat::app::to_string(ModeReason::first_boot), "first_boot");
}

// ------------------------------------------------------------------- the App

// One boot of one satellite: fresh clock and peripherals, the storage is the
// caller's (it survives resets).
struct Boot {
  Boot(FakeStorage& nvm, AppConfig cfg, hal::ResetCause cause = hal::ResetCause::power_on)
      : reset(cause), cfg_(cfg) {
    const swarmsat::app::Board board{clock, power, uart, nvm, 0, wdt, reset, adc, 3873};
    app = std::make_unique<App>(board, cfg_);
  }
  // Steps until everything due strictly before t has run.
  void run_until(uint64_t t_us) {
    for (int guard = 0; guard < 1000000 && clock.now_us() < t_us; ++guard)
      if (!app->step()) return;
  }

  FakeClock clock;
  FakePower power{clock};
  FakeUart uart;
  FakeWatchdog wdt{&clock};
  FakeResetInfo reset;
  FakeAdc adc{1000};  // 1.000 V at the pin, x3.873 -> 3.873 V battery
  AppConfig cfg_;
  std::unique_ptr<App> app;
};

AppConfig test_config() {
  AppConfig cfg;
  cfg.name = "sat-a";
  cfg.deploy_wait_s = 5;
  cfg.safe_dwell_s = 10;
  cfg.heartbeat_period_s = 2;
  cfg.health_period_ms = 1000;
  cfg.battery_sample_s = 1;
  cfg.watchdog_timeout_ms = 8000;
  return cfg;
}

BootRecord stored_record(FakeStorage& nvm) {
  BootRecordStore store(nvm, 0);
  auto r = store.load();
  EXPECT_TRUE(r.ok()) << "no boot record in storage";
  return r.value_or(BootRecord{});
}

uint32_t entries(const App& a, Mode m) { return a.telemetry().mode_entries[static_cast<uint8_t>(m)]; }
uint32_t exits(const App& a, Mode m) { return a.telemetry().mode_exits[static_cast<uint8_t>(m)]; }

TEST(App, FirstBootOnEmptyStorageGoesToDeploy) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  EXPECT_EQ(b.app->mode(), Mode::deploy);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::first_boot);
  EXPECT_EQ(b.app->boot_record().boot_count, 1u);
  EXPECT_EQ(b.app->boot_record().reset_cause, hal::ResetCause::power_on);
  EXPECT_TRUE(b.app->selftest().passed());
  // The mode is persisted at once, not clean until a shutdown says so.
  const BootRecord r = stored_record(nvm);
  EXPECT_EQ(r.boot_count, 1u);
  EXPECT_EQ(r.last_mode, Mode::deploy);
  EXPECT_EQ(r.last_reason, ModeReason::first_boot);
  EXPECT_FALSE(r.clean_shutdown);
}

TEST(App, BootAndModeLinesHaveTheirFields) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  const auto lines = b.uart.lines();
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0],
            "BOOT node=sat-a boot=1 reset=power_on prev_clean=0 record=new selftest=pass "
            "failed_checks=0");
  EXPECT_EQ(lines[1], "MODE from=boot to=deploy reason=first_boot t_s=0");
}

TEST(App, DeployWaitElapsesIntoNominal) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  b.run_until(5 * kSecond);  // the mode task's 5 s run has not happened yet
  EXPECT_EQ(b.app->mode(), Mode::deploy);
  b.run_until(5 * kSecond + 1);
  EXPECT_EQ(b.app->mode(), Mode::nominal);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::deploy_timer);
  EXPECT_EQ(b.app->mode_entered_us(), 5 * kSecond);
  const auto modes = b.uart.lines_starting("MODE");
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_EQ(modes[1], "MODE from=deploy to=nominal reason=deploy_timer t_s=5");
  EXPECT_EQ(stored_record(nvm).last_mode, Mode::nominal);
  EXPECT_EQ(stored_record(nvm).last_reason, ModeReason::deploy_timer);
}

TEST(App, ForbiddenRequestIsRefusedCountedAndChangesNothing) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  const size_t lines_before = b.uart.lines().size();
  EXPECT_EQ(b.app->request_mode(Mode::downlink, ModeReason::ground_command),
            Status::invalid_argument);
  EXPECT_EQ(b.app->refused_transitions(), 1u);
  EXPECT_EQ(b.app->mode(), Mode::deploy);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::first_boot);
  EXPECT_EQ(b.uart.lines().size(), lines_before);  // no MODE line
  EXPECT_EQ(exits(*b.app, Mode::deploy), 0u);

  ASSERT_EQ(b.app->request_mode(Mode::nominal, ModeReason::ground_command), Status::ok);
  ASSERT_EQ(b.app->request_mode(Mode::downlink, ModeReason::ground_command), Status::ok);
  EXPECT_EQ(b.app->request_mode(Mode::deploy, ModeReason::ground_command),
            Status::invalid_argument);
  EXPECT_EQ(b.app->mode(), Mode::downlink);
  ASSERT_EQ(b.app->request_mode(Mode::low_power, ModeReason::battery_low), Status::ok);
  EXPECT_EQ(b.app->request_mode(Mode::downlink, ModeReason::ground_command),
            Status::invalid_argument);
  EXPECT_EQ(b.app->mode(), Mode::low_power);
  EXPECT_EQ(b.app->refused_transitions(), 3u);
  // The refused requests were not persisted either.
  EXPECT_EQ(stored_record(nvm).last_mode, Mode::low_power);
}

TEST(App, RequestingTheCurrentModeIsANoOp) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  EXPECT_EQ(b.app->request_mode(Mode::deploy, ModeReason::ground_command), Status::ok);
  EXPECT_EQ(b.app->refused_transitions(), 0u);
  EXPECT_EQ(entries(*b.app, Mode::deploy), 1u);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::first_boot);
}

TEST(App, EntryAndExitHooksAreCounted) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  EXPECT_EQ(entries(*b.app, Mode::deploy), 1u);  // the initial mode is entered too
  ASSERT_EQ(b.app->request_mode(Mode::nominal, ModeReason::ground_command), Status::ok);
  ASSERT_EQ(b.app->request_mode(Mode::downlink, ModeReason::ground_command), Status::ok);
  ASSERT_EQ(b.app->request_mode(Mode::nominal, ModeReason::downlink_done), Status::ok);
  ASSERT_EQ(b.app->request_mode(Mode::safe, ModeReason::ground_command), Status::ok);
  const auto& t = b.app->telemetry();
  EXPECT_EQ(t.mode_entries[0], 1u);  // deploy
  EXPECT_EQ(t.mode_entries[1], 2u);  // nominal
  EXPECT_EQ(t.mode_entries[2], 0u);  // low_power
  EXPECT_EQ(t.mode_entries[3], 1u);  // downlink
  EXPECT_EQ(t.mode_entries[4], 1u);  // safe
  EXPECT_EQ(t.mode_exits[0], 1u);
  EXPECT_EQ(t.mode_exits[1], 2u);
  EXPECT_EQ(t.mode_exits[2], 0u);
  EXPECT_EQ(t.mode_exits[3], 1u);
  EXPECT_EQ(t.mode_exits[4], 0u);
  // Safe mode's entry action announces itself.
  const auto safe = b.uart.lines_starting("SAFE");
  ASSERT_EQ(safe.size(), 1u);
  EXPECT_EQ(safe[0], "SAFE node=sat-a reason=ground_command");
}

TEST(App, TaskRatesFollowTheModeTable) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  const auto& s = b.app->scheduler();
  const auto hb = b.app->task_id(swarmsat::app::kTaskHeartbeat);
  const auto health = b.app->task_id(swarmsat::app::kTaskHealth);
  const auto mode = b.app->task_id(swarmsat::app::kTaskMode);
  EXPECT_EQ(s.period_us(hb), 2 * kSecond);  // configured
  EXPECT_EQ(s.period_us(health), 1 * kSecond);
  EXPECT_EQ(s.period_us(mode), 1 * kSecond);
  for (auto id : {hb, health, mode}) EXPECT_TRUE(s.enabled(id));
  ASSERT_EQ(b.app->request_mode(Mode::low_power, ModeReason::battery_low), Status::ok);
  EXPECT_EQ(s.period_us(hb), 300 * kSecond);  // low power: a beat every 5 minutes
  EXPECT_EQ(s.period_us(health), 1 * kSecond);
  ASSERT_EQ(b.app->request_mode(Mode::nominal, ModeReason::battery_recovered), Status::ok);
  EXPECT_EQ(s.period_us(hb), 2 * kSecond);
}

TEST(App, FailedSelfTestGoesToSafeAndStaysPastTheDwell) {
  FakeStorage nvm;
  AppConfig cfg = test_config();
  cfg.inject_selftest_fault = true;
  Boot b(nvm, cfg);
  b.app->boot();
  EXPECT_FALSE(b.app->selftest().passed());
  EXPECT_EQ(b.app->mode(), Mode::safe);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::selftest_failed);
  const auto lines = b.uart.lines();
  ASSERT_GE(lines.size(), 1u);
  // The corrupted input breaks both CRC checks (bits 0 and 1).
  EXPECT_EQ(lines[0],
            "BOOT node=sat-a boot=1 reset=power_on prev_clean=0 record=new selftest=FAIL "
            "failed_checks=3");
  b.run_until(3 * cfg.safe_dwell_s * kSecond);
  EXPECT_EQ(b.app->mode(), Mode::safe);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::selftest_failed);
  // Only the ground can take it out.
  EXPECT_EQ(b.app->request_mode(Mode::nominal, ModeReason::ground_command), Status::ok);
  EXPECT_EQ(b.app->mode(), Mode::nominal);
}

TEST(App, UncleanPreviousBootFromNominalBootsIntoSafeThenLeavesAfterTheDwell) {
  FakeStorage nvm;
  {
    BootRecord prev;
    prev.boot_count = 7;
    prev.reset_cause = hal::ResetCause::power_on;
    prev.last_mode = Mode::nominal;
    prev.last_reason = ModeReason::deploy_timer;
    prev.clean_shutdown = false;
    BootRecordStore store(nvm, 0);
    ASSERT_EQ(store.save(prev), Status::ok);
  }
  Boot b(nvm, test_config(), hal::ResetCause::watchdog);
  b.app->boot();
  EXPECT_EQ(b.app->mode(), Mode::safe);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::unexpected_reset);
  EXPECT_EQ(b.app->boot_record().boot_count, 8u);
  EXPECT_EQ(b.app->boot_record().reset_cause, hal::ResetCause::watchdog);
  const auto lines = b.uart.lines();
  ASSERT_GE(lines.size(), 1u);
  EXPECT_EQ(lines[0],
            "BOOT node=sat-a boot=8 reset=watchdog prev_clean=0 record=loaded selftest=pass "
            "failed_checks=0");
  EXPECT_EQ(b.uart.lines_starting("SAFE").size(), 1u);

  b.run_until(10 * kSecond);  // safe_dwell_s = 10: the 10 s check has not run yet
  EXPECT_EQ(b.app->mode(), Mode::safe);
  b.run_until(10 * kSecond + 1);
  EXPECT_EQ(b.app->mode(), Mode::nominal);
  EXPECT_EQ(b.app->mode_reason(), ModeReason::safe_dwell_elapsed);
  const auto modes = b.uart.lines_starting("MODE");
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_EQ(modes[0], "MODE from=boot to=safe reason=unexpected_reset t_s=0");
  EXPECT_EQ(modes[1], "MODE from=safe to=nominal reason=safe_dwell_elapsed t_s=10");
}

TEST(App, ResetWithoutShutdownAfterReachingNominalBootsIntoSafe) {
  FakeStorage nvm;
  {
    Boot first(nvm, test_config());
    first.app->boot();
    first.run_until(6 * kSecond);
    ASSERT_EQ(first.app->mode(), Mode::nominal);
    // ...and the watchdog bites: no shutdown().
  }
  Boot second(nvm, test_config(), hal::ResetCause::watchdog);
  second.app->boot();
  EXPECT_EQ(second.app->mode(), Mode::safe);
  EXPECT_EQ(second.app->mode_reason(), ModeReason::unexpected_reset);
  EXPECT_EQ(second.app->boot_record().boot_count, 2u);
}

TEST(App, UncleanResetDuringDeployRestartsTheDeployWait) {
  FakeStorage nvm;
  {
    Boot first(nvm, test_config());
    first.app->boot();
    first.run_until(3 * kSecond);
    ASSERT_EQ(first.app->mode(), Mode::deploy);
  }
  Boot second(nvm, test_config(), hal::ResetCause::brown_out);
  second.app->boot();
  EXPECT_EQ(second.app->mode(), Mode::deploy);
  EXPECT_EQ(second.app->mode_reason(), ModeReason::unexpected_reset);
  second.run_until(5 * kSecond);
  EXPECT_EQ(second.app->mode(), Mode::deploy);  // the whole wait again
  second.run_until(5 * kSecond + 1);
  EXPECT_EQ(second.app->mode(), Mode::nominal);
}

TEST(App, CleanShutdownThenRebootResumesNominal) {
  FakeStorage nvm;
  {
    Boot first(nvm, test_config());
    first.app->boot();
    first.run_until(6 * kSecond);
    ASSERT_EQ(first.app->mode(), Mode::nominal);
    first.app->shutdown();
    const auto stats = first.uart.lines_starting("STATS");
    ASSERT_EQ(stats.size(), 4u);
    EXPECT_EQ(stats[0].rfind("STATS node=sat-a task=health runs=6 overruns=0", 0), 0u) << stats[0];
    EXPECT_EQ(stats[1].rfind("STATS node=sat-a task=mode runs=6 overruns=0", 0), 0u) << stats[1];
    EXPECT_EQ(stats[2].rfind("STATS node=sat-a task=heartbeat runs=3 overruns=0", 0), 0u)
        << stats[2];
    EXPECT_EQ(stats[3].rfind("STATS node=sat-a task=power runs=6 overruns=0", 0), 0u) << stats[3];
    const auto down = first.uart.lines_starting("SHUTDOWN");
    ASSERT_EQ(down.size(), 1u);
    EXPECT_EQ(down[0], "SHUTDOWN node=sat-a clean=1 boot=1");
    const BootRecord r = stored_record(nvm);
    EXPECT_TRUE(r.clean_shutdown);
    EXPECT_EQ(r.last_mode, Mode::nominal);
  }
  Boot second(nvm, test_config(), hal::ResetCause::software);
  second.app->boot();
  EXPECT_EQ(second.app->mode(), Mode::nominal);
  EXPECT_EQ(second.app->mode_reason(), ModeReason::boot);
  EXPECT_EQ(second.app->boot_record().boot_count, 2u);
  const auto lines = second.uart.lines();
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0],
            "BOOT node=sat-a boot=2 reset=software prev_clean=1 record=loaded selftest=pass "
            "failed_checks=0");
  EXPECT_EQ(lines[1], "MODE from=boot to=nominal reason=boot t_s=0");
  EXPECT_FALSE(stored_record(nvm).clean_shutdown);  // this boot is not clean yet
  EXPECT_EQ(stored_record(nvm).boot_count, 2u);
}

TEST(App, CleanRebootKeepsLowPowerWithItsReason) {
  FakeStorage nvm;
  {
    Boot first(nvm, test_config());
    first.app->boot();
    ASSERT_EQ(first.app->request_mode(Mode::low_power, ModeReason::battery_low), Status::ok);
    first.app->shutdown();
  }
  Boot second(nvm, test_config());
  second.app->boot();
  EXPECT_EQ(second.app->mode(), Mode::low_power);
  EXPECT_EQ(second.app->mode_reason(), ModeReason::battery_low);
}

TEST(App, HeartbeatLinesHaveTheirFields) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  b.run_until(4 * kSecond + 1);
  const auto hb = b.uart.lines_starting("HB");
  ASSERT_EQ(hb.size(), 3u);  // t = 0, 2, 4 s
  EXPECT_EQ(hb[0], "HB node=sat-a n=1 t_s=0 mode=deploy boot=1 vbat=3.873 ovr=0 worst_us=0 "
                   "cpu_pm=0 wdt=1");
  EXPECT_EQ(hb[2], "HB node=sat-a n=3 t_s=4 mode=deploy boot=1 vbat=3.873 ovr=0 worst_us=0 "
                   "cpu_pm=0 wdt=5");
  b.adc.set_mv(1100);  // 1.100 V at the pin -> 4.260 V
  b.run_until(6 * kSecond + 1);
  const auto later = b.uart.lines_starting("HB");
  ASSERT_EQ(later.size(), 4u);
  EXPECT_EQ(later[3], "HB node=sat-a n=4 t_s=6 mode=nominal boot=1 vbat=4.260 ovr=0 worst_us=0 "
                      "cpu_pm=0 wdt=7");
}

TEST(App, HealthTaskKicksTheWatchdogEverySecond) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.app->boot();
  EXPECT_TRUE(b.wdt.started);
  EXPECT_EQ(b.wdt.timeout, 8000u);
  b.run_until(10 * kSecond + 1);
  EXPECT_EQ(b.wdt.kicks_before_start, 0u);
  EXPECT_EQ(b.wdt.kicks, 11u);  // t = 0 .. 10 s
  EXPECT_EQ(b.app->telemetry().watchdog_kicks, b.wdt.kicks);
  for (size_t i = 1; i < b.wdt.kick_times.size(); ++i)
    EXPECT_EQ(b.wdt.kick_times[i] - b.wdt.kick_times[i - 1], kSecond);
}

TEST(App, BatteryReadErrorsAreCountedNotFatal) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.adc.status = Status::timeout;
  b.app->boot();
  b.run_until(3 * kSecond + 1);
  EXPECT_EQ(b.app->telemetry().battery_read_errors, 4u);  // sampled every 1 s: 0..3
  EXPECT_EQ(b.app->telemetry().battery_mv, 0u);
  EXPECT_EQ(b.app->mode(), Mode::deploy);
}

TEST(App, StorageFailuresAreCountedAndTheRunIsNotClean) {
  FakeStorage nvm;
  nvm.fail_all = true;
  Boot b(nvm, test_config());
  b.power.schedule(3 * kSecond, hal::kEventShutdown);
  const auto outcome = b.app->run();
  EXPECT_TRUE(outcome.selftest_passed);
  EXPECT_FALSE(outcome.clean_shutdown);
  EXPECT_EQ(outcome.exit_code(), 4);
  EXPECT_EQ(b.app->mode(), Mode::deploy);  // no record: treated as a first boot
  EXPECT_GE(b.app->telemetry().boot_record_failures, 2u);  // boot and shutdown
}

TEST(App, RunStopsAtShutdownWithExitCodeZero) {
  FakeStorage nvm;
  Boot b(nvm, test_config());
  b.power.schedule(7 * kSecond + 500, hal::kEventShutdown);
  const auto outcome = b.app->run();
  EXPECT_EQ(outcome.exit_code(), 0);
  EXPECT_EQ(b.clock.now_us(), 7 * kSecond + 500);
  EXPECT_EQ(b.app->mode(), Mode::nominal);
  EXPECT_TRUE(stored_record(nvm).clean_shutdown);
  EXPECT_EQ(b.power.idle_forever, 0u);
}

TEST(App, FailedSelfTestRunExitsWithThree) {
  FakeStorage nvm;
  AppConfig cfg = test_config();
  cfg.inject_selftest_fault = true;
  Boot b(nvm, cfg);
  b.power.schedule(2 * kSecond, hal::kEventShutdown);
  EXPECT_EQ(b.app->run().exit_code(), 3);
}

// AppConfig accepts any heartbeat_period_s > 0 (parse_config too), and the
// scheduler's periods are 32-bit microseconds: a period beyond 4294 s must
// never make the heartbeat faster than configured.
TEST(App, LongHeartbeatPeriodDoesNotWrapIntoAFastOne) {
  FakeStorage nvm;
  AppConfig cfg = test_config();
  cfg.heartbeat_period_s = 4295;  // 4295e6 us does not fit in 32 bits
  Boot b(nvm, cfg);
  b.app->boot();
  b.run_until(10 * kSecond);
  EXPECT_LE(b.uart.lines_starting("HB").size(), 1u);
  const auto hb = b.app->task_id(swarmsat::app::kTaskHeartbeat);
  EXPECT_GE(b.app->scheduler().period_us(hb), 4294u * kSecond);
}

}  // namespace
