// The App's flight log (firmware/app/flight_log): typed records from the
// tasks into the log store on the SPI NOR model, read back and decoded, and
// kept through a power cut in the middle of an append.
#include <gtest/gtest.h>

#include "firmware/app/flight_log.hpp"
#include "support/spi_nor_bench.hpp"

namespace {

using swarmsat::app::FlightLog;
using swarmsat::app::Mode;
using swarmsat::app::Telemetry;
namespace fl = swarmsat::flight_log;
using swarmsat::sim::SpiNorModel;
using swarmsat::sim::SpiNorModelConfig;
using swarmsat::test::FakeClock;
using swarmsat::test::NorModelSpi;

SpiNorModelConfig small() {
  SpiNorModelConfig c;
  c.size = 64 * 1024;
  return c;
}

std::vector<fl::LogRecord> all(fl::LogStore& s) {
  std::vector<fl::LogRecord> v;
  fl::LogCursor c;
  fl::LogRecord r;
  for (int guard = 0; guard < 10000; ++guard) {
    const auto got = s.next(c, r);
    if (!got.ok() && got.status() != hal::Status::busy) break;
    if (got.ok() && !got.value()) break;
    if (got.ok()) v.push_back(r);
  }
  return v;
}

swarmsat::tasks::DosimeterReading reading(uint64_t t_us) {
  swarmsat::tasks::DosimeterReading r;
  r.t_us = t_us;
  r.radfet_valid[0] = true;
  r.radfet_v[0] = 1.2345;
  r.dose_gy[0] = 0.0125;
  r.radfet_valid[1] = false;
  r.temperature_valid = true;
  r.temperature_c = 21.5;
  return r;
}

}  // namespace

TEST(FlightLog, TasksRecordsReadBackDecoded) {
  SpiNorModel model(small());
  FakeClock clock;
  NorModelSpi spi(model, clock);
  FlightLog log(spi);
  ASSERT_EQ(log.start(hal::ResetCause::power_on), hal::Status::ok);
  Telemetry tlm;
  tlm.battery_mv = 7412;
  tlm.solar_ma = 123;
  log.log_power(60'000'000, tlm, Mode::low_power, true);
  log.on_dosimeter_reading(reading(90'000'000));
  log.log_event(95'000'000, 7, 1, 2, "low power: battery");
  EXPECT_EQ(log.counters().records, 4u);
  EXPECT_EQ(log.counters().failures, 0u);

  const auto recs = all(log.store());
  ASSERT_EQ(recs.size(), 4u);
  fl::PowerSample p;
  ASSERT_TRUE(fl::decode_power_sample(recs[0].payload, recs[0].header.length, p));
  EXPECT_EQ(p.battery_mv, 7412);
  EXPECT_EQ(p.solar_ma, 123);
  EXPECT_EQ(p.mode, static_cast<uint8_t>(Mode::low_power));
  EXPECT_EQ(p.flags & fl::kPowerCharging, fl::kPowerCharging);
  EXPECT_EQ(recs[0].header.timestamp_ms, 60'000u);
  fl::DosimeterSample d0, d1;
  ASSERT_TRUE(fl::decode_dosimeter_sample(recs[1].payload, recs[1].header.length, d0));
  ASSERT_TRUE(fl::decode_dosimeter_sample(recs[2].payload, recs[2].header.length, d1));
  EXPECT_EQ(d0.channel, 0);
  EXPECT_EQ(d0.raw_mv, 1235);
  EXPECT_EQ(d0.dose_ugy, 12500u);
  EXPECT_EQ(d0.sensor_temp_cc, 2150);
  EXPECT_EQ(d1.channel, 1);
  EXPECT_EQ(d1.flags & fl::kDoseAdcError, fl::kDoseAdcError);
  fl::EventRecord e;
  ASSERT_TRUE(fl::decode_event(recs[3].payload, recs[3].header.length, e));
  EXPECT_EQ(std::string(e.text, e.text_len), "low power: battery");
}

TEST(FlightLog, APowerCutMidAppendLosesNothingCommitted) {
  SpiNorModel model(small());
  FakeClock clock;
  NorModelSpi spi(model, clock);
  Telemetry tlm;
  {
    FlightLog log(spi);
    ASSERT_EQ(log.start(hal::ResetCause::power_on), hal::Status::ok);
    for (int i = 0; i < 20; ++i) {
      tlm.battery_mv = 7000 + i;
      log.log_power(uint64_t(i) * 10'000'000, tlm, Mode::nominal, false);
    }
    ASSERT_EQ(log.counters().records, 20u);
    model.arm_power_cut(7);  // the next program stops after 7 bytes
    tlm.battery_mv = 9999;
    log.log_power(300'000'000, tlm, Mode::nominal, false);
    EXPECT_EQ(log.counters().failures, 1u);
  }
  model.power_on(clock.now_us());
  FlightLog after(spi);  // a new boot: fresh RAM over the same flash
  ASSERT_EQ(after.start(hal::ResetCause::power_on), hal::Status::ok);
  const auto recs = all(after.store());
  ASSERT_EQ(recs.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    fl::PowerSample p;
    ASSERT_TRUE(fl::decode_power_sample(recs[i].payload, recs[i].header.length, p));
    EXPECT_EQ(p.battery_mv, 7000 + i);
  }
  tlm.battery_mv = 7777;
  after.log_power(400'000'000, tlm, Mode::nominal, false);
  EXPECT_EQ(all(after.store()).size(), 21u);
}

TEST(FlightLog, NoFlashMeansNoLogAndNoStall) {
  SpiNorModel model(small());
  FakeClock clock;
  NorModelSpi spi(model, clock);
  spi.fail = true;
  FlightLog log(spi);
  EXPECT_NE(log.start(hal::ResetCause::power_on), hal::Status::ok);
  EXPECT_FALSE(log.ready());
  log.log_power(1, Telemetry{}, Mode::nominal, false);
  EXPECT_EQ(log.counters().records, 0u);
}
