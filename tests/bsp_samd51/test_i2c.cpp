// SercomI2c against a RAM SERCOM played by I2cSim, with the bus lines on a
// simulated PORT for the recovery.
#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/sercom_i2c.hpp"
#include "hal/wire/board_map.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::DelaySim;
using test::PortSim;
using test::RegBlock;
using test::StuckSlave;
namespace i2cm = regs::i2cm;

constexpr uint32_t k48MHz = 48000000;
constexpr PinId kSda = pycubed::kI2cPins.sda;
constexpr PinId kScl = pycubed::kI2cPins.scl;

// Plays an I2C master inside the driver's waits. Every ADDR, DATA and
// CTRLB.CMD write is followed by a SYSOP sync wait, which is where the sim
// notices it (ADDR holds a sentinel, DATA a marker bit the driver never
// writes, CMD is a strobe); the bus flags follow at the next wait.
class I2cSim {
 public:
  static constexpr uint32_t kNoAddr = 0xFFFFFFFF;
  static constexpr uint32_t kUnwritten = 0x80000000;

  I2cSim(regs::Sercom& regs, PortSim& port) : r_(regs.i2cm), port_(port) {
    r_.ADDR = kNoAddr;
    r_.DATA = kUnwritten;
    r_.SYNCBUSY = i2cm::kSyncbusySysop;
  }
  PollHook hook() { return PollHook{&I2cSim::call, this}; }

  // Script.
  bool nack_address = false;
  int nack_data_at = -1;
  uint16_t error_on_address = 0;  // ARBLOST or BUSERR
  bool flags_never = false;
  bool sysop_never = false;
  std::deque<uint8_t> slave_bytes;
  // Log: "S D0" start with address byte, "W 01" data, "A" ack+read, "P" stop,
  // "P NACK" stop after a NACKed read byte.
  std::vector<std::string> ops;
  uint64_t polls = 0;

 private:
  enum class Pending { none, address, data, read };
  static void call(void* ctx) { static_cast<I2cSim*>(ctx)->step(); }

  void set_busstate(uint16_t s) {
    r_.STATUS = static_cast<uint16_t>((r_.STATUS & ~i2cm::kStatusBusstateMask) |
                                      (s << i2cm::kStatusBusstateShift));
  }
  void log(const char* op, uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%s %02X", op, static_cast<unsigned>(v));
    ops.emplace_back(buf);
  }
  void next_byte() {
    uint8_t b = 0xEE;
    if (!slave_bytes.empty()) {
      b = slave_bytes.front();
      slave_bytes.pop_front();
    }
    r_.DATA = kUnwritten | b;
    r_.INTFLAG = i2cm::kIntSb;
  }
  void written() {
    r_.INTFLAG = 0;
    r_.SYNCBUSY = 0;
  }

  void step() {
    ++polls;
    port_.step();
    if (sysop_never) {
      r_.SYNCBUSY = i2cm::kSyncbusySysop;
      return;
    }
    if ((r_.CTRLB & i2cm::kCtrlbCmdMask) != 0) {
      const uint32_t cmd = (r_.CTRLB & i2cm::kCtrlbCmdMask) >> i2cm::kCtrlbCmdShift;
      const bool nack = (r_.CTRLB & i2cm::kCtrlbAckactNack) != 0;
      r_.CTRLB = r_.CTRLB & ~i2cm::kCtrlbCmdMask;
      written();
      if (cmd == i2cm::kCmdStop) {
        ops.emplace_back(nack ? "P NACK" : "P");
        set_busstate(i2cm::kBusIdle);
        pending_ = Pending::none;
      } else {
        ops.emplace_back("A");
        pending_ = Pending::read;
      }
      return;
    }
    if (r_.ADDR != kNoAddr) {
      address_ = r_.ADDR & i2cm::kAddrMask;
      r_.ADDR = kNoAddr;
      r_.STATUS = r_.STATUS & ~(i2cm::kStatusArblost | i2cm::kStatusBuserr | i2cm::kStatusRxnack);
      written();
      log("S", address_);
      pending_ = Pending::address;
      data_index_ = 0;
      return;
    }
    if ((r_.DATA & kUnwritten) == 0) {
      log("W", r_.DATA & 0xFFu);
      r_.DATA = kUnwritten;
      written();
      pending_ = Pending::data;
      return;
    }
    if (pending_ == Pending::none) {
      // Nothing written but STATUS (BUSSTATE forced after enable or a
      // recovery): no bus flag is pending any more.
      r_.SYNCBUSY = 0;
      r_.INTFLAG = 0;
      return;
    }
    if (flags_never) return;
    switch (pending_) {
      case Pending::address:
        set_busstate(i2cm::kBusOwner);
        if (error_on_address != 0) {
          r_.STATUS = r_.STATUS | error_on_address;
          set_busstate(i2cm::kBusBusy);
          r_.INTFLAG = i2cm::kIntMb;
        } else if (nack_address) {
          r_.STATUS = r_.STATUS | i2cm::kStatusRxnack;
          r_.INTFLAG = i2cm::kIntMb;
        } else if ((address_ & 1u) != 0) {
          next_byte();
        } else {
          r_.INTFLAG = i2cm::kIntMb;
        }
        break;
      case Pending::data:
        if (data_index_++ == nack_data_at) r_.STATUS = r_.STATUS | i2cm::kStatusRxnack;
        r_.INTFLAG = i2cm::kIntMb;
        break;
      case Pending::read:
        next_byte();
        break;
      case Pending::none:
        break;
    }
    pending_ = Pending::none;
    r_.SYNCBUSY = i2cm::kSyncbusySysop;  // the next write will sync
  }

