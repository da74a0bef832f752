// The dosimeter task through the App when its I2C bus is held low
// (docs/i2c-fault-isolation.md): the ADS122C04 and a second device sit on the
// simulator's I2C bus model (port_host/sim/devices/i2c_bus_model) at the fake
// clock's time. A releasable fault is cleared by the backend's recovery and
// the guard's one retry, unseen by the readings; a latched one makes the
// guard back off (1, 2, 4, 8 readings) and isolate the ADC, while the task
// keeps its 30 s grid, fails its readings at once and counts them; after the
// release the next probe restores good readings, and the other device on the
// bus works again.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/tasks/dosimeter_task.hpp"
#include "port_host/sim/devices/dosimeter_model.hpp"
#include "port_host/sim/devices/i2c_bus_model.hpp"
#include "support/fake_hal.hpp"

namespace {

using swarmsat::Status;
using swarmsat::drivers::I2cGuardState;
using swarmsat::sim::DosimeterModel;
using swarmsat::sim::I2cBusModel;
using swarmsat::sim::SdaFault;
using swarmsat::tasks::DosimeterReading;
using swarmsat::test::FakeClock;

constexpr uint64_t kS = 1'000'000;
constexpr uint64_t kMs = 1'000;
constexpr uint8_t kImu = 0x68;

// The node's I2C master over the simulator's bus model, at the fake clock.
class BusModelI2c final : public hal::I2cBus {
 public:
  BusModelI2c(I2cBusModel& bus, FakeClock& clock) : bus_(bus), clock_(clock) {}
  Status transfer(uint8_t addr, const uint8_t* w, size_t wlen, uint8_t* r, size_t rlen) override {
    return bus_.transfer(clock_.now_us(), addr, w, wlen, r, rlen);
  }

 private:
  I2cBusModel& bus_;
  FakeClock& clock_;
};

class RegisterDevice final : public swarmsat::sim::I2cModel {
 public:
  Status transfer(uint64_t, const uint8_t*, size_t, uint8_t* r, size_t rlen) override {
    for (size_t i = 0; i < rlen; ++i) r[i] = 0xD8;  // BMX160 CHIP_ID
    return Status::ok;
  }
};

class RecordingSink final : public swarmsat::tasks::DosimeterSink {
 public:
  void on_dosimeter_reading(const DosimeterReading& r) override { readings.push_back(r); }
  std::vector<DosimeterReading> readings;
};

struct Sat {
  Sat() {
    swarmsat::app::AppConfig cfg;
    cfg.name = "sat-a";
    cfg.deploy_wait_s = 1;
    bus.attach(DosimeterModel::kAddress, model);
    bus.attach(kImu, imu);
    const swarmsat::app::Board board{
        clock,     power, uart,    nvm,     0, wdt,     reset,
        battery,   3873,  nullptr, nullptr, 0, nullptr, swarmsat::app::kPyCubedSolarMaPerPinVMilli,
        &dosimeter};
    app = std::make_unique<swarmsat::app::App>(board, cfg);
    app->set_dosimeter_sink(&sink);
    app->boot();
  }
  void run_until(uint64_t t_us) {
    for (int guard = 0; guard < 2000000 && clock.now_us() < t_us; ++guard)
      if (!app->step()) return;
  }
  const swarmsat::tasks::DosimeterTask& task() const { return *app->dosimeter(); }
  Status read_imu() {
    const uint8_t reg = 0;
    uint8_t id = 0;
    const Status s = master.transfer(kImu, &reg, 1, &id, 1);
    return s == Status::ok && id != 0xD8 ? Status::io_error : s;
  }

