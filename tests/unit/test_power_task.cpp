// The power task and the low-power policy through the real App, on fake
// ADCs for the battery and the solar current, with the real SX1276 driver on
// the simulator's register-level model so the beacon is real: a falling
// battery takes the satellite into low power with reason battery_low (beacon
// every 120 s, the low_battery flag set), a recovery takes it back with
// battery_recovered; ground commands into and out of low power with the
// documented precedence (firmware/app/power_policy.hpp); the reasons in the
// MODE line, the boot record, the snapshot and the beacon; the solar fields
// of the beacon; deploy untouched; a clean reboot resuming low power; read
// failures; the configuration keys.
#include <gtest/gtest.h>

#include "support/test_key.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/boot_record.hpp"
#include "firmware/app/config_parse.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "support/fake_hal.hpp"
#include "support/sx1276_bench.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Result;
using swarmsat::Status;
using swarmsat::app::App;
using swarmsat::app::AppConfig;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
using swarmsat::sim::Sx1276Model;
using swarmsat::test::FakeAdc;
using swarmsat::test::FakeClock;
using swarmsat::test::FakeResetInfo;
using swarmsat::test::FakeStorage;
using swarmsat::test::FakeUart;
using swarmsat::test::FakeWatchdog;
using swarmsat::test::ModelPin;
using swarmsat::test::ModelSpi;
using Bytes = std::vector<uint8_t>;

using swarmsat::test::kTestKey;
constexpr KeyRef kKey = swarmsat::test::kTestKeyRef;
constexpr uint8_t kSat = 0x3A;
constexpr uint64_t kS = 1'000'000;
constexpr hal::EventMask kDio0Event = 1u << 3;

// Pin millivolts for a battery voltage through PyCubed's 3.873 divider.
constexpr uint32_t kPin7000 = 1807;  // 6999 mV
constexpr uint32_t kPin7400 = 1911;  // 7401 mV
constexpr uint32_t kPin7746 = 2000;  // 7746 mV
constexpr uint32_t kPin7800 = 2014;  // 7800 mV

using swarmsat::test::ModelPower;

AppConfig sat_config() {
  AppConfig cfg;
  cfg.name = "sat-a";
  cfg.deploy_wait_s = 1;
  cfg.health_period_ms = 1000;
  cfg.heartbeat_period_s = 60;
  cfg.battery_sample_s = 10;
  cfg.satellite_id = kSat;
  cfg.command_key = kKey;
  return cfg;
}

Bytes sign(CommandId cmd, uint32_t seq, const Bytes& args = {}) {
  return swarmsat::test::sign_command(kSat, static_cast<uint8_t>(cmd), seq, args);
}
Bytes set_mode(Mode m) { return {static_cast<uint8_t>(m)}; }

// One satellite; the boot-record storage may outlive it (a reboot).
struct Sat {
  explicit Sat(AppConfig c = sat_config(), FakeStorage* shared_nvm = nullptr, bool with_solar = true)
      : cfg(c), nvm(shared_nvm ? *shared_nvm : own_nvm) {
    const swarmsat::app::Board board{clock, power, uart,  nvm,  0,          wdt,
                                     reset, battery, 3873, &uhf, &cmd_store, 0,
                                     with_solar ? &solar : nullptr,
                                     swarmsat::app::kPyCubedSolarMaPerPinVMilli, nullptr};
    app = std::make_unique<App>(board, cfg);
  }
  void boot_to_nominal() {
    app->boot();
    run_until(2 * kS);
    ASSERT_EQ(app->mode(), Mode::nominal);
  }
  // Steps until everything due strictly before t has run.
  void run_until(uint64_t t_us) {
    for (int guard = 0; guard < 20000000 && clock.now_us() < t_us; ++guard)
      if (!app->step()) return;
  }
  std::vector<Beacon> beacons() const {
    std::vector<Beacon> v;
    for (const auto& f : model.transmissions()) {
      if (f.payload.size() != kBeaconSize || f.payload[0] != kBeaconBroadcast) continue;
      auto b = decode_beacon(f.payload.data(), f.payload.size());
      EXPECT_TRUE(b.ok());
      if (b.ok()) v.push_back(b.value());
    }
    return v;
  }
  std::vector<uint64_t> beacon_times() const {
    std::vector<uint64_t> v;
    for (const auto& f : model.transmissions())
      if (f.payload.size() == kBeaconSize && f.payload[0] == kBeaconBroadcast) v.push_back(f.start_us);
    return v;
  }
  // A command straight into the handler; its ack result (or -1: no reply).
  int command(const Bytes& frame) {
    uint8_t out[kReplyMaxSize];
    const size_t n = app->commands()->on_uplink(frame.data(), frame.size(), -75, clock.now_us(), out,
                                                sizeof(out));
    if (n == 0) return -1;
    const Result<ReplyFrame> r = verify_reply(out, n, kKey);
    return r.ok() ? r.value().ack.result : -2;
  }
  uint32_t beacon_period_us() const {
    return app->scheduler().period_us(app->task_id(swarmsat::app::kTaskBeacon));
  }
  const swarmsat::app::Telemetry& tlm() const { return app->telemetry(); }