  regs::SercomI2cm& r_;
  PortSim& port_;
  Pending pending_ = Pending::none;
  uint32_t address_ = 0;
  int data_index_ = 0;
};

struct Rig {
  Rig() : sim(sercom.get(), port), delay(&port),
          bus(sercom.get(), port.port(), pycubed::kI2cPins, k48MHz, delay.hook(), sim.hook()) {
    port.set_input(kSda, true);  // pull-ups
    port.set_input(kScl, true);
    port.watch_stop(kSda, kScl);
  }
  RegBlock<regs::Sercom> sercom;
  PortSim port;
  I2cSim sim;
  DelaySim delay;
  SercomI2c bus;
};

using Ops = std::vector<std::string>;

TEST(I2cBaud, DatasheetFormulaWithRiseTime) {
  I2cBaud b{};
  ASSERT_TRUE(i2c_baud_for(k48MHz, I2cSpeed::standard_100k, 0, b));
  EXPECT_EQ(b.baud, 235);
  EXPECT_EQ(b.baudlow, 0);
  ASSERT_TRUE(i2c_baud_for(k48MHz, I2cSpeed::standard_100k, 100, b));
  EXPECT_EQ(b.baud, 233);  // (480 - 10 - 4.8) / 2, rounded up
  EXPECT_EQ(b.baudlow, 0);
  ASSERT_TRUE(i2c_baud_for(12000000, I2cSpeed::standard_100k, 0, b));
  EXPECT_EQ(b.baud, 55);

  // 400 kHz: symmetric would be 55 (t_low 1.25 us < 1.3 us): split instead.
  ASSERT_TRUE(i2c_baud_for(k48MHz, I2cSpeed::fast_400k, 0, b));
  EXPECT_EQ(b.baud, 52);
  EXPECT_EQ(b.baudlow, 58);
  ASSERT_TRUE(i2c_baud_for(k48MHz, I2cSpeed::fast_400k, 100, b));
  EXPECT_EQ(b.baud, 48);
  EXPECT_EQ(b.baudlow, 58);
  const double t_low = (b.baudlow + 5) / 48e6;
  const double t_high = (b.baud + 5) / 48e6;
  const double f_scl = 48e6 / (10 + b.baud + b.baudlow + 48e6 * 100e-9);
  EXPECT_GE(t_low, 1.3e-6);
  EXPECT_GE(t_high, 0.6e-6);
  EXPECT_LE(f_scl, 400e3);
  EXPECT_GT(f_scl, 390e3);

  EXPECT_FALSE(i2c_baud_for(120000000, I2cSpeed::standard_100k, 0, b));  // BAUD 595
  EXPECT_FALSE(i2c_baud_for(0, I2cSpeed::standard_100k, 0, b));
}

