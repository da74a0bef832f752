// SamdAdc / SamdAdcChannel against a RAM ADC played by AdcSim, and the
// battery numbers through PyCubed's divider.
#include <gtest/gtest.h>

#include <deque>

#include "bsp_samd51/drivers/adc_channel.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "firmware/app/board.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::PortSim;
using test::RegBlock;
namespace adc = regs::adc;

constexpr uint32_t k48MHz = 48000000;

// Plays the ADC inside the driver's waits: a START is seen in the SWTRIG
// sync wait (SYNCBUSY.SWTRIG is kept set until then); the result follows at
// the RESRDY wait.
class AdcSim {
 public:
  explicit AdcSim(regs::Adc& regs) : r_(regs) { r_.SYNCBUSY = adc::kSyncbusySwtrig; }
  PollHook hook() { return PollHook{&AdcSim::call, this}; }

  std::deque<uint16_t> results;
  bool never_ready = false;
  int starts = 0;
  uint16_t inputctrl_at_start = 0;
  uint64_t polls = 0;

 private:
  static void call(void* ctx) { static_cast<AdcSim*>(ctx)->step(); }
  void step() {
    ++polls;
    if ((r_.SWTRIG & adc::kSwtrigStart) != 0) {
      r_.SWTRIG = 0;
      r_.SYNCBUSY = 0;
      r_.INTFLAG = 0;
      inputctrl_at_start = r_.INPUTCTRL;
      ++starts;
      pending_ = true;
      return;
    }
    if (!pending_ || never_ready) return;
    uint16_t code = 0;
    if (!results.empty()) {
      code = results.front();
      results.pop_front();
    }
    r_.RESULT = code;
    r_.INTFLAG = adc::kIntResrdy;
    r_.SYNCBUSY = adc::kSyncbusySwtrig;
    pending_ = false;
  }
  regs::Adc& r_;
  bool pending_ = false;
};

struct Rig {
  Rig() : sim(regs.get()), converter(regs.get(), k48MHz, AdcConfig{}, sim.hook()),
          battery(converter, pycubed::kBatteryAin) {}
  RegBlock<regs::Adc> regs;
  AdcSim sim;
  SamdAdc converter;
  SamdAdcChannel battery;
};

TEST(AdcMath, PrescalerKeepsTheAdcClockUnderItsCeiling) {
  EXPECT_EQ(adc_prescaler_for(k48MHz, 3000000), 3);     // /16 = 3 MHz
  EXPECT_EQ(adc_prescaler_for(120000000, 3000000), 5);  // /64 = 1.875 MHz
  EXPECT_EQ(adc_prescaler_for(1000000, 3000000), 0);    // /2
  EXPECT_EQ(adc_prescaler_for(k48MHz, 1000), adc::kCtrlaPrescalerMax);
}

TEST(AdcMath, CodesToMillivolts) {
  EXPECT_EQ(adc_code_to_mv(0, 3300), 0u);
  EXPECT_EQ(adc_code_to_mv(2048, 3300), 1650u);
  EXPECT_EQ(adc_code_to_mv(4095, 3300), 3299u);
  EXPECT_EQ(adc_code_to_mv(1346, 3300), 1084u);
}

TEST(AdcMath, CalibrationFromTheSoftwareCalibrationRow) {
  // ADC0: BIASCOMP 5 in bits 4:2, BIASREFBUF 3 in 7:5, BIASR2R 6 in 10:8.
  const uint32_t adc0 = (5u << 2) | (3u << 5) | (6u << 8);
  EXPECT_EQ(adc_calib_from_sw0(adc0, 0), 5u | (6u << 4) | (3u << 8));
  EXPECT_EQ(adc_calib_from_sw0(adc0, 1), 0u);
  // ADC1: the same fields 14 bits higher.
  EXPECT_EQ(adc_calib_from_sw0(adc0 << 14, 1), 5u | (6u << 4) | (3u << 8));
  EXPECT_EQ(adc_calib_from_sw0(0xFFFFFFFF, 0), 0x777u);
}

TEST(Adc, InitWritesCalibReferenceResolutionAveragingAndSampling) {
  Rig rig;
  ASSERT_EQ(rig.converter.init(0x0365), hal::Status::ok);
  const regs::Adc& r = rig.regs.get();
  EXPECT_EQ(r.CALIB, 0x0365);
  EXPECT_EQ(r.CTRLA, (3u << 8) | adc::kCtrlaEnable);  // GCLK / 16 = 3 MHz
  EXPECT_EQ(r.REFCTRL, adc::kRefselIntvcc1);         // VDDANA
  EXPECT_EQ(r.CTRLB, adc::kResolution16Bit << 3);     // required for averaging
  EXPECT_EQ(r.AVGCTRL, 0x44);                         // 16 samples, shifted back by 4
  EXPECT_EQ(r.SAMPCTRL, 63);
  // 16 x (64 + 12) + 4 cycles at 3 MHz = 407 us; the wait allows twice that.
  EXPECT_EQ(rig.converter.conversion_polls(), polls_for_us(2 * 407 + 20));
}

TEST(Adc, OneSampleWithoutAveragingUses12BitMode) {
  RegBlock<regs::Adc> regs;
  AdcConfig config;
  config.average_log2 = 0;
  SamdAdc single(regs.get(), k48MHz, config);
  ASSERT_EQ(single.init(0), hal::Status::ok);
  EXPECT_EQ(regs.get().CTRLB, adc::kResolution12Bit << 3);
  EXPECT_EQ(regs.get().AVGCTRL, 0);
}

