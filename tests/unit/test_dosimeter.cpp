// The TID dosimeter in the firmware (docs/dosimeter.md):
//  - the pure conversions with golden values: ADS122C04 codes to volts and
//    °C (the data sheet's tables), RADFET volts to dose through the assumed
//    response ΔVth = a * D^b with temperature compensation;
//  - the ADS122C04 driver against the simulator's register-level dosimeter
//    model through an I2C adapter (as test_sx1276 does for the radio):
//    configuration, verify, conversion timing, NACK, bus errors, a
//    conversion that never ends (timeout), all counted, none waiting;
//  - the dosimeter task through the App: a reading every 30 s, the sink, the
//    'R' summary rotating with 'H' and 'C' in real beacons, the 'R' golden
//    bytes, a missing or stuck chip counted without stalling anything, the
//    dose following the model's truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/drivers/ads122c04/ads122c04.hpp"
#include "firmware/tasks/dosimeter_task.hpp"
#include "firmware/tasks/dosimetry.hpp"
#include "port_host/sim/devices/dosimeter_model.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "support/fake_hal.hpp"
#include "support/hex.hpp"
#include "support/sx1276_bench.hpp"

namespace {

using swarmsat::Result;
using swarmsat::Status;
using swarmsat::drivers::Ads122c04;
using swarmsat::drivers::Ads122c04Setup;
using swarmsat::drivers::ads122c04_code;
using swarmsat::drivers::ads122c04_temperature_c;
using swarmsat::drivers::ads122c04_volts;
using swarmsat::sim::DosimeterModel;
using swarmsat::test::FakeClock;
using swarmsat::tasks::DosimeterReading;
using swarmsat::tasks::DosimeterTask;
using swarmsat::tasks::RadfetResponse;
namespace reg = swarmsat::drivers::ads122c04;

constexpr uint64_t kS = 1'000'000;
constexpr uint64_t kMs = 1'000;

// ===================================================== pure conversions

int32_t code_of(uint32_t u24) {
  const uint8_t b[3] = {uint8_t(u24 >> 16), uint8_t(u24 >> 8), uint8_t(u24)};
  return ads122c04_code(b);
}

TEST(DosimeterConversion, CodesAreTwosComplement24Bit) {
  EXPECT_EQ(code_of(0x000000), 0);
  EXPECT_EQ(code_of(0x000001), 1);
  EXPECT_EQ(code_of(0x400000), 4194304);
  EXPECT_EQ(code_of(0x7FFFFF), 8388607);
  EXPECT_EQ(code_of(0x800000), -8388608);
  EXPECT_EQ(code_of(0xFFFFFF), -1);
}

TEST(DosimeterConversion, CodeToVoltsIsTwoVrefOverGainOver2To24) {
  EXPECT_DOUBLE_EQ(ads122c04_volts(0x400000, 2.5, 1), 1.25);
  EXPECT_DOUBLE_EQ(ads122c04_volts(1, 2.5, 1), 5.0 / 16777216.0);  // 298.02 nV
  EXPECT_DOUBLE_EQ(ads122c04_volts(0x7FFFFF, 2.5, 1), 2.5 - 2.5 / 8388608.0);
  EXPECT_DOUBLE_EQ(ads122c04_volts(-8388608, 2.5, 1), -2.5);
  EXPECT_DOUBLE_EQ(ads122c04_volts(0x400000, reg::kInternalRefV, 4), 0.256);
  // The golden readings of the 'R' test below.
  EXPECT_NEAR(ads122c04_volts(0x5C28F6, 2.5, 1), 1.8000000715, 1e-10);
  EXPECT_NEAR(ads122c04_volts(0x5EB852, 2.5, 1), 1.8500000238, 1e-10);
}

TEST(DosimeterConversion, TemperatureCodesOfTheDataSheetTable) {
  // Table 13: 14-bit codes, left-justified in the 24-bit result.
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x1000 << 10)), 128.0);  // as a 14-bit value
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0FFF << 10)), 127.96875);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0C80 << 10)), 100.0);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0320 << 10)), 25.0);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0008 << 10)), 0.25);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0001 << 10)), 0.03125);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0000)), 0.0);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x3FF8u << 10 & 0xFFFFFF)), -0.25);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x3CE0u << 10 & 0xFFFFFF)), -25.0);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x3B00u << 10 & 0xFFFFFF)), -40.0);
  // The ten low bits carry no temperature.
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0x0C83FF)), 25.0);
  EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code_of(0xF383FF)), -25.0);
}