// The bus as the flight board composes it for the dosimeter (board.cpp):
// SERCOM4 on APB D, PB12 SDA / PB13 SCL on function C, 100 kHz from the
// 48 MHz generator, the ADS122C04 at 0x40 (an assumption, docs/dosimeter.md).
TEST(I2cBoardBus, DosimeterBusIsSercom4OnPb12Pb13At100kHz) {
  EXPECT_EQ(pycubed::kI2cSercom.base, 0x43000000u);
  EXPECT_EQ(pycubed::kI2cSercom.index, 4);
  EXPECT_EQ(pycubed::kI2cSercom.gclk_core, 34);
  EXPECT_EQ(pycubed::kI2cSercom.apb, regs::ApbBus::d);
  EXPECT_EQ(pycubed::kI2cSercom.apb_bit, 0);
  EXPECT_EQ(kSda, pb(12));
  EXPECT_EQ(kScl, pb(13));
  EXPECT_EQ(pycubed::kI2cPins.function, PortFunction::c);
  EXPECT_EQ(pycubed::kI2cSpeed, I2cSpeed::standard_100k);
  EXPECT_EQ(pycubed::kDosimeterI2cAddress, 0x40);
  EXPECT_EQ(pycubed::kDosimeterI2cAddress, hal::wire::board::kDosimeterI2cAddress);

  Rig r;
  ASSERT_EQ(r.bus.init(pycubed::kI2cSpeed, pycubed::kI2cRiseNs), hal::Status::ok);
  const regs::SercomI2cm& s = r.sercom.get().i2cm;
  EXPECT_EQ(s.CTRLA, (5u << 2) | (2u << 20) | regs::sercom::kCtrlaEnable);
  EXPECT_EQ(s.BAUD, 233u);  // 100 kHz at 48 MHz with 100 ns rise, symmetric
  const regs::PortGroup& b = r.port.port().GROUP[1];
  EXPECT_EQ(b.PMUX[6], 0x22);  // PB12 (even nibble), PB13 (odd nibble): function C
  EXPECT_EQ(b.PINCFG[12], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_EQ(b.PINCFG[13], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);

  // The dosimeter's address on the wire: a probe, then RREG of register 0
  // (ADS122C04: 0x20 | reg << 2) with a repeated start.
  ASSERT_EQ(r.bus.transfer(pycubed::kDosimeterI2cAddress, nullptr, 0, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.sim.ops, (Ops{"S 80", "P"}));
  r.sim.ops.clear();
  r.sim.slave_bytes = {0x00};
  const uint8_t rreg0 = 0x20;
  uint8_t config0 = 0xFF;
  ASSERT_EQ(r.bus.transfer(pycubed::kDosimeterI2cAddress, &rreg0, 1, &config0, 1), hal::Status::ok);
  EXPECT_EQ(r.sim.ops, (Ops{"S 80", "W 20", "S 81", "P NACK"}));
  EXPECT_EQ(config0, 0x00);
}

TEST(I2cBus, InitWritesMasterModeBaudPinsAndForcesIdle) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::fast_400k, 100), hal::Status::ok);
  const regs::SercomI2cm& s = r.sercom.get().i2cm;
  EXPECT_EQ(s.CTRLA, (5u << 2) | (2u << 20) | regs::sercom::kCtrlaEnable);  // MODE 5, SDAHOLD 450 ns
  EXPECT_EQ(s.CTRLB, 0u);                                                   // smart mode off
  EXPECT_EQ(s.BAUD, 48u | (58u << 8));
  EXPECT_EQ(i2cm::busstate(s.STATUS), i2cm::kBusIdle);
  const regs::PortGroup& b = r.port.port().GROUP[1];
  EXPECT_EQ(b.PMUX[6], 0x22);  // PB12, PB13: function C
  EXPECT_EQ(b.PINCFG[12], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_EQ(b.PINCFG[13], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
}

TEST(I2cBus, WriteThenReadWithRepeatedStart) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.slave_bytes = {0xD8, 0x01, 0x02};
  const uint8_t reg = 0x00;  // BMX160 CHIP_ID
  uint8_t out[3] = {};
  ASSERT_EQ(r.bus.transfer(0x68, &reg, 1, out, 3), hal::Status::ok);
  EXPECT_EQ(r.sim.ops, (Ops{"S D0", "W 00", "S D1", "A", "A", "P NACK"}));
  EXPECT_EQ(out[0], 0xD8);
  EXPECT_EQ(out[2], 0x02);
  EXPECT_EQ(i2cm::busstate(r.sercom.get().i2cm.STATUS), i2cm::kBusIdle);
  EXPECT_EQ(r.bus.recoveries(), 0u);
}