  AppConfig cfg;
  FakeClock clock;
  Sx1276Model model;
  ModelPower power{clock, model, kDio0Event};
  FakeUart uart;
  FakeStorage own_nvm;
  FakeStorage& nvm;
  FakeStorage cmd_store;
  FakeWatchdog wdt{&clock};
  FakeResetInfo reset;
  FakeAdc battery{kPin7746};
  FakeAdc solar{0};
  ModelSpi spi{model, clock};
  ModelPin nreset{ModelPin::Role::reset, model, clock, kDio0Event};
  ModelPin dio0{ModelPin::Role::dio0, model, clock, kDio0Event};
  swarmsat::app::UhfRadioPins uhf{spi, nreset, dio0};
  std::unique_ptr<App> app;
};

bool has_line(const FakeUart& u, const std::string& line) {
  const auto lines = u.lines();
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

// ------------------------------------------------------------ the battery

TEST(PowerTask, SamplesTheBatteryEveryPeriodAndPublishesIt) {
  Sat s;
  s.boot_to_nominal();
  s.run_until(95 * kS);
  EXPECT_EQ(s.battery.reads, 10u);  // t = 0, 10, .., 90 s
  EXPECT_EQ(s.tlm().battery_mv, 7746u);
  EXPECT_EQ(s.tlm().battery_filtered_mv, 7746u);
  EXPECT_EQ(s.tlm().battery_read_errors, 0u);
  const auto& sched = s.app->scheduler();
  const auto id = s.app->task_id(swarmsat::app::kTaskPower);
  EXPECT_STREQ(sched.name(id), "power");
  EXPECT_EQ(sched.period_us(id), 10 * kS);
  EXPECT_EQ(sched.stats(id).runs, 10u);
}

TEST(PowerTask, FallingBatteryEntersLowPowerAndRecoveryLeavesIt) {
  Sat s;
  s.boot_to_nominal();
  s.run_until(100 * kS);
  EXPECT_EQ(s.beacon_period_us(), 30 * kS);
  s.battery.set_mv(kPin7000);  // 7.0 V from the 100 s sample on
  s.run_until(175 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);  // filtered low from 120 s, not yet held
  s.run_until(181 * kS);
  ASSERT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::battery_low);
  EXPECT_EQ(s.app->mode_entered_us(), 180 * kS);
  EXPECT_TRUE(has_line(s.uart, "MODE from=nominal to=low_power reason=battery_low t_s=180"));
  EXPECT_EQ(s.beacon_period_us(), 120 * kS);  // the mode table's low-power beacon
  EXPECT_EQ(s.tlm().low_power_entries_battery, 1u);
  EXPECT_TRUE(s.tlm().battery_low);
  EXPECT_EQ(s.tlm().battery_filtered_mv, 6999u);
  // Recorded: the boot record and the snapshot carry the reason.
  swarmsat::app::BootRecordStore store(s.nvm, 0);
  EXPECT_EQ(store.load().value_or({}).last_mode, Mode::low_power);
  EXPECT_EQ(store.load().value_or({}).last_reason, ModeReason::battery_low);
  TelemetrySnapshot snap;
  s.app->fill_snapshot(snap);
  EXPECT_EQ(snap.mode, static_cast<uint8_t>(Mode::low_power));
  EXPECT_EQ(snap.mode_reason, static_cast<uint8_t>(ModeReason::battery_low));
  EXPECT_EQ(snap.battery_mv, 6999u);

  // Beacons every 2 min now (240, 360 s), flagged low battery.
  s.run_until(400 * kS);
  const auto times = s.beacon_times();
  ASSERT_GE(times.size(), 2u);
  EXPECT_GE(times[times.size() - 1] - times[times.size() - 2], 120 * kS - 1);
  const Beacon last = s.beacons().back();
  EXPECT_TRUE(last.low_battery);
  EXPECT_EQ(last.phase, MissionPhase::late);
  EXPECT_NEAR(last.battery_percent, 0, 0.5);

  // Charging to 7.8 V from the 400 s sample: filtered high at 420 s, held at 720 s.
  s.battery.set_mv(kPin7800);
  s.run_until(715 * kS);
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  s.run_until(721 * kS);
  ASSERT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::battery_recovered);
  EXPECT_EQ(s.app->mode_entered_us(), 720 * kS);
  EXPECT_TRUE(has_line(s.uart, "MODE from=low_power to=nominal reason=battery_recovered t_s=720"));
  EXPECT_EQ(s.beacon_period_us(), 30 * kS);
  EXPECT_EQ(s.tlm().low_power_exits_recovered, 1u);
  EXPECT_FALSE(s.tlm().battery_low);
  s.run_until(800 * kS);
  EXPECT_FALSE(s.beacons().back().low_battery);
  EXPECT_EQ(s.beacons().back().phase, MissionPhase::cruise);
}