TEST(DosimeterConversion, ConversionTimesOfTable12) {
  Ads122c04Setup s = Ads122c04Setup::temperature();
  EXPECT_EQ(s.conversion_time_us(), 50013u);  // 20 SPS: 51213 tCLK = 50.01 ms
  s.reg[1] = static_cast<uint8_t>(6 << reg::kDrShift);
  EXPECT_EQ(s.conversion_time_us(), 1037u);  // 1000 SPS: 1061 tCLK
  s.reg[1] = static_cast<uint8_t>(reg::kModeTurbo);
  EXPECT_EQ(s.conversion_time_us(), 50017u);  // turbo 40 SPS: 51217 tCLK
}

TEST(DosimeterConversion, TheChannelsRegisterSettings) {
  const uint8_t kRadfet1[4] = {0x81, 0x02, 0x01, 0x28};  // AIN0/AVSS, PGA off; ext ref; 10 µA; IDAC1 AIN0, IDAC2 AIN1
  const uint8_t kRadfet2[4] = {0x91, 0x02, 0x01, 0x28};  // AIN1/AVSS
  const uint8_t kTemp[4] = {0x00, 0x01, 0x00, 0x00};     // TS, IDACs off
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(DosimeterTask::setup_for(0).reg[i], kRadfet1[i]) << i;
    EXPECT_EQ(DosimeterTask::setup_for(1).reg[i], kRadfet2[i]) << i;
    EXPECT_EQ(DosimeterTask::setup_for(2).reg[i], kTemp[i]) << i;
  }
  EXPECT_EQ(DosimeterTask::setup_for(0).gain(), 1u);
  EXPECT_EQ(DosimeterTask::setup_for(0).vref(), reg::Vref::external);
  EXPECT_TRUE(DosimeterTask::setup_for(2).temperature_mode());
}