TEST(I2cBus, WriteOnlyReadOnlyAndProbe) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  const uint8_t cfg[2] = {0x7E, 0x11};
  ASSERT_EQ(r.bus.transfer(0x68, cfg, 2, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.sim.ops, (Ops{"S D0", "W 7E", "W 11", "P"}));

  r.sim.ops.clear();
  r.sim.slave_bytes = {0x5A};
  uint8_t one = 0;
  ASSERT_EQ(r.bus.transfer(0x4A, nullptr, 0, &one, 1), hal::Status::ok);
  EXPECT_EQ(r.sim.ops, (Ops{"S 95", "P NACK"}));
  EXPECT_EQ(one, 0x5A);

  r.sim.ops.clear();
  ASSERT_EQ(r.bus.transfer(0x6B, nullptr, 0, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.sim.ops, (Ops{"S D6", "P"}));
}

TEST(I2cBus, AddressNackIsNackWithStop) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.nack_address = true;
  const uint8_t reg = 0x00;
  uint8_t out = 0;
  EXPECT_EQ(r.bus.transfer(0x33, &reg, 1, &out, 1), hal::Status::nack);
  EXPECT_EQ(r.sim.ops, (Ops{"S 66", "P"}));
  EXPECT_EQ(r.bus.nacks(), 1u);
  EXPECT_EQ(r.bus.recoveries(), 0u);

  r.sim.ops.clear();
  EXPECT_EQ(r.bus.transfer(0x33, nullptr, 0, &out, 1), hal::Status::nack);  // read address
  EXPECT_EQ(r.sim.ops, (Ops{"S 67", "P"}));

  // The next transaction works normally (RXNACK cleared by the new START).
  r.sim.nack_address = false;
  r.sim.ops.clear();
  EXPECT_EQ(r.bus.transfer(0x33, &reg, 1, nullptr, 0), hal::Status::ok);
}

TEST(I2cBus, DataNackStopsTheWrite) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.nack_data_at = 1;
  const uint8_t data[3] = {0x10, 0x20, 0x30};
  EXPECT_EQ(r.bus.transfer(0x6B, data, 3, nullptr, 0), hal::Status::nack);
  EXPECT_EQ(r.sim.ops, (Ops{"S D6", "W 10", "W 20", "P"}));
}

void expect_recovered(Rig& r) {
  EXPECT_EQ(r.bus.recoveries(), 1u);
  EXPECT_GE(r.port.stops(), 1u);  // a STOP made by hand on the pins
  const regs::PortGroup& b = r.port.port().GROUP[1];
  EXPECT_EQ(b.PINCFG[12], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);  // back to the SERCOM
  EXPECT_EQ(b.PINCFG[13], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_NE(r.sercom.get().i2cm.CTRLA & regs::sercom::kCtrlaEnable, 0u);
  EXPECT_EQ(i2cm::busstate(r.sercom.get().i2cm.STATUS), i2cm::kBusIdle);
}

TEST(I2cBus, ArbitrationLossRecoversAndIsBusError) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.error_on_address = i2cm::kStatusArblost;
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::bus_error);
  expect_recovered(r);
  EXPECT_EQ(r.port.low_pulses(kScl), 1u);  // SDA was free: only the STOP's SCL low
  EXPECT_EQ(r.bus.bus_errors(), 1u);
  EXPECT_EQ(r.bus.recovery_failures(), 0u);

  r.sim.error_on_address = 0;  // the bus works again
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::ok);
}

TEST(I2cBus, BusErrorRecoversAndIsBusError) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.error_on_address = i2cm::kStatusBuserr;
  uint8_t out = 0;
  EXPECT_EQ(r.bus.transfer(0x68, nullptr, 0, &out, 1), hal::Status::bus_error);
  expect_recovered(r);
}