TEST(Adc, BatteryThroughTheDivider) {
  Rig rig;
  ASSERT_EQ(rig.converter.init(0), hal::Status::ok);
  PortSim port;
  ASSERT_EQ(rig.battery.init(port.port(), pycubed::kBattery), hal::Status::ok);
  EXPECT_EQ(port.port().GROUP[0].PMUX[3] & 0x0F, 0x1);                // PA06: function B
  EXPECT_EQ(port.port().GROUP[0].PINCFG[6], regs::port::kPincfgPmuxen);  // digital input off

  // 4.20 V battery: 1084.5 mV at the pin, code 1346 of 4096 at 3.3 V.
  rig.sim.results = {4095, 1346};  // the first conversion after a mux change is thrown away
  uint32_t mv = 0;
  ASSERT_EQ(rig.battery.read_mv(mv), hal::Status::ok);
  EXPECT_EQ(mv, 1084u);
  EXPECT_EQ(rig.sim.starts, 2);
  EXPECT_EQ(rig.sim.inputctrl_at_start, 6u | (adc::kMuxnegGnd << 8));  // AIN6 against GND
  const uint32_t battery_mv = mv * pycubed::kBatteryDividerMilli / 1000;
  EXPECT_NEAR(static_cast<double>(battery_mv), 4200.0, 6.0);

  // 3.70 V: 955.4 mV, code 1186; now a single conversion.
  rig.sim.results = {1186};
  ASSERT_EQ(rig.battery.read_mv(mv), hal::Status::ok);
  EXPECT_EQ(rig.sim.starts, 3);
  const uint32_t low_battery_mv = mv * pycubed::kBatteryDividerMilli / 1000;
  EXPECT_NEAR(static_cast<double>(low_battery_mv), 3700.0, 6.0);
}

// The solar / charger channel as the flight board composes it (board.cpp):
// L1PROG on PA07 = AIN7 of the battery's converter, scaled by the App with
// app::kPyCubedSolarMaPerPinVMilli.
TEST(Adc, SolarChargeCurrentOnAin7BesideTheBattery) {
  EXPECT_EQ(pycubed::kSolarAdc.base, pycubed::kBatteryAdc.base);
  EXPECT_EQ(pycubed::kChargeCurrent, pa(7));
  EXPECT_EQ(pycubed::kChargeCurrentAin, 7);

  Rig rig;
  SamdAdcChannel solar(rig.converter, pycubed::kChargeCurrentAin);
  ASSERT_EQ(rig.converter.init(0), hal::Status::ok);
  PortSim port;
  ASSERT_EQ(rig.battery.init(port.port(), pycubed::kBattery), hal::Status::ok);
  ASSERT_EQ(solar.init(port.port(), pycubed::kChargeCurrent), hal::Status::ok);
  EXPECT_EQ(port.port().GROUP[0].PMUX[3], 0x11);                         // PA06, PA07: function B
  EXPECT_EQ(port.port().GROUP[0].PINCFG[7], regs::port::kPincfgPmuxen);  // digital input off

  // 500 mA of charge current: 3.0567 V at L1PROG, code 3794 of 4096 at 3.3 V.
  rig.sim.results = {0, 3794};  // first after the mux change is thrown away
  uint32_t mv = 0;
  ASSERT_EQ(solar.read_mv(mv), hal::Status::ok);
  EXPECT_EQ(rig.sim.inputctrl_at_start, 7u | (adc::kMuxnegGnd << 8));  // AIN7 against GND
  EXPECT_EQ(rig.sim.starts, 2);
  const uint32_t ma = mv * app::kPyCubedSolarMaPerPinVMilli / 1000000;
  EXPECT_NEAR(static_cast<double>(ma), 500.0, 1.0);

  // Back to the battery: AIN6 again, with its own thrown-away conversion.
  rig.sim.results = {4095, 1346};
  ASSERT_EQ(rig.battery.read_mv(mv), hal::Status::ok);
  EXPECT_EQ(rig.sim.inputctrl_at_start, 6u | (adc::kMuxnegGnd << 8));
  EXPECT_EQ(mv, 1084u);
  EXPECT_EQ(rig.sim.starts, 4);
}

TEST(Adc, ConversionThatNeverEndsIsATimeoutWithinItsBound) {
  Rig rig;
  ASSERT_EQ(rig.converter.init(0), hal::Status::ok);
  rig.sim.never_ready = true;
  rig.sim.polls = 0;
  uint32_t mv = 0;
  EXPECT_EQ(rig.battery.read_mv(mv), hal::Status::timeout);
  EXPECT_LE(rig.sim.polls, rig.converter.conversion_polls() + 2);
  EXPECT_EQ(rig.converter.timeouts(), 1u);

  Rig stuck;
  stuck.regs.get().SYNCBUSY = adc::kSyncbusyRefctrl;
  EXPECT_EQ(stuck.converter.init(0), hal::Status::timeout);
  EXPECT_LE(stuck.sim.polls, kIoSyncPolls);
}

TEST(Adc, RefusesBadUse) {
  Rig rig;
  uint16_t code = 0;
  EXPECT_EQ(rig.converter.convert(6, code), hal::Status::io_error);  // before init
  ASSERT_EQ(rig.converter.init(0), hal::Status::ok);
  EXPECT_EQ(rig.converter.convert(0x20, code), hal::Status::invalid_argument);
  PortSim port;
  EXPECT_EQ(rig.battery.init(port.port(), PinId{2, 6}), hal::Status::invalid_argument);
  RegBlock<regs::Adc> regs;
  SamdAdc unclocked(regs.get(), 0, AdcConfig{});
  EXPECT_EQ(unclocked.init(0), hal::Status::invalid_argument);
}

}  // namespace
}  // namespace swarmsat::bsp
