// The PyCubed v05 board map: instances, pads, EXTINT lines, and that no pin
// is given two jobs.
#include <gtest/gtest.h>

#include <vector>

#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/regs/mclk.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

namespace pc = pycubed;

TEST(PyCubedPins, BusesSitOnTheirSercoms) {
  EXPECT_EQ(pc::kSpiSercom.base, 0x41012000u);  // SERCOM2
  EXPECT_EQ(pc::kSpiSercom.gclk_core, 23);
  EXPECT_EQ(pc::kSpiSercom.irq_first, 54);
  EXPECT_EQ(pc::kI2cSercom.base, 0x43000000u);  // SERCOM4
  EXPECT_EQ(pc::kI2cSercom.gclk_core, 34);
  EXPECT_EQ(pc::kI2cSercom.irq_first, 62);
  EXPECT_EQ(pc::kGpsSercom.base, 0x43000400u);  // SERCOM5
  EXPECT_EQ(pc::kGpsSercom.gclk_core, 35);
  EXPECT_EQ(pc::kGpsSercom.irq_first, 66);
  EXPECT_EQ(pc::kGpsSercom.apb, regs::ApbBus::d);
  EXPECT_EQ(pc::kGpsSercom.apb_bit, 1);
  EXPECT_EQ(pc::kBatteryAdc.base, 0x43001C00u);  // ADC0
  EXPECT_EQ(pc::kBatteryAdc.gclk_channel, 40);
}

TEST(PyCubedPins, PadsMatchThePinout) {
  // SPI: PA12 PAD0 (MOSI, DOPO 0), PA13 PAD1 (SCK), PA14 PAD2 (MISO, DIPO 2).
  EXPECT_EQ(pc::kSpiPins.mosi, pa(12));
  EXPECT_EQ(pc::kSpiPins.sck, pa(13));
  EXPECT_EQ(pc::kSpiPins.miso, pa(14));
  EXPECT_EQ(pc::kSpiPins.dopo, 0);
  EXPECT_EQ(pc::kSpiPins.dipo, 2);
  EXPECT_EQ(pc::kSpiPins.function, PortFunction::c);
  // I2C: SDA PAD0, SCL PAD1.
  EXPECT_EQ(pc::kI2cPins.sda, pb(12));
  EXPECT_EQ(pc::kI2cPins.scl, pb(13));
  // GPS: TX PB02 PAD0 (TXPO 0), RX PB03 PAD1 (RXPO 1), function D.
  EXPECT_EQ(pc::kGpsPins.tx, pb(2));
  EXPECT_EQ(pc::kGpsPins.rx, pb(3));
  EXPECT_EQ(pc::kGpsPins.txpo, 0);
  EXPECT_EQ(pc::kGpsPins.rxpo, 1);
  EXPECT_EQ(pc::kGpsPins.function, PortFunction::d);
}

TEST(PyCubedPins, MuxValuesForTheBoardsPins) {
  test::PortSim sim;
  ASSERT_TRUE(port_set_function(sim.port(), pc::kSpiPins.mosi, PortFunction::c, false));
  ASSERT_TRUE(port_set_function(sim.port(), pc::kSpiPins.sck, PortFunction::c, false));
  ASSERT_TRUE(port_set_function(sim.port(), pc::kGpsPins.tx, PortFunction::d, false));
  ASSERT_TRUE(port_set_function(sim.port(), pc::kSpiPins.miso, PortFunction::c, true));
  ASSERT_TRUE(port_set_function(sim.port(), pc::kGpsPins.rx, PortFunction::d, true));
  ASSERT_TRUE(port_set_function(sim.port(), pc::kI2cPins.sda, PortFunction::c, true));
  ASSERT_TRUE(port_set_function(sim.port(), pc::kI2cPins.scl, PortFunction::c, true));
  const regs::PortGroup& a = sim.port().GROUP[0];
  const regs::PortGroup& b = sim.port().GROUP[1];
  EXPECT_EQ(a.PMUX[6], 0x22);         // PA12 C | PA13 C
  EXPECT_EQ(a.PMUX[7], 0x02);         // PA14 C
  EXPECT_EQ(b.PMUX[1], 0x33);         // PB02 D | PB03 D
  EXPECT_EQ(b.PMUX[6], 0x22);         // PB12 C | PB13 C
  EXPECT_EQ(a.PINCFG[13], 0x01);      // PMUXEN
  EXPECT_EQ(a.PINCFG[14], 0x03);      // PMUXEN | INEN
  EXPECT_EQ(b.PINCFG[3], 0x03);
}