TEST(Dosimetry, ThePowerLawAndItsInverse) {
  const RadfetResponse lin{1.8, 5.0e-3, 1.0, -2.5e-3, 25.0};
  EXPECT_DOUBLE_EQ(swarmsat::tasks::threshold_shift_v(lin, 2.0), 0.010);  // 5 mV/Gy
  EXPECT_DOUBLE_EQ(swarmsat::tasks::dose_from_shift_gy(lin, 0.010), 2.0);
  EXPECT_DOUBLE_EQ(swarmsat::tasks::dose_from_shift_gy(lin, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(swarmsat::tasks::dose_from_shift_gy(lin, -0.001), 0.0);  // no negative dose
  EXPECT_DOUBLE_EQ(swarmsat::tasks::threshold_shift_v(lin, -1.0), 0.0);
  const RadfetResponse sub{1.8, 0.01, 0.8, 0.0, 25.0};
  EXPECT_NEAR(swarmsat::tasks::threshold_shift_v(sub, 2.0), 0.017411011265922482, 1e-15);
  EXPECT_NEAR(swarmsat::tasks::dose_from_shift_gy(sub, 0.017411011265922482), 2.0, 1e-12);
  EXPECT_NEAR(swarmsat::tasks::threshold_shift_v(sub, 0.1), 0.01 * 0.15848931924611134, 1e-15);
  for (double d : {1e-4, 0.003, 0.1, 1.0, 30.0})
    EXPECT_NEAR(swarmsat::tasks::dose_from_shift_gy(sub, swarmsat::tasks::threshold_shift_v(sub, d)), d,
                d * 1e-12);
}

TEST(Dosimetry, TemperatureCompensationAndGoldenDoses) {
  const RadfetResponse r{1.8, 5.0e-3, 1.0, -2.5e-3, 25.0};
  EXPECT_NEAR(swarmsat::tasks::compensated_shift_v(r, 1.805, 25.0), 0.005, 1e-15);
  EXPECT_NEAR(swarmsat::tasks::dose_gy(r, 1.805, 25.0), 1.0, 1e-12);
  // 5 °C warmer reads 12.5 mV lower: the same 1.805 V is 3.5 Gy.
  EXPECT_NEAR(swarmsat::tasks::compensated_shift_v(r, 1.805, 30.0), 0.0175, 1e-15);
  EXPECT_NEAR(swarmsat::tasks::dose_gy(r, 1.805, 30.0), 3.5, 1e-12);
  EXPECT_NEAR(swarmsat::tasks::dose_gy(r, 1.8125, 20.0), 0.0, 1e-12);  // cold, not dosed
  // PW-Sat2's reference conversion: dose [mGy] = ΔVth [mV] / 5 * 1000.
  EXPECT_NEAR(swarmsat::tasks::dose_gy(r, 1.8 + 0.001, 25.0) * 1000, 200.0, 1e-9);
}

// ======================================= the driver against the model

// An I2C bus whose only device is the dosimeter model, at the fake clock's
// time; it can fail transactions and corrupt register reads on request.
class ModelI2c final : public hal::I2cBus {
 public:
  ModelI2c(DosimeterModel& m, FakeClock& c) : model_(m), clock_(c) {}
  Status transfer(uint8_t addr, const uint8_t* w, size_t wlen, uint8_t* r, size_t rlen) override {
    ++transactions;
    if (addr != DosimeterModel::kAddress) return Status::nack;
    if (fail_count > 0) {
      --fail_count;
      return fail_status;
    }
    const Status s = model_.transfer(clock_.now_us(), w, wlen, r, rlen);
    if (s == Status::ok && flip_register_reads && wlen == 1 && (w[0] & 0xF0) == 0x20 && rlen == 1)
      r[0] ^= 0x04;
    return s;
  }
  uint32_t transactions = 0;
  int fail_count = 0;
  Status fail_status = Status::bus_error;
  bool flip_register_reads = false;

 private:
  DosimeterModel& model_;
  FakeClock& clock_;
};

struct Bench {
  FakeClock clock;
  DosimeterModel model{7};
  ModelI2c bus{model, clock};
  Ads122c04 adc{bus, DosimeterModel::kAddress};
};

TEST(Ads122c04Driver, ReadsBothSensorsAndTheTemperatureFromTheModel) {
  Bench b;
  b.clock.advance_to(5 * kS);
  ASSERT_EQ(b.adc.reset(), Status::ok);
  const double truth[2] = {b.model.radfet_volts(0, 5 * kS), b.model.radfet_volts(1, 5 * kS)};
  EXPECT_NEAR(truth[0], 1.8 - 2.5e-3 * (20 - 25), 1e-6);  // 20 °C: 12.5 mV up
  for (uint8_t ch = 0; ch < 3; ++ch) {
    const Ads122c04Setup s = DosimeterTask::setup_for(ch);
    ASSERT_EQ(b.adc.start(s, b.clock.now_us()), Status::ok);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(b.model.reg(i), s.reg[i]) << int(ch) << " reg " << i;
    EXPECT_TRUE(b.model.converting());
    EXPECT_TRUE(b.adc.converting());
    // The result is due one conversion (+2 % + 100 µs) after START.
    EXPECT_EQ(b.adc.ready_at_us() - b.clock.now_us(), 50013u + 1000u + 100u);
    const uint32_t before = b.bus.transactions;
    EXPECT_EQ(b.adc.collect(b.clock.now_us() + 10 * kMs).status(), Status::busy);
    EXPECT_EQ(b.bus.transactions, before);  // no bus traffic before it is due
    b.clock.advance_to(b.adc.ready_at_us());
    const Result<int32_t> code = b.adc.collect(b.clock.now_us());
    ASSERT_TRUE(code.ok()) << to_string(code.status());
    EXPECT_FALSE(b.adc.converting());
    if (ch < 2) {
      EXPECT_NEAR(ads122c04_volts(code.value(), 2.5, 1), truth[ch], 5e-6) << int(ch);
    } else {
      EXPECT_DOUBLE_EQ(ads122c04_temperature_c(code.value()), 20.0);
    }
    b.clock.advance(1 * kMs);
  }
  EXPECT_EQ(b.adc.stats().conversions, 3u);
  EXPECT_EQ(b.adc.stats().resets, 1u);
  EXPECT_EQ(b.adc.stats().nacks + b.adc.stats().bus_errors + b.adc.stats().timeouts, 0u);
  EXPECT_EQ(b.model.protocol_errors(), 0u);
  EXPECT_EQ(b.model.conversions(), 3u);
}

TEST(Ads122c04Driver, AMissingChipNacksAndIsCountedAtOnce) {
  Bench b;
  b.model.set_absent(true);
  EXPECT_EQ(b.adc.reset(), Status::nack);
  EXPECT_EQ(b.adc.start(DosimeterTask::setup_for(0), 0), Status::nack);
  EXPECT_FALSE(b.adc.converting());
  EXPECT_EQ(b.adc.collect(1 * kS).status(), Status::invalid_argument);  // nothing to collect
  EXPECT_EQ(b.adc.stats().nacks, 2u);
  EXPECT_EQ(b.clock.now_us(), 0u);  // and no time spent
}

TEST(Ads122c04Driver, ARegisterThatReadsBackWrongIsCaughtBeforeTheConversion) {
  Bench b;
  b.bus.flip_register_reads = true;
  EXPECT_EQ(b.adc.start(DosimeterTask::setup_for(0), 0), Status::io_error);
  EXPECT_EQ(b.adc.stats().verify_failures, 1u);
  EXPECT_FALSE(b.model.converting());  // no START was sent
  b.bus.flip_register_reads = false;
  EXPECT_EQ(b.adc.start(DosimeterTask::setup_for(0), 0), Status::ok);
}

TEST(Ads122c04Driver, AConversionThatNeverEndsTimesOutAtItsDeadline) {
  Bench b;
  b.model.set_stuck(true);
  ASSERT_EQ(b.adc.start(DosimeterTask::setup_for(1), 0), Status::ok);
  const uint64_t deadline = b.adc.deadline_us();
  EXPECT_EQ(deadline, 2u * 50013u + 1000u);
  int polls = 0;
  uint64_t t = b.adc.ready_at_us();
  Result<int32_t> r = Status::busy;
  for (; polls < 1000; ++polls, t += b.adc.retry_us()) {
    b.clock.advance_to(std::min(t, deadline));
    r = b.adc.collect(b.clock.now_us());
    if (r.status() != Status::busy) break;
  }
  EXPECT_EQ(r.status(), Status::timeout);
  EXPECT_LE(polls, 12);  // every 5 ms from 51 ms to 101 ms
  EXPECT_EQ(b.clock.now_us(), deadline);
  EXPECT_EQ(b.adc.stats().timeouts, 1u);
  EXPECT_FALSE(b.adc.converting());
}

TEST(Ads122c04Driver, BusErrorsAreReturnedAndCountedByKind) {
  Bench b;
  ASSERT_EQ(b.adc.start(DosimeterTask::setup_for(0), 0), Status::ok);
  b.clock.advance_to(b.adc.ready_at_us());
  b.bus.fail_count = 1;
  b.bus.fail_status = Status::bus_error;
  EXPECT_EQ(b.adc.collect(b.clock.now_us()).status(), Status::bus_error);
  EXPECT_FALSE(b.adc.converting());
  b.bus.fail_count = 1;
  b.bus.fail_status = Status::io_error;
  EXPECT_EQ(b.adc.reset(), Status::io_error);
  EXPECT_EQ(b.adc.stats().bus_errors, 1u);
  EXPECT_EQ(b.adc.stats().other_errors, 1u);
  EXPECT_EQ(b.adc.reset(), Status::ok);  // and the chip answers again
}

// ======================================================== the 'R' summary

TEST(DosimeterBeacon, RadiationSummaryGolden) {
  DosimeterReading r;
  r.sequence = 1;
  r.radfet_valid[0] = r.radfet_valid[1] = r.temperature_valid = true;
  r.radfet_v[0] = ads122c04_volts(0x5C28F6, 2.5, 1);  // 1.80000007 V
  r.radfet_v[1] = ads122c04_volts(0x5EB852, 2.5, 1);  // 1.85000002 V
  r.temperature_c = ads122c04_temperature_c(0x0C8000);  // 25 °C
  swarmsat::comms::Beacon b;
  b.summary = swarmsat::comms::Summary::of(swarmsat::tasks::radiation_summary_of(r));
  uint8_t pkt[swarmsat::comms::kBeaconSize];
  ASSERT_EQ(swarmsat::comms::encode_beacon(b, pkt), Status::ok);
  // Byte 31 'R'; 32..34 dosimeter 1 = (2.5 - V) / 1.49012e-7; 35..37 the
  // temperature channel; 38..40 dosimeter 2 (docs/formats/beacon.md).
  EXPECT_EQ(swarmsat::test::hex(pkt + 31, 10), "5247ae080d35a6428f51");
  const auto d = swarmsat::comms::decode_beacon(pkt, sizeof(pkt));
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d.value().summary.radiation.dosimeter1_v, 1.8, 1e-6);
  EXPECT_NEAR(d.value().summary.radiation.temperature_c, 25.0, 1e-4);
  EXPECT_NEAR(d.value().summary.radiation.dosimeter2_v, 1.85, 1e-6);

  // Invalid channels: 0 V and raw 0.
  r.radfet_valid[1] = false;
  r.temperature_valid = false;
  b.summary = swarmsat::comms::Summary::of(swarmsat::tasks::radiation_summary_of(r));
  ASSERT_EQ(swarmsat::comms::encode_beacon(b, pkt), Status::ok);
  EXPECT_EQ(swarmsat::test::hex(pkt + 31, 10), "5247ae08000000ffffd4");
}

// ======================================================= through the App

constexpr hal::EventMask kDio0Event = 1u << 3;

using swarmsat::test::ModelPower;

class RecordingSink final : public swarmsat::tasks::DosimeterSink {
 public:
  explicit RecordingSink(FakeClock& c) : clock_(c) {}
  void on_dosimeter_reading(const DosimeterReading& r) override {
    readings.push_back(r);
    at_us.push_back(clock_.now_us());
  }
  std::vector<DosimeterReading> readings;
  std::vector<uint64_t> at_us;

 private:
  FakeClock& clock_;
};

swarmsat::app::AppConfig sat_config() {
  swarmsat::app::AppConfig cfg;
  cfg.name = "sat-a";
  cfg.deploy_wait_s = 1;
  cfg.health_period_ms = 1000;
  cfg.heartbeat_period_s = 60;
  cfg.satellite_id = 0x3A;
  return cfg;
}

struct Sat {
  explicit Sat(swarmsat::app::AppConfig c = sat_config(), bool with_radio = true) : cfg(c) {
    const swarmsat::app::Board board{clock,  power, uart, nvm,  0, wdt, reset, battery, 3873,
                                     with_radio ? &uhf : nullptr, nullptr, 0, nullptr,
                                     swarmsat::app::kPyCubedSolarMaPerPinVMilli, &dosimeter};
    app = std::make_unique<swarmsat::app::App>(board, cfg);
    app->set_dosimeter_sink(&sink);
  }
  void run_until(uint64_t t_us) {
    for (int guard = 0; guard < 20000000 && clock.now_us() < t_us; ++guard)
      if (!app->step()) return;
  }
  std::vector<swarmsat::comms::Beacon> beacons() const {
    std::vector<swarmsat::comms::Beacon> v;
    for (const auto& f : radio.transmissions()) {
      if (f.payload.size() != swarmsat::comms::kBeaconSize) continue;
      auto b = swarmsat::comms::decode_beacon(f.payload.data(), f.payload.size());
      if (b.ok()) v.push_back(b.value());
    }
    return v;
  }
  const DosimeterTask& task() const { return *app->dosimeter(); }

  swarmsat::app::AppConfig cfg;
  FakeClock clock;
  swarmsat::sim::Sx1276Model radio;
  ModelPower power{clock, radio, kDio0Event};
  swarmsat::test::FakeUart uart;
  swarmsat::test::FakeStorage nvm;
  swarmsat::test::FakeWatchdog wdt{&clock};
  swarmsat::test::FakeResetInfo reset;
  swarmsat::test::FakeAdc battery{2000};
  swarmsat::test::ModelSpi spi{radio, clock};
  swarmsat::test::ModelPin nreset{swarmsat::test::ModelPin::Role::reset, radio, clock, kDio0Event};
  swarmsat::test::ModelPin dio0{swarmsat::test::ModelPin::Role::dio0, radio, clock, kDio0Event};
  swarmsat::app::UhfRadioPins uhf{spi, nreset, dio0};
  DosimeterModel model{11};
  ModelI2c bus{model, clock};
  swarmsat::app::I2cDevice dosimeter{bus, DosimeterModel::kAddress};
  RecordingSink sink{clock};
  std::unique_ptr<swarmsat::app::App> app;
};

size_t count_lines(const swarmsat::test::FakeUart& u, const std::string& prefix) {
  size_t n = 0;
  for (const std::string& l : u.lines()) n += l.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

TEST(DosimeterTask, AReadingEvery30sInAbout150msHandedToTheSink) {
  Sat s;
  ASSERT_NE(s.app->dosimeter(), nullptr);
  s.app->boot();
  s.run_until(91 * kS);
  ASSERT_EQ(s.sink.readings.size(), 4u);  // 0, 30, 60, 90 s
  for (size_t i = 0; i < 4; ++i) {
    const DosimeterReading& r = s.sink.readings[i];
    // On its grid; the 30 s slots come after the beacon, whose run takes the
    // radio's few milliseconds of bus time first.
    EXPECT_GE(r.t_us, i * 30 * kS);
    EXPECT_LE(r.t_us, i * 30 * kS + 10 * kMs);
    EXPECT_EQ(r.sequence, i + 1);
    EXPECT_TRUE(r.radfet_valid[0] && r.radfet_valid[1] && r.temperature_valid);
    // Three 20 SPS single shots, each collected when due.
    EXPECT_GE(s.sink.at_us[i] - r.t_us, 3 * 50013u);
    EXPECT_LE(s.sink.at_us[i] - r.t_us, 3 * 51113u + 1000);
    EXPECT_NEAR(r.radfet_v[0], s.model.radfet_volts(0, r.t_us), 5e-6);
    EXPECT_NEAR(r.radfet_v[1], s.model.radfet_volts(1, r.t_us), 5e-6);
    EXPECT_DOUBLE_EQ(r.temperature_c, 20.0);
    EXPECT_NEAR(r.dose_gy[0], s.model.dose_gy(r.t_us), 2e-3);  // 1 µV of noise is 0.2 mGy
  }
  EXPECT_EQ(s.model.conversions(), 12u);
  const auto& st = s.task().stats();
  EXPECT_EQ(st.readings, 4u);
  EXPECT_EQ(st.failed_readings, 0u);
  EXPECT_EQ(s.model.protocol_errors(), 0u);
  // The sensors are unbiased between readings: the last setting has the IDACs off.
  EXPECT_EQ(s.model.reg(2) & 7, 0);
  EXPECT_EQ(s.model.reg(3), 0);
  EXPECT_EQ(count_lines(s.uart, "DOSIMETER"), 0u);
  // In every mode, low power included.
  const auto id = s.app->task_id(swarmsat::app::kTaskDosimeter);
  ASSERT_EQ(s.app->request_mode(swarmsat::app::Mode::low_power, swarmsat::app::ModeReason::ground_command),
            Status::ok);
  EXPECT_EQ(s.app->scheduler().period_us(id), 30 * kS);
  EXPECT_TRUE(s.app->scheduler().enabled(id));
}

TEST(DosimeterTask, TheBeaconRotatesHealthCommandsAndRadiation) {
  Sat s;
  s.app->boot();
  s.run_until(30 * 7 * kS + 1 * kS);  // beacons at 30 .. 210 s
  const auto b = s.beacons();
  ASSERT_EQ(b.size(), 7u);
  const uint8_t expect[] = {'H', 'C', 'R', 'H', 'C', 'R', 'H'};
  for (size_t i = 0; i < b.size(); ++i) EXPECT_EQ(b[i].summary.selector, expect[i]) << i;
  // The 'R' of the beacon at 90 s carries the reading finished at 60.15 s
  // (the beacon runs before the dosimeter's own 90 s slot).
  const auto& rad = b[2].summary.radiation;
  const DosimeterReading& at60 = s.sink.readings[2];
  ASSERT_GE(at60.t_us, 60 * kS);
  ASSERT_LT(at60.t_us, 61 * kS);
  EXPECT_NEAR(rad.dosimeter1_v, at60.radfet_v[0], 1e-7);
  EXPECT_NEAR(rad.dosimeter2_v, at60.radfet_v[1], 1e-7);
  EXPECT_NEAR(rad.temperature_c, 20.0, 1e-4);
  EXPECT_EQ(b[2].err_radiation, 0u);
}

TEST(DosimeterTask, AMissingChipIsCountedReportedOnceAndStallsNothing) {
  Sat s;
  s.model.set_absent(true);
  s.app->boot();
  s.run_until(91 * kS);
  const auto& st = s.task().stats();
  EXPECT_EQ(st.readings, 4u);  // each attempt ends at once ...
  EXPECT_EQ(st.failed_readings, 4u);
  EXPECT_EQ(st.last_status, static_cast<uint32_t>(Status::nack));
  EXPECT_FALSE(s.task().has_valid_reading());
  // One RESET per attempt; the I2C guard backs off (docs/i2c-fault-isolation.md):
  // attempts at 0 and 60 s, the 30 and 90 s readings fail without bus traffic.
  EXPECT_EQ(s.task().adc().stats().nacks, 2u);
  EXPECT_EQ(st.skipped_readings, 2u);
  EXPECT_EQ(st.i2c.nacks, 2u);
  EXPECT_EQ(st.i2c.state, static_cast<uint8_t>(swarmsat::drivers::I2cGuardState::backing_off));
  ASSERT_EQ(s.sink.readings.size(), 4u);
  EXPECT_FALSE(s.sink.readings[0].any_valid());
  EXPECT_EQ(s.sink.at_us[1], s.sink.readings[1].t_us);  // ... in the run that started it
  const auto lines = s.uart.lines_starting("DOSIMETER");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "DOSIMETER node=sat-a event=fail status=nack channel=0 t_ms=0");
  // The beacon goes on without 'R', the failures in its radiation nibble.
  const auto b = s.beacons();
  ASSERT_EQ(b.size(), 3u);  // 30, 60, 90 s
  EXPECT_EQ(b[2].summary.selector, 'H');
  EXPECT_EQ(b[2].err_radiation, 3u);  // 0, 30, 60 s (the 90 s attempt runs after the beacon)
  EXPECT_EQ(s.uart.lines_starting("HB").size(), 2u);  // 0, 60 s: on time

  // The chip comes back: at the end of the back-off (the 120 s reading is
  // still skipped), reset, read, recovered, 'R' in the rotation.
  s.model.set_absent(false);
  s.run_until(121 * kS);
  EXPECT_FALSE(s.task().has_valid_reading());
  s.run_until(151 * kS);
  EXPECT_TRUE(s.task().has_valid_reading());
  EXPECT_EQ(s.task().stats().skipped_readings, 3u);
  const auto again = s.uart.lines_starting("DOSIMETER");
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[1].rfind("DOSIMETER node=sat-a event=recovered t_ms=1501", 0), 0u) << again[1];
  s.run_until(241 * kS);
  bool radiation = false;
  for (const auto& x : s.beacons()) radiation = radiation || x.summary.selector == 'R';
  EXPECT_TRUE(radiation);
}

