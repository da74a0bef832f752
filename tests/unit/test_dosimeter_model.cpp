// port_host/sim/devices/dosimeter_model: the radiation environment along an
// orbit, the dose accumulation and the sensors' response, and the ADS122C04
// at the register level (commands, registers, DRDY timing, codes, the
// temperature sensor, the multiplexer's monitors, continuous mode, seeded
// noise, faults), from raw I2C bytes as a driver would send them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "port_host/sim/devices/dosimeter_model.hpp"

namespace {

using hal::Status;
using swarmsat::sim::DosimeterModel;
using swarmsat::sim::DosimeterModelParams;

constexpr uint64_t kS = 1'000'000;
constexpr double kDay = 86400.0;
constexpr double kPi = 3.14159265358979323846;

// ----------------------------------------------------------- environment

TEST(RadiationEnvironment, GeomagneticLatitudeOfTheTiltedDipole) {
  EXPECT_NEAR(swarmsat::sim::geomagnetic_latitude_deg(80.7, -72.7), 90.0, 1e-9);
  EXPECT_NEAR(swarmsat::sim::geomagnetic_latitude_deg(-80.7, 107.3), -90.0, 1e-9);
  // The dipole is tilted toward the Americas: the geographic equator there
  // is ~9° geomagnetic south... and north over Asia.
  EXPECT_NEAR(swarmsat::sim::geomagnetic_latitude_deg(0, -72.7), 9.3, 1e-9);
  EXPECT_NEAR(swarmsat::sim::geomagnetic_latitude_deg(0, 107.3), -9.3, 1e-9);
}

TEST(RadiationEnvironment, TheAnomalyThePolarHornsAndTheQuietEquator) {
  using swarmsat::sim::dose_rate_gy_per_s;
  using swarmsat::sim::dose_rate_terms;
  const auto saa = dose_rate_terms(-30, -45, 525);
  EXPECT_NEAR(saa.saa, 1.0e-6, 1e-15);  // the peak
  const double pacific = dose_rate_gy_per_s(0, -160, 525);
  EXPECT_LT(pacific, 5e-9);                                  // ~0.1-0.3 mGy/day
  EXPECT_GT(dose_rate_gy_per_s(-30, -45, 525), 100 * pacific);
  // Falling off the bump: 1 sigma in latitude, 1 sigma in longitude.
  EXPECT_NEAR(dose_rate_terms(-20, -45, 525).saa, 1e-6 * std::exp(-0.5), 1e-12);
  EXPECT_NEAR(dose_rate_terms(-30, -20, 525).saa, 1e-6 * std::exp(-0.5), 1e-12);
  // The anomaly wraps in longitude correctly (135°E is its antipode's side).
  EXPECT_LT(dose_rate_terms(-30, 135, 525).saa, 1e-15);
  // Horns: on the dipole's meridian geomagnetic latitude is geographic + 9.3°,
  // so 52.7°N 72.7°W (Labrador, far from the anomaly) is 62° geomagnetic.
  const double m62_lat = 62.0 - 9.3;
  EXPECT_NEAR(swarmsat::sim::geomagnetic_latitude_deg(m62_lat, -72.7), 62.0, 1e-9);
  EXPECT_NEAR(dose_rate_terms(m62_lat, -72.7, 525).horns, 0.07e-6, 1e-12);
  EXPECT_GT(dose_rate_gy_per_s(m62_lat, -72.7, 525), 10 * pacific);
  // Background rises toward the poles (cut-off rigidity).
  EXPECT_NEAR(dose_rate_terms(-9.3 + 9.3, -72.7, 525).background,  // geomagnetic 9.3
              0.1e-3 / kDay * (1 + 3 * std::pow(std::sin(9.3 * kPi / 180), 2)), 1e-18);
  EXPECT_NEAR(dose_rate_terms(80.7, -72.7, 525).background, 0.4e-3 / kDay, 1e-18);
  // The trapped terms grow with altitude: e-fold per 100 km.
  EXPECT_NEAR(dose_rate_terms(-30, -45, 625).saa, 1e-6 * std::exp(1.0), 1e-12);
  EXPECT_NEAR(dose_rate_terms(-30, -45, 425).saa, 1e-6 * std::exp(-1.0), 1e-12);
  EXPECT_DOUBLE_EQ(dose_rate_terms(-30, -45, 50).saa, dose_rate_terms(-30, -45, 200).saa);
}

TEST(RadiationEnvironment, ADayInA525kmSunSynchronousOrbitIsAFewMilligray) {
  // A circular 97.5° orbit under a rotating Earth, sampled every 10 s.
  const double mu = 398600.4418, re = 6378.137, alt = 525, we = 7.2921159e-5;
  const double r = re + alt, n = std::sqrt(mu / (r * r * r)), inc = 97.5 * kPi / 180;
  double sum = 0, saa = 0;
  int count = 0;
  for (int t = 0; t < 86400; t += 10, ++count) {
    const double u = n * t;
    const double x = std::cos(u), y = std::sin(u) * std::cos(inc), z = std::sin(u) * std::sin(inc);
    const double lat = std::asin(z) * 180 / kPi;
    double lon = (std::atan2(y, x) - we * t) * 180 / kPi;
    lon = std::remainder(lon, 360.0);
    const auto terms = swarmsat::sim::dose_rate_terms(lat, lon, alt);
    sum += terms.total();
    saa += terms.saa;
  }
  const double mgy_per_day = sum / count * kDay * 1e3;
  EXPECT_GT(mgy_per_day, 2.0);
  EXPECT_LT(mgy_per_day, 5.0);
  EXPECT_GT(saa / sum, 0.4);  // most of it in the anomaly
}

// ------------------------------------------------------- dose and sensors

TEST(DosimeterModelTruth, DoseIntegratesTheRateWhateverTheReadingPattern) {
  auto rate = [](uint64_t t) { return 1e-6 * (1 + std::sin(t * 1e-6 / 600.0)); };
  DosimeterModel often(1), once(1);
  often.set_environment(rate, nullptr);
  once.set_environment(rate, nullptr);
  for (uint64_t t = 0; t < 7200 * kS; t += 700000) (void)often.dose_gy(t);
  EXPECT_DOUBLE_EQ(often.dose_gy(7200 * kS + 3 * kS), once.dose_gy(7200 * kS + 3 * kS));
  // Midpoint rule on 10 s steps: within 1e-6 of the exact integral.
  const double exact = 1e-6 * (7203 + 600 * (1 - std::cos(7203 / 600.0)));
  EXPECT_NEAR(once.dose_gy(7203 * kS), exact, exact * 1e-6);
  // Negative rates count as zero; the default is 3 mGy/day.
  DosimeterModel neg(1);
  neg.set_environment([](uint64_t) { return -1.0; }, nullptr);
  EXPECT_DOUBLE_EQ(neg.dose_gy(1000 * kS), 0.0);
  DosimeterModel def(1);
  EXPECT_NEAR(def.dose_gy(86400 * kS), 3e-3, 1e-12);
  DosimeterModelParams p;
  p.initial_dose_gy = 0.5;
  DosimeterModel flown(1, p);
  EXPECT_NEAR(flown.dose_gy(86400 * kS), 0.503, 1e-12);
}

TEST(DosimeterModelTruth, TheSensorsFollowTheAssumedResponse) {
  DosimeterModelParams p;
  p.radfet[1].b = 0.8;
  p.radfet[1].a_v = 0.01;
  DosimeterModel m(1, p);
  m.set_environment([](uint64_t) { return 2.0 / 86400.0; }, [](uint64_t) { return 30.0; });
  const uint64_t day = 86400 * kS;
  EXPECT_NEAR(m.dose_gy(day), 2.0, 1e-9);
  EXPECT_NEAR(m.radfet_volts(0, day), 1.8 + 5e-3 * 2.0 - 2.5e-3 * 5, 1e-9);
  EXPECT_NEAR(m.radfet_volts(1, day), 1.85 + 0.01 * std::pow(2.0, 0.8) - 2.5e-3 * 5, 1e-9);
  EXPECT_DOUBLE_EQ(m.temperature_c(day), 30.0);
}

// ------------------------------------------------------ the chip, raw bytes

struct Chip {
  explicit Chip(uint64_t seed = 3, DosimeterModelParams p = DosimeterModelParams{}) : m(seed, p) {}
  Status write(uint64_t t, std::vector<uint8_t> w) { return m.transfer(t, w.data(), w.size(), nullptr, 0); }
  uint8_t rreg(uint64_t t, uint8_t r) {
    const uint8_t c = static_cast<uint8_t>(0x20 | r << 2);
    uint8_t v = 0xEE;
    EXPECT_EQ(m.transfer(t, &c, 1, &v, 1), Status::ok);
    return v;
  }
  int32_t rdata(uint64_t t) {
    const uint8_t c = 0x10;
    uint8_t d[3] = {};
    EXPECT_EQ(m.transfer(t, &c, 1, d, 3), Status::ok);
    const uint32_t u = uint32_t{d[0]} << 16 | uint32_t{d[1]} << 8 | d[2];
    return (u & 0x800000u) ? static_cast<int32_t>(u) - 0x1000000 : static_cast<int32_t>(u);
  }
  // Configure (four WREGs in one frame) and START.
  void convert(uint64_t t, uint8_t r0, uint8_t r1, uint8_t r2, uint8_t r3) {
    EXPECT_EQ(write(t, {0x40, r0, 0x44, r1, 0x48, r2, 0x4C, r3, 0x08}), Status::ok);
  }
  DosimeterModel m;
};

TEST(DosimeterModelChip, RegistersWregRregResetAndTheReadOnlyBits) {
  Chip c;
  for (uint8_t r = 0; r < 4; ++r) EXPECT_EQ(c.rreg(0, r), 0) << int(r);
  ASSERT_EQ(c.write(0, {0x40, 0x81, 0x44, 0x02, 0x48, 0xFF, 0x4C, 0xFF}), Status::ok);
  EXPECT_EQ(c.rreg(0, 0), 0x81);
  EXPECT_EQ(c.rreg(0, 1), 0x02);
  EXPECT_EQ(c.rreg(0, 2), 0x7F);  // DRDY is not writable (and no result yet)
  EXPECT_EQ(c.rreg(0, 3), 0xFC);  // the two reserved bits read 0
  ASSERT_EQ(c.write(0, {0x06}), Status::ok);  // RESET
  for (uint8_t r = 0; r < 4; ++r) EXPECT_EQ(c.rreg(0, r), 0) << int(r);
  EXPECT_EQ(c.m.protocol_errors(), 0u);
  // Not commands, and a read with none before it, are counted.
  ASSERT_EQ(c.write(0, {0x00, 0x30}), Status::ok);
  uint8_t v = 0;
  ASSERT_EQ(c.m.transfer(0, nullptr, 0, &v, 1), Status::ok);
  ASSERT_EQ(c.write(0, {0x40}), Status::ok);  // a WREG without its data byte
  EXPECT_EQ(c.m.protocol_errors(), 4u);
}

TEST(DosimeterModelChip, DrdyAfterTheSingleShotTimeAndRdataClearsIt) {
  Chip c;
  c.convert(1 * kS, 0x81, 0x02, 0x01, 0x28);  // RADFET 1, 10 µA, external 2.5 V
  EXPECT_TRUE(c.m.converting());
  EXPECT_NEAR(c.m.conversion_time_us(), 50012.695, 1e-3);  // 51213 / 1.024 MHz
  EXPECT_EQ(c.rreg(1 * kS + 50012, 2) & 0x80, 0);
  EXPECT_EQ(c.rreg(1 * kS + 50013, 2) & 0x80, 0x80);
  EXPECT_FALSE(c.m.converting());
  const double v = c.m.radfet_volts(0, 1 * kS + 50013);  // at 20 °C: 1.8125 V
  EXPECT_NEAR(v, 1.8125, 1e-6);
  const int32_t code = c.rdata(1 * kS + 60000);
  EXPECT_NEAR(code, v / 2.5 * 8388608.0, 20);  // 1 µV rms is 3.4 codes
  EXPECT_EQ(c.rreg(1 * kS + 60000, 2) & 0x80, 0);  // read: cleared
  EXPECT_EQ(c.rdata(1 * kS + 70000), code);        // the result stays readable
  EXPECT_EQ(c.m.conversions(), 1u);
}

TEST(DosimeterModelChip, WregRestartsAConversionInProgress) {
  Chip c;
  c.convert(0, 0x81, 0x02, 0x01, 0x28);
  ASSERT_EQ(c.write(30000, {0x48, 0x01}), Status::ok);  // 30 ms in
  EXPECT_EQ(c.rreg(60000, 2) & 0x80, 0);                 // would have been done at 50 ms
  EXPECT_EQ(c.rreg(30000 + 50013, 2) & 0x80, 0x80);
}

TEST(DosimeterModelChip, BiasCurrentMuxAndMonitors) {
  DosimeterModelParams p;
  p.noise_v_rms = 0;
  Chip c(3, p);
  auto read = [&](uint64_t t, uint8_t r0, uint8_t r1, uint8_t r2, uint8_t r3) {
    c.convert(t, r0, r1, r2, r3);
    return c.rdata(t + 60000);
  };
  const double v10 = 1.8125;  // RADFET 1 at 10 µA and 20 °C
  EXPECT_EQ(read(0, 0x81, 0x02, 0x01, 0x28), std::lround(v10 / 2.5 * 8388608.0));
  // Unbiased (IDACs off): the sensor reads 0 V.
  EXPECT_EQ(read(1 * kS, 0x81, 0x02, 0x00, 0x00), 0);
  // 50 µA: sqrt(5) times the 0.3 V overdrive.
  EXPECT_EQ(read(2 * kS, 0x81, 0x02, 0x02, 0x20),
            std::lround((v10 - 0.3 + 0.3 * std::sqrt(5.0)) / 2.5 * 8388608.0));
  // Differential AIN0 - AIN1 with both biased: -50 mV.
  EXPECT_EQ(read(3 * kS, 0x01, 0x02, 0x01, 0x28), std::lround(-0.05 / 2.5 * 8388608.0));
  // The reference monitor ((REFP - REFN) / 4 against the external 2.5 V) and AVDD / 4.
  EXPECT_EQ(read(4 * kS, 0xC1, 0x02, 0x00, 0x00), 2097152);
  EXPECT_EQ(read(5 * kS, 0xD1, 0x02, 0x00, 0x00), std::lround(3.3 / 4 / 2.5 * 8388608.0));
  // The internal 2.048 V reference clips 1.8125 V * 2 (gain 2) at full scale.
  EXPECT_EQ(read(6 * kS, 0x83, 0x00, 0x01, 0x28), 8388607);
  // The IDAC's compliance caps an open input at AVDD - 0.4 V.
  DosimeterModelParams open = p;
  open.radfet[0].v0_v = 5.0;
  Chip o(3, open);
  o.convert(0, 0x81, 0x04, 0x01, 0x20);  // against AVDD as reference
  EXPECT_EQ(o.rdata(60000), std::lround(2.9 / 3.3 * 8388608.0));
}

TEST(DosimeterModelChip, TheTemperatureSensorInFourteenBits) {
  Chip c;
  c.m.set_environment(nullptr, [](uint64_t) { return 25.0; });
  c.convert(0, 0x00, 0x01, 0x00, 0x00);
  EXPECT_EQ(c.rdata(60000), 0x0C8000);  // 0x0320 << 10
  c.m.set_environment(nullptr, [](uint64_t) { return -25.0; });
  c.convert(1 * kS, 0x81, 0x01, 0x00, 0x00);  // register 0 is ignored in sensor mode
  EXPECT_EQ(c.rdata(1 * kS + 60000), static_cast<int32_t>(0xF38000) - 0x1000000);
  c.m.set_environment(nullptr, [](uint64_t) { return 20.01; });
  c.convert(2 * kS, 0x00, 0x01, 0x00, 0x00);
  EXPECT_EQ(c.rdata(2 * kS + 60000), 640 * 1024);  // rounded to 0.03125 °C steps
}

TEST(DosimeterModelChip, ContinuousModeAndPowerDown) {
  Chip c;
  c.convert(0, 0x81, 0x0A, 0x01, 0x28);  // CM = 1
  EXPECT_EQ(c.rreg(50013, 2) & 0x80, 0x80);
  (void)c.rdata(50013);
  EXPECT_EQ(c.rreg(60000, 2) & 0x80, 0);
  EXPECT_EQ(c.rreg(2 * 50013, 2) & 0x80, 0x80);  // the next one
  EXPECT_TRUE(c.m.converting());
  ASSERT_EQ(c.write(120000, {0x02}), Status::ok);  // POWERDOWN
  EXPECT_FALSE(c.m.converting());
}

TEST(DosimeterModelChip, NoiseIsSeededAndReproducible) {
  auto codes = [](uint64_t seed) {
    Chip c(seed);
    std::vector<int32_t> v;
    for (int i = 0; i < 20; ++i) {
      c.convert(i * kS, 0x81, 0x02, 0x01, 0x28);
      v.push_back(c.rdata(i * kS + 60000));
    }
    return v;
  };
  EXPECT_EQ(codes(5), codes(5));
  EXPECT_NE(codes(5), codes(6));
  const auto v = codes(9);
  double mean = 0, var = 0;
  for (int32_t x : v) mean += x;
  mean /= v.size();
  for (int32_t x : v) var += (x - mean) * (x - mean);
  const double rms_v = std::sqrt(var / (v.size() - 1)) * 2.5 / 8388608.0;
  EXPECT_GT(rms_v, 0.3e-6);
  EXPECT_LT(rms_v, 3e-6);
}

TEST(DosimeterModelChip, AbsentNacksStuckNeverFinishes) {
  Chip c;
  c.m.set_absent(true);
  const uint8_t cmd = 0x06;
  EXPECT_EQ(c.m.transfer(0, &cmd, 1, nullptr, 0), Status::nack);
  c.m.set_absent(false);
  c.m.set_stuck(true);
  c.convert(0, 0x81, 0x02, 0x01, 0x28);
  EXPECT_EQ(c.rreg(10 * kS, 2) & 0x80, 0);
  c.m.set_stuck(false);
  EXPECT_EQ(c.rreg(10 * kS, 2) & 0x80, 0x80);  // un-stuck, the late result appears
}

}  // namespace