TEST(I2cBus, StuckSdaIsClockedFreeThenStopped) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.error_on_address = i2cm::kStatusArblost;
  r.port.stick(StuckSlave{kSda, kScl, 3});  // lets go after 3 SCL pulses
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::bus_error);
  expect_recovered(r);
  EXPECT_EQ(r.port.low_pulses(kScl), 3u + 1u);  // 3 to free SDA, 1 for the STOP
  EXPECT_EQ(r.bus.recovery_failures(), 0u);
  EXPECT_TRUE(r.port.level(kSda));
}

TEST(I2cBus, SdaThatNeverReleasesGetsNinePulsesAndFails) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.error_on_address = i2cm::kStatusArblost;
  r.port.stick(StuckSlave{kSda, kScl, -1});
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::bus_error);
  EXPECT_EQ(r.port.low_pulses(kScl), SercomI2c::kRecoveryPulses + 1);
  EXPECT_EQ(r.bus.recovery_failures(), 1u);
  // Pins still go back to the SERCOM, which is re-enabled.
  EXPECT_EQ(r.port.port().GROUP[1].PINCFG[12], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_NE(r.sercom.get().i2cm.CTRLA & regs::sercom::kCtrlaEnable, 0u);
  // The bit-banging is bounded in time too: 2 + 2*9 + 4 half periods.
  EXPECT_LE(r.delay.total_us(), (2 + 2 * SercomI2c::kRecoveryPulses + 4) * SercomI2c::kRecoveryHalfPeriodUs);
}

TEST(I2cBus, ASlaveHoldingSdaBeforeATransactionIsClockedFreeAndTheTransactionGoesOn) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  // A slave left mid-byte (the master was reset during a read) holds SDA:
  // the SERCOM sees the bus BUSY before anything is sent.
  r.sercom.get().i2cm.STATUS = i2cm::kBusBusy << i2cm::kStatusBusstateShift;
  r.port.stick(StuckSlave{kSda, kScl, 2});
  r.sim.ops.clear();
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x40, &reg, 1, nullptr, 0), hal::Status::ok);
  expect_recovered(r);
  EXPECT_EQ(r.bus.recovery_pulses(), 2u);
  EXPECT_EQ(r.port.low_pulses(kScl), 2u + 1u);       // two to free SDA, one for the STOP
  EXPECT_EQ(r.bus.bus_errors(), 1u);                 // counted, though the call succeeded
  EXPECT_EQ(r.sim.ops, (Ops{"S 80", "W 00", "P"}));  // then the transaction, unchanged
}

TEST(I2cBus, ASlaveHoldingSclEndsTheRecoveryAtOnceAndItFails) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.error_on_address = i2cm::kStatusBuserr;
  r.port.set_input(kScl, false);  // a slave holds the clock low for good
  r.port.stick(StuckSlave{kSda, kScl, 1});
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::bus_error);
  EXPECT_EQ(r.bus.scl_held(), 1u);
  EXPECT_EQ(r.bus.recovery_pulses(), 0u);  // nothing to pulse
  EXPECT_EQ(r.bus.recovery_failures(), 1u);
  // Bounded: the first half period, the stretch allowance, the STOP's four.
  EXPECT_LE(r.delay.total_us(), SercomI2c::kSclStretchUs + 5 * SercomI2c::kRecoveryHalfPeriodUs);
  // The pins still go back to the SERCOM, which is re-enabled.
  const regs::PortGroup& b = r.port.port().GROUP[1];
  EXPECT_EQ(b.PINCFG[12], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_EQ(b.PINCFG[13], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_NE(r.sercom.get().i2cm.CTRLA & regs::sercom::kCtrlaEnable, 0u);

  // The clock let go: the next fault is recovered.
  r.port.set_input(kScl, true);
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::bus_error);
  EXPECT_EQ(r.bus.recovery_failures(), 1u);
  EXPECT_EQ(r.bus.scl_held(), 1u);
}

