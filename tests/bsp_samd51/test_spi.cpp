// SercomSpiBus / SercomSpiDevice against a RAM SERCOM played by SpiSim.
#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::DelaySim;
using test::PortSim;
using test::RegBlock;
namespace spi = regs::spi;

constexpr uint32_t k48MHz = 48000000;

// Plays a single-buffered SPI master inside the driver's waits:
//  - no DRE: the previous byte is consumed; raise DRE and TXC (TXC only
//    matters to the final wait);
//  - DRE up: the driver has written DATA and waits for RXC; take the byte,
//    put the answer in DATA, raise RXC, drop DRE and TXC.
class SpiSim {
 public:
  SpiSim(regs::Sercom& regs, PortSim& port, PinId cs) : regs_(regs.spi), port_(port), cs_(cs) {}
  PollHook hook() { return PollHook{&SpiSim::call, this}; }

  std::vector<uint8_t> mosi;
  std::deque<uint8_t> miso;
  std::vector<bool> cs_low;  // chip select at each byte
  bool dre_never = false;
  bool rxc_never = false;
  bool txc_never = false;
  uint64_t polls = 0;

 private:
  static void call(void* ctx) { static_cast<SpiSim*>(ctx)->step(); }
  void step() {
    ++polls;
    port_.step();
    if ((regs_.INTFLAG & spi::kIntDre) == 0) {
      uint8_t flags = 0;
      if (!dre_never) flags |= spi::kIntDre;
      if (!txc_never) flags |= spi::kIntTxc;
      regs_.INTFLAG = flags;
      return;
    }
    if (rxc_never) return;
    mosi.push_back(static_cast<uint8_t>(regs_.DATA));
    cs_low.push_back(port_.driven_low(cs_));
    uint8_t answer = 0xFF;
    if (!miso.empty()) {
      answer = miso.front();
      miso.pop_front();
    }
    regs_.DATA = answer;
    regs_.INTFLAG = spi::kIntRxc;
  }

  regs::SercomSpi& regs_;
  PortSim& port_;
  PinId cs_;
};

struct Rig {
  Rig() : sim(sercom.get(), port, pycubed::kRadio1Cs), delay(&port),
          bus(sercom.get(), port.port(), pycubed::kSpiPins, k48MHz, sim.hook()),
          cs(port.port(), pycubed::kRadio1Cs, delay.hook()) {}
  RegBlock<regs::Sercom> sercom;
  PortSim port;
  SpiSim sim;
  DelaySim delay;
  SercomSpiBus bus;
  PortGpio cs;
};

TEST(SpiBaud, MatchesTheDatasheetFormulaAndNeverRunsFast) {
  uint8_t b = 0;
  ASSERT_TRUE(spi_baud_for(k48MHz, 1000000, b));
  EXPECT_EQ(b, 23);
  ASSERT_TRUE(spi_baud_for(k48MHz, 4000000, b));
  EXPECT_EQ(b, 5);
  ASSERT_TRUE(spi_baud_for(k48MHz, 8000000, b));
  EXPECT_EQ(b, 2);
  ASSERT_TRUE(spi_baud_for(k48MHz, 12000000, b));
  EXPECT_EQ(b, 1);
  ASSERT_TRUE(spi_baud_for(k48MHz, 24000000, b));
  EXPECT_EQ(b, 0);
  ASSERT_TRUE(spi_baud_for(k48MHz, 50000000, b));  // faster than f_ref/2: the maximum
  EXPECT_EQ(b, 0);
  ASSERT_TRUE(spi_baud_for(k48MHz, 10000000, b));  // SX1276 limit: 8 MHz, not 12
  EXPECT_EQ(b, 2);
  EXPECT_EQ(spi_sck_hz(k48MHz, b), 8000000u);
  ASSERT_TRUE(spi_baud_for(k48MHz, 400000, b));  // SD card identification
  EXPECT_EQ(b, 59);
  ASSERT_TRUE(spi_baud_for(120000000, 12000000, b));
  EXPECT_EQ(b, 4);
  EXPECT_FALSE(spi_baud_for(k48MHz, 90000, b));  // BAUD would be 266
  EXPECT_FALSE(spi_baud_for(k48MHz, 0, b));
}