TEST(PowerTask, ShortDipsAndBandWanderingNeverChangeTheMode) {
  Sat s;
  s.boot_to_nominal();
  uint64_t t = 10 * kS;
  for (int cycle = 0; cycle < 30; ++cycle) {
    s.battery.set_mv(kPin7000);  // 50 s low: the filtered run is shorter than 60 s
    s.run_until(t += 50 * kS);
    s.battery.set_mv(kPin7400);  // the band
    s.run_until(t += 200 * kS);
  }
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.tlm().mode_entries[static_cast<uint8_t>(Mode::low_power)], 0u);
}

TEST(PowerTask, LowBatteryDuringDeployWaitsForDeployToEnd) {
  AppConfig cfg = sat_config();
  cfg.deploy_wait_s = 100;
  Sat s(cfg);
  s.battery.set_mv(kPin7000);
  s.app->boot();
  s.run_until(100 * kS);
  EXPECT_EQ(s.app->mode(), Mode::deploy);  // the deployer's quiet time holds
  EXPECT_TRUE(s.tlm().battery_low);         // the condition is tracked all along
  EXPECT_TRUE(s.model.transmissions().empty());
  s.run_until(111 * kS);
  // Deploy ends at 100 s; the next power sample (110 s) finds the low held.
  ASSERT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::battery_low);
  EXPECT_EQ(s.app->mode_entered_us(), 110 * kS);
}

TEST(PowerTask, SafeModeIsLeftAloneByThePolicy) {
  AppConfig cfg = sat_config();
  Sat s(cfg);
  s.boot_to_nominal();
  ASSERT_EQ(s.app->request_mode(Mode::safe, ModeReason::ground_command), Status::ok);
  s.battery.set_mv(kPin7000);
  s.run_until(600 * kS);
  EXPECT_EQ(s.app->mode(), Mode::safe);
}

// ---------------------------------------------------- ground commands

TEST(PowerTask, GroundLowPowerOnAGoodBatteryIsNotUndone) {
  Sat s;
  s.boot_to_nominal();
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 1, set_mode(Mode::low_power))),
            static_cast<int>(AckResult::executed));
  EXPECT_EQ(s.app->mode_reason(), ModeReason::ground_command);
  s.battery.set_mv(kPin7800);  // a fine battery for two hours
  s.run_until(7200 * kS);
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::ground_command);
  EXPECT_EQ(s.tlm().low_power_exits_recovered, 0u);
  EXPECT_FALSE(s.beacons().back().low_battery);  // low power, but not a low battery
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 2, set_mode(Mode::nominal))),
            static_cast<int>(AckResult::executed));
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.beacon_period_us(), 30 * kS);
}

TEST(PowerTask, GroundExitIsRefusedWhileTheBatteryIsBelowTheEntryThreshold) {
  Sat s;
  s.boot_to_nominal();
  s.battery.set_mv(kPin7000);
  s.run_until(200 * kS);
  ASSERT_EQ(s.app->mode(), Mode::low_power);
  // Refused, acked as such, counted, said on the console; nothing changes.
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 1, set_mode(Mode::nominal))),
            static_cast<int>(AckResult::refused));
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 2, set_mode(Mode::safe))),
            static_cast<int>(AckResult::refused));
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::battery_low);
  EXPECT_EQ(s.tlm().ground_exits_refused, 2u);
  EXPECT_EQ(s.app->refused_transitions(), 0u);  // the table allowed it; the battery did not
  EXPECT_TRUE(has_line(s.uart, "POWER node=sat-a event=ground_exit_refused to=nominal vbat=6.999"));
  // A ground command into low power is always obeyed (here: already there).
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 3, set_mode(Mode::low_power))),
            static_cast<int>(AckResult::executed));

  // In the band (7.4 V, not recovered): the ground may take it out ...
  s.battery.set_mv(kPin7400);
  s.run_until(240 * kS);
  EXPECT_EQ(s.app->mode(), Mode::low_power);  // the policy itself waits for 7.6 V
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 4, set_mode(Mode::nominal))),
            static_cast<int>(AckResult::executed));
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::ground_command);
  // ... and the policy leaves it there while the battery stays in the band.
  s.run_until(4000 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  // Below again: back to low power after a full new debounce.
  s.battery.set_mv(kPin7000);  // from the 4000 s sample: filtered at 4020 s, held at 4080 s
  s.run_until(4081 * kS);
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.app->mode_entered_us(), 4080 * kS);
  EXPECT_EQ(s.tlm().low_power_entries_battery, 2u);
}