TEST(I2cBus, TheRecoveryTouchesOnlyItsTwoPinsAndRestoresTheirMux) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  regs::PortGroup& b = r.port.port().GROUP[1];
  // Neighbours in group B: PB14 an output driven high, PB15 on a peripheral.
  b.DIR = b.DIR | (1u << 14);
  b.OUT = b.OUT | (1u << 14);
  b.PINCFG[14] = regs::port::kPincfgInen;
  b.PINCFG[15] = regs::port::kPincfgPmuxen;
  b.PMUX[7] = 0x30;
  r.sim.error_on_address = i2cm::kStatusArblost;
  r.port.stick(StuckSlave{kSda, kScl, 9});  // the worst a byte can need
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::bus_error);
  expect_recovered(r);
  EXPECT_EQ(r.bus.recovery_pulses(), SercomI2c::kRecoveryPulses);
  EXPECT_EQ(b.PMUX[6], 0x22);  // PB12/PB13 on function C again
  EXPECT_EQ(b.PMUX[7], 0x30);
  EXPECT_EQ(b.PINCFG[14], regs::port::kPincfgInen);
  EXPECT_EQ(b.PINCFG[15], regs::port::kPincfgPmuxen);
  EXPECT_NE(b.DIR & (1u << 14), 0u);
  EXPECT_NE(b.OUT & (1u << 14), 0u);
  EXPECT_EQ(b.DIR & ((1u << 12) | (1u << 13)), 0u);  // SDA and SCL released
}

TEST(I2cBus, FlagThatNeverComesIsATimeoutWithinItsBound) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.flags_never = true;
  r.sim.polls = 0;
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::timeout);
  EXPECT_LE(r.sim.polls, polls_for_us(SercomI2c::kByteTimeoutUs) + 10);
  EXPECT_EQ(r.bus.timeouts(), 1u);
  EXPECT_EQ(r.bus.recoveries(), 1u);
}

TEST(I2cBus, SyncThatNeverEndsIsATimeout) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  r.sim.sysop_never = true;
  r.sercom.get().i2cm.SYNCBUSY = i2cm::kSyncbusySysop;  // stuck from now on
  r.sim.polls = 0;
  const uint8_t reg = 0x00;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::timeout);
  EXPECT_EQ(r.bus.timeouts(), 1u);
  // The start's sync, then the recovery's own sync: two bounded waits.
  EXPECT_LE(r.sim.polls, 2 * kIoSyncPolls);

  Rig fresh;
  fresh.sim.sysop_never = true;
  EXPECT_EQ(fresh.bus.init(I2cSpeed::standard_100k, 100), hal::Status::timeout);  // force-idle sync
}

TEST(I2cBus, BusyOrUnknownBusStateBeforeATransaction) {
  Rig r;
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  regs::SercomI2cm& s = r.sercom.get().i2cm;
  const uint8_t reg = 0x00;

  s.STATUS = i2cm::kBusBusy << i2cm::kStatusBusstateShift;  // a glitch or another master
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.bus.recoveries(), 1u);

  s.STATUS = i2cm::kBusUnknown << i2cm::kStatusBusstateShift;
  r.sim.ops.clear();
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.bus.recoveries(), 1u);  // forced idle, no recovery needed
  EXPECT_EQ(r.sim.ops, (Ops{"S D0", "W 00", "P"}));
}

TEST(I2cBus, BadArgumentsAndUninitialisedBus) {
  Rig r;
  const uint8_t reg = 0;
  uint8_t out = 0;
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, nullptr, 0), hal::Status::io_error);
  ASSERT_EQ(r.bus.init(I2cSpeed::standard_100k, 100), hal::Status::ok);
  EXPECT_EQ(r.bus.transfer(0x80, &reg, 1, nullptr, 0), hal::Status::invalid_argument);
  EXPECT_EQ(r.bus.transfer(0x68, nullptr, 1, nullptr, 0), hal::Status::invalid_argument);
  EXPECT_EQ(r.bus.transfer(0x68, nullptr, 0, nullptr, 1), hal::Status::invalid_argument);
  EXPECT_EQ(r.bus.transfer(0x68, &reg, 1, &out, 0), hal::Status::ok);

  RegBlock<regs::Sercom> fast;
  PortSim port;
  SercomI2c too_fast(fast.get(), port.port(), pycubed::kI2cPins, 120000000, DelayUs{});
  EXPECT_EQ(too_fast.init(I2cSpeed::standard_100k, 0), hal::Status::invalid_argument);
}

}  // namespace
}  // namespace swarmsat::bsp