TEST(DosimeterTask, AStuckConversionTimesOutBoundedAndTheChipIsResetNextTime) {
  Sat s;
  s.model.set_stuck(true);
  s.app->boot();
  s.run_until(61 * kS);
  const auto& st = s.task().stats();
  EXPECT_EQ(st.failed_readings, 3u);  // 0, 30, 60 s
  EXPECT_EQ(st.last_status, static_cast<uint32_t>(Status::timeout));
  EXPECT_EQ(s.task().adc().stats().timeouts, 3u);
  EXPECT_EQ(s.task().adc().stats().resets, 3u);  // a failure makes the next reading reset first
  // Each attempt gave up at its deadline, ~101 ms after it started.
  for (size_t i = 0; i < s.sink.at_us.size(); ++i)
    EXPECT_EQ(s.sink.at_us[i] - s.sink.readings[i].t_us, 2u * 50013u + 1000u) << i;
  // A bounded number of runs per attempt: start, due, ten retries.
  const auto id = s.app->task_id(swarmsat::app::kTaskDosimeter);
  EXPECT_LE(s.app->scheduler().stats(id).runs, 3u * 13u);
  EXPECT_EQ(s.app->scheduler().total_overruns(), 0u);
  s.model.set_stuck(false);
  s.run_until(91 * kS);
  EXPECT_TRUE(s.task().has_valid_reading());
}