TEST(PowerTask, ADeadBatteryAdcIsCountedAndBlocksNoGroundCommand) {
  Sat s;
  s.boot_to_nominal();
  s.battery.set_mv(kPin7000);
  s.run_until(200 * kS);
  ASSERT_EQ(s.app->mode(), Mode::low_power);
  s.battery.status = Status::timeout;
  s.run_until(260 * kS);  // 5 failed reads (200 .. 250 s) empty the filter
  EXPECT_EQ(s.tlm().battery_read_errors, 6u);
  EXPECT_EQ(s.app->mode(), Mode::low_power);  // no data, no decision
  EXPECT_EQ(s.command(sign(CommandId::set_mode, 1, set_mode(Mode::nominal))),
            static_cast<int>(AckResult::executed));
  s.run_until(1000 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
}

// ------------------------------------------------------------ reboots

TEST(PowerTask, ACleanRebootResumesBatteryLowPowerUntilTheBatteryRecovers) {
  FakeStorage nvm;
  {
    Sat first(sat_config(), &nvm);
    first.boot_to_nominal();
    first.battery.set_mv(kPin7000);
    first.run_until(200 * kS);
    ASSERT_EQ(first.app->mode(), Mode::low_power);
    first.app->shutdown();
  }
  Sat second(sat_config(), &nvm);
  second.battery.set_mv(kPin7800);
  second.app->boot();
  EXPECT_EQ(second.app->mode(), Mode::low_power);
  EXPECT_EQ(second.app->mode_reason(), ModeReason::battery_low);
  EXPECT_TRUE(second.tlm().battery_low || second.app->power().policy().battery_low());
  second.run_until(295 * kS);
  EXPECT_EQ(second.app->mode(), Mode::low_power);  // a good battery, but held 300 s first
  second.run_until(301 * kS);
  EXPECT_EQ(second.app->mode(), Mode::nominal);
  EXPECT_EQ(second.app->mode_reason(), ModeReason::battery_recovered);
}

// -------------------------------------------------------- solar current

TEST(PowerTask, SolarCurrentAndChargingFlagInTheBeacon) {
  Sat s;
  s.solar.set_mv(306);  // 306 mV on L1PROG: 50.05 mA
  s.boot_to_nominal();
  s.run_until(31 * kS);
  EXPECT_EQ(s.tlm().solar_ma, 50u);
  EXPECT_TRUE(s.tlm().solar_charging);
  ASSERT_EQ(s.beacons().size(), 1u);
  EXPECT_TRUE(s.beacons()[0].solar_charging);
  EXPECT_DOUBLE_EQ(s.beacons()[0].solar_current_ma, 50);
  s.solar.set_mv(20);  // night: 3 mA of offset is not charging
  s.run_until(61 * kS);
  EXPECT_EQ(s.tlm().solar_ma, 3u);
  EXPECT_FALSE(s.tlm().solar_charging);
  ASSERT_EQ(s.beacons().size(), 2u);
  EXPECT_FALSE(s.beacons()[1].solar_charging);
  EXPECT_DOUBLE_EQ(s.beacons()[1].solar_current_ma, 0);
  s.solar.status = Status::io_error;
  s.run_until(91 * kS);
  EXPECT_EQ(s.tlm().solar_read_errors, 3u);  // 70, 80, 90 s
  EXPECT_FALSE(s.tlm().solar_charging);
}

TEST(PowerTask, SolarConversionIsPyCubedsL1progScaling) {
  using swarmsat::tasks::PowerTask;
  EXPECT_EQ(PowerTask::solar_ma_of(1000, swarmsat::app::kPyCubedSolarMaPerPinVMilli), 164u);  // 163.576
  EXPECT_EQ(PowerTask::solar_ma_of(2445, swarmsat::app::kPyCubedSolarMaPerPinVMilli), 400u);  // 399.9
  EXPECT_EQ(PowerTask::solar_ma_of(0, swarmsat::app::kPyCubedSolarMaPerPinVMilli), 0u);
  EXPECT_EQ(PowerTask::battery_mv_of(2000, 3873), 7746u);
  EXPECT_EQ(PowerTask::battery_mv_of(1807, 3873), 6999u);
}

TEST(PowerTask, WithoutASolarAdcNothingIsCharging) {
  Sat s(sat_config(), nullptr, /*with_solar=*/false);
  s.boot_to_nominal();
  s.run_until(31 * kS);
  EXPECT_EQ(s.solar.reads, 0u);
  EXPECT_FALSE(s.beacons().at(0).solar_charging);
  EXPECT_EQ(s.tlm().solar_read_errors, 0u);
}

// --------------------------------------- low power: sleeping, not waiting

TEST(PowerTask, InLowPowerTheSchedulerSleepsBetweenTasksAndTheTasksKeepTheirRates) {
  Sat s;
  s.boot_to_nominal();
  s.battery.set_mv(kPin7000);
  s.run_until(181 * kS);
  ASSERT_EQ(s.app->mode(), Mode::low_power);
  const auto& sched = s.app->scheduler();
  const auto power_id = s.app->task_id(swarmsat::app::kTaskPower);
  const auto hb_id = s.app->task_id(swarmsat::app::kTaskHeartbeat);
  const uint32_t runs0 = sched.stats(power_id).runs;
  const uint32_t hb0 = sched.stats(hb_id).runs;
  const uint32_t sleeps0 = s.power.sleeps;
  s.run_until(181 * kS + 3600 * kS);
  EXPECT_EQ(sched.stats(power_id).runs - runs0, 360u);  // every 10 s, never held up
  EXPECT_EQ(sched.stats(hb_id).runs - hb0, 12u);        // the low-power heartbeat: 5 min
  EXPECT_EQ(sched.period_us(hb_id), 300 * kS);
  EXPECT_GT(s.power.sleeps - sleeps0, 3600u);  // slept between the health ticks and the rest
  EXPECT_EQ(sched.total_overruns(), 0u);
}

// ---------------------------------------------------------- configuration

TEST(PowerTask, ConfigurationKeys) {
  AppConfig cfg;
  char name[16] = {};
  const auto r = swarmsat::app::parse_config(
      "low_power_enter_mv=7000 low_power_enter_s=30 low_power_exit_mv=7500 low_power_exit_s=600 "
      "dosimeter_period_s=60",
      cfg, name, sizeof(name));
  EXPECT_EQ(r.applied, 5u);
  EXPECT_EQ(r.rejected, 0u);
  EXPECT_EQ(cfg.low_power_enter_mv, 7000u);
  EXPECT_EQ(cfg.low_power_enter_s, 30u);
  EXPECT_EQ(cfg.low_power_exit_mv, 7500u);
  EXPECT_EQ(cfg.low_power_exit_s, 600u);
  EXPECT_EQ(cfg.dosimeter_period_s, 60u);
  AppConfig bad;
  const auto b = swarmsat::app::parse_config(
      "low_power_enter_mv=0 low_power_exit_mv=20001 low_power_enter_s=86401 dosimeter_period_s=0 "
      "low_power_exit_s=x",
      bad, name, sizeof(name));
  EXPECT_EQ(b.applied, 0u);
  EXPECT_EQ(b.rejected, 5u);
  EXPECT_EQ(bad.low_power_enter_mv, AppConfig{}.low_power_enter_mv);
}

TEST(PowerTask, ConfiguredThresholdsAreUsed) {
  AppConfig cfg = sat_config();
  cfg.low_power_enter_mv = 7800;  // everything below 7.8 V is low
  cfg.low_power_enter_s = 20;
  cfg.low_power_exit_mv = 8000;
  Sat s(cfg);
  s.boot_to_nominal();
  s.run_until(21 * kS);
  EXPECT_EQ(s.app->mode(), Mode::low_power);  // 7.746 V held 20 s (0 .. 20 s), deploy over at 1 s
  EXPECT_EQ(s.app->mode_entered_us(), 20 * kS);
}

TEST(PowerTask, AnInconsistentBandIsReportedAndTheDefaultsFly) {
  AppConfig cfg = sat_config();
  cfg.low_power_enter_mv = 7700;
  cfg.low_power_exit_mv = 7600;
  Sat s(cfg);
  s.boot_to_nominal();
  EXPECT_TRUE(has_line(s.uart, "POWER node=sat-a event=config_invalid enter_mv=7200 exit_mv=7600"));
  EXPECT_EQ(s.app->power().policy().config().enter_mv, 7200u);
  s.run_until(600 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);  // 7.746 V is fine by the defaults
}

}  // namespace