TEST(PyCubedPins, InterruptLinesAreThePinsExtint) {
  // On these PB pins EXTINT n is the pin number (PB04-PB07).
  EXPECT_EQ(pc::kRadio1Dio0Extint, pc::kRadio1Dio0.pin);
  EXPECT_EQ(pc::kRadio1Dio4Extint, pc::kRadio1Dio4.pin);
  EXPECT_EQ(pc::kRadio2Dio1Extint, pc::kRadio2Dio1.pin);
  EXPECT_EQ(pc::kRadio2BusyExtint, pc::kRadio2Busy.pin);
  // Two edge sources must not share an EIC line.
  EXPECT_NE(pc::kRadio1Dio0Extint, pc::kRadio2Dio1Extint);
}

TEST(PyCubedPins, NoPinHasTwoJobs) {
  const std::vector<PinId> pins = {
      pc::kSpiPins.mosi, pc::kSpiPins.sck,   pc::kSpiPins.miso, pc::kSdCs,        pc::kRadio1Cs,
      pc::kRadio1Reset,  pc::kRadio1Dio0,    pc::kRadio1Dio4,   pc::kRadio2Cs,    pc::kRadio2Reset,
      pc::kRadio2Dio1,   pc::kRadio2Busy,    pc::kEnableRf,     pc::kI2cPins.sda, pc::kI2cPins.scl,
      pc::kGpsPins.tx,   pc::kGpsPins.rx,    pc::kGpsEnable,    pc::kBattery,     pc::kChargeCurrent,
      pc::kSpareAnalog,  pc::kChargerStatus, pc::kBurnRelayA,   pc::kBurn1,       pc::kBurn2,
      pc::kWatchdogWdi,  pc::kNeoPixel,      pc::kVbusReset,    pc::kI2c2Pins.sda, pc::kI2c2Pins.scl,
      pc::kLogFlashPins.mosi, pc::kLogFlashPins.miso, pc::kLogFlashPins.sck, pc::kLogFlashPins.cs,
      pc::kLogFlashPins.wp, pc::kLogFlashPins.hold};
  for (size_t i = 0; i < pins.size(); ++i) {
    EXPECT_TRUE(pin_valid(pins[i])) << i;
    for (size_t j = i + 1; j < pins.size(); ++j) {
      EXPECT_FALSE(pins[i] == pins[j]) << "entries " << i << " and " << j;
    }
  }
}

TEST(PyCubedPins, LogFlashSitsOnTheQspiPinsOnMuxH) {
  EXPECT_EQ(pc::kLogFlashQspi.base, 0x42003400u);
  EXPECT_EQ(pc::kLogFlashQspi.irq, 134);
  EXPECT_EQ(pc::kLogFlashQspi.apbc_bit, 13);
  EXPECT_EQ(regs::mclk::kApbcQspi, 1u << 13);
  EXPECT_EQ(regs::mclk::kAhbQspi, 1u << 13);
  EXPECT_EQ(pc::kLogFlashPins.mosi, pa(8));   // DATA0
  EXPECT_EQ(pc::kLogFlashPins.miso, pa(9));   // DATA1
  EXPECT_EQ(pc::kLogFlashPins.wp, pa(10));    // DATA2
  EXPECT_EQ(pc::kLogFlashPins.hold, pa(11));  // DATA3
  EXPECT_EQ(pc::kLogFlashPins.sck, pb(10));
  EXPECT_EQ(pc::kLogFlashPins.cs, pb(11));
  EXPECT_EQ(pc::kLogFlashPins.function, PortFunction::h);
  EXPECT_EQ(static_cast<int>(PortFunction::h), 7);
  EXPECT_EQ(pc::kLogFlashJedecId, 0xEF4014u);
  EXPECT_EQ(pc::kLogFlashWiring.expected_id, pc::kLogFlashJedecId);
  EXPECT_EQ(pc::kLogFlashSpi.mode, SpiMode::mode0);
}

TEST(PyCubedPins, BatteryDividerAndAnalogInputs) {
  EXPECT_EQ(pc::kBatteryDividerMilli, 3873u);  // Board::battery_divider_milli
  EXPECT_EQ(pc::kBattery, pa(6));
  EXPECT_EQ(pc::kBatteryAin, 6);  // PAn = AINn for PA02, PA04-PA07 on ADC0
  EXPECT_EQ(pc::kChargeCurrentAin, pc::kChargeCurrent.pin);
  EXPECT_EQ(pc::kSpareAnalogAin, pc::kSpareAnalog.pin);
  EXPECT_EQ(pc::kWatchdogWdi, pa(23));
}

}  // namespace
}  // namespace swarmsat::bsp