TEST(DosimeterTask, TheDoseFollowsTheModelsTruthThroughTemperatureSwings) {
  Sat s(sat_config(), /*with_radio=*/false);
  // 4 Gy/day and an orbit's ±5 °C: after six hours about 1 Gy, 5 mV of
  // shift under ±12.5 mV of temperature.
  s.model.set_environment([](uint64_t) { return 4.0 / 86400.0; },
                          [](uint64_t t) { return 20.0 + 5.0 * std::sin(t * 1e-6 * 2 * 3.14159265358979323846 / 5700.0); });
  s.app->boot();
  s.run_until(6 * 3600 * kS + 1 * kS);
  ASSERT_FALSE(s.sink.readings.empty());
  const DosimeterReading& last = s.sink.readings.back();
  const double truth = s.model.dose_gy(last.t_us);
  EXPECT_NEAR(truth, 1.0, 0.01);
  // The temperature's 0.03125 °C steps are 78 µV of compensation: 16 mGy.
  EXPECT_NEAR(last.dose_gy[0], truth, 0.02);
  EXPECT_NEAR(last.dose_gy[1], truth, 0.02);
  EXPECT_EQ(s.task().stats().failed_readings, 0u);
  EXPECT_EQ(s.sink.readings.size(), 6u * 120u + 1u);
}

}  // namespace