TEST(SpiBus, InitWritesMasterModePadsAndBaud) {
  Rig r;
  ASSERT_EQ(r.bus.init(SpiConfig{SpiMode::mode0, 8000000}), hal::Status::ok);
  regs::SercomSpi& s = r.sercom.get().spi;
  // MODE 3 (master) in 4:2, DOPO 0, DIPO 2, mode 0, MSB first, enabled.
  EXPECT_EQ(s.CTRLA, (3u << 2) | (2u << 20) | regs::sercom::kCtrlaEnable);
  EXPECT_EQ(s.CTRLB, spi::kCtrlbRxen);
  EXPECT_EQ(s.BAUD, 2);
  EXPECT_EQ(r.bus.clock_hz(), 8000000u);
  const regs::PortGroup& a = r.port.port().GROUP[0];
  EXPECT_EQ(a.PMUX[6], 0x22);  // PA12, PA13: function C
  EXPECT_EQ(a.PMUX[7] & 0x0F, 0x02);
  EXPECT_EQ(a.PINCFG[14], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
}

TEST(SpiBus, ModesSetCpolAndCpha) {
  EXPECT_EQ(SercomSpiBus::ctrla_for(pycubed::kSpiPins, SpiMode::mode0) &
                (spi::kCtrlaCpol | spi::kCtrlaCpha), 0u);
  EXPECT_EQ(SercomSpiBus::ctrla_for(pycubed::kSpiPins, SpiMode::mode1) &
                (spi::kCtrlaCpol | spi::kCtrlaCpha), spi::kCtrlaCpha);
  EXPECT_EQ(SercomSpiBus::ctrla_for(pycubed::kSpiPins, SpiMode::mode2) &
                (spi::kCtrlaCpol | spi::kCtrlaCpha), spi::kCtrlaCpol);
  EXPECT_EQ(SercomSpiBus::ctrla_for(pycubed::kSpiPins, SpiMode::mode3) &
                (spi::kCtrlaCpol | spi::kCtrlaCpha), spi::kCtrlaCpol | spi::kCtrlaCpha);
  EXPECT_EQ(SercomSpiBus::ctrla_for(pycubed::kSpiPins, SpiMode::mode3) & spi::kCtrlaDordLsbFirst, 0u);
}

TEST(SpiDevice, FullDuplexTransferUnderChipSelect) {
  Rig r;
  ASSERT_EQ(r.bus.init(SpiConfig{}), hal::Status::ok);
  SercomSpiDevice radio(r.bus, r.cs, SpiConfig{SpiMode::mode0, 8000000}, r.delay.hook());
  ASSERT_EQ(radio.init(), hal::Status::ok);
  r.port.step();
  EXPECT_FALSE(r.port.driven_low(pycubed::kRadio1Cs));

  r.sim.miso = {0x00, 0x12};
  const uint8_t tx[2] = {0x42, 0x00};  // SX1276 read RegVersion
  uint8_t rx[2] = {0xAA, 0xAA};
  ASSERT_EQ(radio.transfer(tx, rx, 2), hal::Status::ok);
  EXPECT_EQ(r.sim.mosi, (std::vector<uint8_t>{0x42, 0x00}));
  EXPECT_EQ(rx[1], 0x12);
  EXPECT_EQ(r.sim.cs_low, (std::vector<bool>{true, true}));
  r.port.step();
  EXPECT_FALSE(r.port.driven_low(pycubed::kRadio1Cs));  // released after TXC

  // Null tx clocks zeros; null rx discards.
  r.sim.mosi.clear();
  ASSERT_EQ(radio.transfer(nullptr, nullptr, 3), hal::Status::ok);
  EXPECT_EQ(r.sim.mosi, (std::vector<uint8_t>{0, 0, 0}));
  ASSERT_EQ(radio.transfer(nullptr, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.sim.mosi.size(), 3u);  // a 0-byte transfer clocks nothing
}

TEST(SpiDevice, EachDeviceGetsItsOwnModeAndClock) {
  Rig r;
  ASSERT_EQ(r.bus.init(SpiConfig{}), hal::Status::ok);
  PortGpio sd_cs(r.port.port(), pycubed::kSdCs, r.delay.hook());
  SercomSpiDevice radio(r.bus, r.cs, SpiConfig{SpiMode::mode0, 8000000}, r.delay.hook());
  SercomSpiDevice sd(r.bus, sd_cs, SpiConfig{SpiMode::mode3, 400000}, r.delay.hook());
  ASSERT_EQ(radio.init(), hal::Status::ok);
  ASSERT_EQ(sd.init(), hal::Status::ok);
  regs::SercomSpi& s = r.sercom.get().spi;
  uint8_t byte = 0;

  ASSERT_EQ(sd.transfer(&byte, &byte, 1), hal::Status::ok);
  EXPECT_EQ(s.BAUD, 59);
  EXPECT_EQ(s.CTRLA & (spi::kCtrlaCpol | spi::kCtrlaCpha), spi::kCtrlaCpol | spi::kCtrlaCpha);
  EXPECT_NE(s.CTRLA & regs::sercom::kCtrlaEnable, 0u);
  ASSERT_EQ(radio.transfer(&byte, &byte, 1), hal::Status::ok);
  EXPECT_EQ(s.BAUD, 2);
  EXPECT_EQ(s.CTRLA & (spi::kCtrlaCpol | spi::kCtrlaCpha), 0u);
}

TEST(SpiDevice, MissingFlagsAreTimeoutsWithinTheirBoundAndReleaseChipSelect) {
  struct Case {
    bool dre, rxc, txc;
  };
  for (const Case c : {Case{true, false, false}, Case{false, true, false}, Case{false, false, true}}) {
    Rig r;
    ASSERT_EQ(r.bus.init(SpiConfig{}), hal::Status::ok);
    SercomSpiDevice radio(r.bus, r.cs, SpiConfig{SpiMode::mode0, 100000}, r.delay.hook());
    ASSERT_EQ(radio.init(), hal::Status::ok);
    r.sim.dre_never = c.dre;
    r.sim.rxc_never = c.rxc;
    r.sim.txc_never = c.txc;
    uint8_t buf[4] = {};
    EXPECT_EQ(radio.transfer(buf, buf, 4), hal::Status::timeout);
    // 100 kHz: a byte is 80 us; one wait is bounded by 4 byte times + 10 us.
    EXPECT_LE(r.sim.polls, 2 * polls_for_us(4 * 80 + 10));
    EXPECT_EQ(r.bus.timeouts(), 1u);
    r.port.step();
    EXPECT_FALSE(r.port.driven_low(pycubed::kRadio1Cs));
  }
}

TEST(SpiDevice, PollRepeatsUntilTheStatusMatches) {
  Rig r;
  ASSERT_EQ(r.bus.init(SpiConfig{}), hal::Status::ok);
  SercomSpiDevice flash(r.bus, r.cs, SpiConfig{SpiMode::mode0, 8000000}, r.delay.hook());
  ASSERT_EQ(flash.init(), hal::Status::ok);
  // Read status (0x05): WIP (bit 0) set twice, then clear.
  r.sim.miso = {0xFF, 0x03, 0xFF, 0x01, 0xFF, 0x00};
  const uint8_t tx[2] = {0x05, 0x00};
  uint8_t rx[2] = {};
  ASSERT_EQ(flash.poll(tx, rx, 2, 1, 0x01, 0x00, 100, 10000), hal::Status::ok);
  EXPECT_EQ(rx[1], 0x00);
  EXPECT_EQ(r.sim.mosi.size(), 6u);
  EXPECT_EQ(r.delay.total_us(), 200u);
}

TEST(SpiDevice, PollGivesUpWithinItsTimeout) {
  Rig r;
  ASSERT_EQ(r.bus.init(SpiConfig{}), hal::Status::ok);
  SercomSpiDevice flash(r.bus, r.cs, SpiConfig{SpiMode::mode0, 1000000}, r.delay.hook());
  ASSERT_EQ(flash.init(), hal::Status::ok);
  const uint8_t tx[2] = {0x05, 0x00};
  uint8_t rx[2] = {};
  // The sim answers 0xFF forever: WIP never clears.
  EXPECT_EQ(flash.poll(tx, rx, 2, 1, 0x01, 0x00, 50, 1000), hal::Status::timeout);
  // Each turn: 16 us of clocking at 1 MHz plus a 50 us pause.
  const uint64_t turns = r.sim.mosi.size() / 2;
  EXPECT_LE(turns * 16 + r.delay.total_us(), 1000u + 16u);
  EXPECT_GE(turns, 10u);

  EXPECT_EQ(flash.poll(tx, rx, 2, 2, 0x01, 0x00, 50, 1000), hal::Status::invalid_argument);
  EXPECT_EQ(flash.poll(tx, nullptr, 2, 1, 0x01, 0x00, 50, 1000), hal::Status::invalid_argument);
  // interval 0 still makes progress and ends.
  EXPECT_EQ(flash.poll(tx, rx, 2, 1, 0x01, 0x00, 0, 100), hal::Status::timeout);
}

TEST(SpiBus, StuckSyncAtInitIsATimeoutAndTheBusStaysUnusable) {
  Rig r;
  r.sercom.get().spi.SYNCBUSY = regs::sercom::kSyncbusySwrst;
  EXPECT_EQ(r.bus.init(SpiConfig{}), hal::Status::timeout);
  EXPECT_LE(r.sim.polls, kIoSyncPolls);
  SercomSpiDevice radio(r.bus, r.cs, SpiConfig{}, r.delay.hook());
  uint8_t b = 0;
  EXPECT_EQ(radio.transfer(&b, &b, 1), hal::Status::io_error);  // pins were never muxed

  r.sercom.get().spi.SYNCBUSY = regs::sercom::kSyncbusyEnable;
  r.sim.polls = 0;
  EXPECT_EQ(r.bus.init(SpiConfig{}), hal::Status::timeout);
  EXPECT_LE(r.sim.polls, kIoSyncPolls);
}

}  // namespace
}  // namespace swarmsat::bsp