  FakeClock clock;
  swarmsat::test::FakePower power{clock};
  swarmsat::test::FakeUart uart;
  swarmsat::test::FakeStorage nvm;
  swarmsat::test::FakeWatchdog wdt{&clock};
  swarmsat::test::FakeResetInfo reset;
  swarmsat::test::FakeAdc battery{2000};
  DosimeterModel model{11};
  RegisterDevice imu;
  I2cBusModel bus;
  BusModelI2c master{bus, clock};
  swarmsat::app::I2cDevice dosimeter{master, DosimeterModel::kAddress};
  RecordingSink sink;
  std::unique_ptr<swarmsat::app::App> app;
};

TEST(DosimeterI2c, AReleasableStuckSdaIsClearedByTheRecoveryAndOneRetry) {
  Sat s;
  s.run_until(45 * kS);
  s.bus.hold_sda_low(SdaFault::releasable, 4);
  s.run_until(91 * kS);
  ASSERT_EQ(s.sink.readings.size(), 4u);  // 0, 30, 60, 90 s
  for (const DosimeterReading& r : s.sink.readings)
    EXPECT_TRUE(r.radfet_valid[0] && r.radfet_valid[1] && r.temperature_valid) << r.t_us;
  const auto& st = s.task().stats();
  EXPECT_EQ(st.failed_readings, 0u);
  EXPECT_EQ(st.i2c.bus_errors, 1u);  // the 60 s reading's first transfer found SDA low ...
  EXPECT_EQ(st.i2c.retries, 1u);     // ... the backend's recovery freed it, the retry went through
  EXPECT_EQ(st.i2c.failures, 0u);
  EXPECT_EQ(st.i2c.state, static_cast<uint8_t>(I2cGuardState::healthy));
  EXPECT_EQ(s.bus.stats().recoveries, 1u);
  EXPECT_EQ(s.bus.stats().recovery_pulses, 4u);
  EXPECT_EQ(s.uart.lines_starting("DOSIMETER").size(), 0u);
  EXPECT_EQ(s.read_imu(), Status::ok);
}

TEST(DosimeterI2c, ALatchedStuckSdaIsBackedOffIsolatedAndRestoredWhileTheTaskKeepsItsGrid) {
  Sat s;
  s.run_until(45 * kS);
  s.bus.hold_sda_low(SdaFault::latched);
  EXPECT_EQ(s.read_imu(), Status::bus_error);  // the whole bus is down, not only the ADC
  s.run_until(700 * kS);
  const auto* guard = s.task().guard();
  ASSERT_NE(guard, nullptr);
  EXPECT_EQ(guard->state(), I2cGuardState::isolated);
  s.bus.clear_sda_fault();              // the culprit's power cycled
  EXPECT_EQ(s.read_imu(), Status::ok);  // the other device works again at once
  s.run_until(1111 * kS);

  // A reading every 30 s from 0 to 1110 s, each on its grid and finished in
  // the run that started it when it failed.
  ASSERT_EQ(s.sink.readings.size(), 38u);
  std::vector<uint64_t> tried_s;
  for (size_t i = 0; i < s.sink.readings.size(); ++i) {
    const DosimeterReading& r = s.sink.readings[i];
    EXPECT_GE(r.t_us, i * 30 * kS);
    EXPECT_LE(r.t_us, i * 30 * kS + 10 * kMs);
    EXPECT_EQ(r.sequence, i + 1);
    if (r.any_valid()) tried_s.push_back(r.t_us / kS);
  }
  EXPECT_EQ(tried_s,
            (std::vector<uint64_t>{0, 30, 1110}));  // good before the fault and after the probe
  EXPECT_TRUE(s.sink.readings.back().radfet_valid[0] && s.sink.readings.back().temperature_valid);

  const auto& st = s.task().stats();
  // Bus attempts at 60, 120, 210, 360 and 630 s (back-offs of 1, 2, 4 and 8
  // readings); isolated at 630 s; the probe at 1110 s (every 16th reading).
  EXPECT_EQ(st.failed_readings, 35u);
  EXPECT_EQ(st.skipped_readings, 30u);
  EXPECT_EQ(st.last_status, static_cast<uint32_t>(Status::bus_error));
  EXPECT_EQ(st.i2c.failures, 5u);
  EXPECT_EQ(st.i2c.bus_errors, 10u);  // each attempt: the transfer and its one retry
  EXPECT_EQ(st.i2c.retries, 5u);
  EXPECT_EQ(st.i2c.skipped, 30u);
  EXPECT_EQ(st.i2c.isolations, 1u);
  EXPECT_EQ(st.i2c.probes, 1u);
  EXPECT_EQ(st.i2c.restorations, 1u);
  EXPECT_EQ(st.i2c.consecutive_failures, 0u);
  EXPECT_EQ(st.i2c.state, static_cast<uint8_t>(I2cGuardState::healthy));
  // The backend tried to recover the bus for each of those transactions
  // (and the IMU's), nine pulses each, in vain.
  EXPECT_EQ(s.bus.stats().stuck, 11u);
  EXPECT_EQ(s.bus.stats().recovery_attempts, 11u);
  EXPECT_EQ(s.bus.stats().recoveries, 0u);
  EXPECT_EQ(s.bus.stats().recovery_pulses, 11u * I2cBusModel::kRecoveryPulses);

  const auto lines = s.uart.lines_starting("DOSIMETER");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "DOSIMETER node=sat-a event=fail status=bus_error channel=0 t_ms=60000");
  EXPECT_EQ(lines[1], "DOSIMETER node=sat-a event=isolated failures=5 t_ms=630000");
  EXPECT_EQ(lines[2].rfind("DOSIMETER node=sat-a event=recovered t_ms=1110", 0), 0u) << lines[2];

  // Nothing else waited: no overrun, the heartbeat on time, and the
  // dosimeter's runs bounded (a failed reading is one run).
  EXPECT_EQ(s.app->scheduler().total_overruns(), 0u);
  EXPECT_EQ(s.uart.lines_starting("HB").size(), 19u);  // 0, 60, ..., 1080 s
  const auto id = s.app->task_id(swarmsat::app::kTaskDosimeter);
  EXPECT_LE(s.app->scheduler().stats(id).runs, 3u * 4u + 35u + 1u);
}

}  // namespace
