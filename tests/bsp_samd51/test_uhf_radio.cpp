// The UHF radio as the PyCubed board composes it (bsp_samd51/board.cpp):
// SERCOM2 SPI on PA12-PA14 at 8 MHz, CS PB30, NRESET PB00, DIO0 PB05 on EIC
// line 5, EN_RF PA04, every chip select of the shared bus parked high. The
// firmware's own SX1276 driver runs on top, against a register-level SX1276
// played inside the drivers' waits, and its DIO0 edge must come back as the
// App's wake-up bit through the EIC.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "bsp_samd51/drivers/uhf_radio.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"
#include "firmware/drivers/sx1276/sx1276_regs.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::DelaySim;
using test::PortSim;
using test::RegBlock;
namespace pc = pycubed;
namespace spi = regs::spi;
namespace sxr = drivers::sx1276_reg;

constexpr uint32_t k48MHz = 48000000;
constexpr hal::EventMask kDio0Bit = 1u << 1;  // the board's kEventUhfDio0

// The wiring board.cpp composes.
constexpr UhfRadioWiring kBoardWiring = pc::kRadio1Wiring;

struct Raised {
  hal::EventMask events = 0;
  int calls = 0;
};

// An SX1276 behind the SERCOM (as SpiSim in test_spi.cpp plays the shift
// register): first byte wnr|address, then data with auto-increment, except
// at RegFifo. It answers only while EN_RF is on and NRESET is high. A TX
// with DIO0 mapped to TxDone sets TxDone at once, raises DIO0 and, if the pin
// is on its EIC line with a rising sense, the line's INTFLAG.
class RadioSim {
 public:
  RadioSim(regs::Sercom& sercom, PortSim& port, regs::Eic& eic, const DelaySim& clock)
      : spi_(sercom.spi), port_(port), eic_(eic), clock_(clock) {
    chip_reset();
    port_.set_input(pc::kRadio1Reset, true);  // NRESET idles high on the module
  }
  PollHook hook() { return PollHook{&RadioSim::call, this}; }
  // For DelaySim: time passes, no byte is clocked (nothing waits on the SERCOM).
  static void delay_step(void* ctx, uint32_t /*call*/) { static_cast<RadioSim*>(ctx)->tick(); }

  // The PORT and the chip's pins, without clocking a byte. Register strobes
  // take effect at once on the chip; the RAM PORT applies them here.
  void tick() {
    // CS rising (its OUTSET strobe not yet applied) ends a transaction.
    if ((port_.port().GROUP[pc::kRadio1Cs.group].OUTSET & (1u << pc::kRadio1Cs.pin)) != 0) frame_ = 0;
    port_.step();
    const bool reset_high = port_.level(pc::kRadio1Reset);
    if (reset_was_high_ && !reset_high) reset_low_at = clock_.total_us();
    if (!reset_was_high_ && reset_high) {
      reset_high_at = clock_.total_us();
      ++reset_pulses;
      chip_reset();
    }
    reset_was_high_ = reset_high;
  }

  struct Byte {
    uint8_t mosi;
    uint64_t at_us;
    bool radio_cs_low;
    bool other_cs_high;  // SD card and radio 2 driven high
    bool powered;
  };
  std::vector<Byte> bytes;
  uint8_t reg[128] = {};
  std::vector<uint8_t> fifo;
  int reset_pulses = 0;
  uint64_t reset_low_at = 0;
  uint64_t reset_high_at = 0;

 private:
  static void call(void* ctx) { static_cast<RadioSim*>(ctx)->step(); }

  void chip_reset() {
    std::memset(reg, 0, sizeof(reg));
    reg[sxr::kOpMode] = 0x09;  // FSK standby, LowFrequencyModeOn
    reg[sxr::kVersion] = sxr::kVersionSx1276;
  }

  void step() {
    tick();
    const bool reset_high = reset_was_high_;
    if ((spi_.INTFLAG & spi::kIntDre) == 0) {
      spi_.INTFLAG = spi::kIntDre | spi::kIntTxc;
      return;
    }
    const auto mosi = static_cast<uint8_t>(spi_.DATA);
    const bool cs_low = port_.driven_low(pc::kRadio1Cs);
    const bool others = port_.level(pc::kSdCs) && port_.level(pc::kRadio2Cs) &&
                        !port_.driven_low(pc::kSdCs) && !port_.driven_low(pc::kRadio2Cs);
    const bool powered = port_.level(pc::kEnableRf) == pc::kEnableRfOn;
    bytes.push_back({mosi, clock_.total_us(), cs_low, others, powered});
    uint8_t miso = 0x00;
    if (cs_low && powered && reset_high) miso = clock(mosi);
    spi_.DATA = miso;
    spi_.INTFLAG = spi::kIntRxc;
  }

  uint8_t clock(uint8_t mosi) {
    if (frame_++ == 0) {
      write_ = (mosi & sxr::kWrite) != 0;
      addr_ = mosi & 0x7F;
      return 0x00;
    }
    const uint8_t a = addr_;
    if (a != sxr::kFifo) addr_ = static_cast<uint8_t>((addr_ + 1) & 0x7F);
    if (!write_) return a == sxr::kFifo ? 0 : reg[a];
    if (a == sxr::kFifo) {
      fifo.push_back(mosi);
    } else if (a == sxr::kIrqFlags) {
      reg[a] = static_cast<uint8_t>(reg[a] & ~mosi);  // write 1 to clear
      if ((reg[a] & sxr::kIrqTxDone) == 0) port_.set_input(pc::kRadio1Dio0, false);
    } else if (a != sxr::kVersion) {
      reg[a] = mosi;
      if (a == sxr::kOpMode) mode_changed();
    }
    return 0x00;
  }

  void mode_changed() {
    const bool tx = (reg[sxr::kOpMode] & sxr::kOpModeMask) == sxr::kModeTx;
    const bool dio0_txdone = (reg[sxr::kDioMapping1] >> sxr::kDio0Shift) == sxr::kDio0TxDone;
    if (!tx || !dio0_txdone) return;
    reg[sxr::kIrqFlags] |= sxr::kIrqTxDone;
    reg[sxr::kOpMode] = static_cast<uint8_t>((reg[sxr::kOpMode] & ~sxr::kOpModeMask) | sxr::kModeStandby);
    port_.set_input(pc::kRadio1Dio0, true);
    // The EIC sees the edge only if the pin is muxed to it and line 5 senses a rise.
    const regs::PortGroup& b = port_.port().GROUP[pc::kRadio1Dio0.group];
    const bool muxed = (b.PINCFG[pc::kRadio1Dio0.pin] & regs::port::kPincfgPmuxen) != 0 &&
                       ((b.PMUX[pc::kRadio1Dio0.pin / 2] >> regs::port::kPmuxOddShift) & 0xF) ==
                           static_cast<uint8_t>(kFunctionEic);
    const uint32_t sense = (eic_.CONFIG[0] >> (pc::kRadio1Dio0Extint * 4)) & regs::eic::kSenseMask;
    if (muxed && sense == regs::eic::kSenseRise) eic_.INTFLAG = eic_.INTFLAG | (1u << pc::kRadio1Dio0Extint);
  }

  regs::SercomSpi& spi_;
  PortSim& port_;
  regs::Eic& eic_;
  const DelaySim& clock_;
  int frame_ = 0;
  bool write_ = false;
  uint8_t addr_ = 0;
  bool reset_was_high_ = true;
};

// Time for the SX1276 driver: what the drivers' delays have added up to.
// Reading it lets the pins settle (RadioSim::tick), as they would have on
// the chip by the time the driver looks at the clock.
class SimClock final : public hal::Clock {
 public:
  SimClock(const DelaySim& d, RadioSim& radio) : delay_(d), radio_(radio) {}
  uint64_t now_us() override {
    radio_.tick();
    return delay_.total_us();
  }

 private:
  const DelaySim& delay_;
  RadioSim& radio_;
};

// The board's composition, in the board's order (start_radio_bus).
struct BoardRig {
  BoardRig()
      : radio(sercom.get(), port, eic_regs.get(), delay),
        eic(eic_regs.get(), EventSink{[](void* ctx, hal::EventMask e) {
                                        auto* r = static_cast<Raised*>(ctx);
                                        r->events |= e;
                                        ++r->calls;
                                      },
                                      &raised}),
        bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz, radio.hook()),
        uhf(bus, port.port(), eic, kBoardWiring, kDio0Bit, delay.hook()),
        clock(delay, radio) {
    delay.on_delay = &RadioSim::delay_step;
    delay.on_delay_ctx = &radio;
  }

  void start() {
    ASSERT_EQ(eic.init(EicClock::ulp32k), hal::Status::ok);
    ASSERT_EQ(uhf.init(), hal::Status::ok);
    ASSERT_EQ(park_chip_selects(port.port(), pc::kSpiChipSelects, pc::kSpiChipSelectCount), hal::Status::ok);
    radio.tick();
    ASSERT_EQ(bus.init(pc::kRadio1Spi), hal::Status::ok);
  }

  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  PortSim port;
  DelaySim delay;  // steps the PORT through RadioSim (on_delay)
  RadioSim radio;
  Raised raised;
  Eic eic;
  SercomSpiBus bus;
  UhfRadio uhf;
  SimClock clock;
};

TEST(UhfRadio, RadioOneSitsOnTheSharedSercom2BusAtEightMHz) {
  EXPECT_EQ(kBoardWiring.cs, pb(30));
  EXPECT_EQ(kBoardWiring.reset, pb(0));
  EXPECT_EQ(kBoardWiring.dio0, pb(5));
  EXPECT_EQ(kBoardWiring.dio0_extint, 5);
  EXPECT_EQ(kBoardWiring.power_enable, pa(4));
  EXPECT_TRUE(kBoardWiring.power_on_level);
  EXPECT_EQ(kBoardWiring.power_up_us, 10000u);
  EXPECT_EQ(pc::kRadio1Spi.mode, SpiMode::mode0);
  EXPECT_EQ(pc::kRadio1Spi.clock_hz, 8000000u);
  uint8_t baud = 0;
  ASSERT_TRUE(spi_baud_for(k48MHz, pc::kRadio1Spi.clock_hz, baud));
  EXPECT_EQ(baud, 2);  // 48 MHz / (2 * 3) = 8 MHz exactly
  // The open-loop DFLL may run a few percent fast; 10 MHz is the SX1276's limit.
  EXPECT_LE(spi_sck_hz(k48MHz * 105 / 100, baud), 10000000u);
  EXPECT_EQ(pc::kSpiChipSelectCount, 3u);
  EXPECT_EQ(pc::kSpiChipSelects[0], pc::kRadio1Cs);
  EXPECT_EQ(pc::kSpiChipSelects[1], pc::kRadio2Cs);
  EXPECT_EQ(pc::kSpiChipSelects[2], pc::kSdCs);
  EXPECT_EQ(pc::kEnableRf, pa(4));
  EXPECT_EQ(pc::kRfPowerUpUs, 10000u);
}

TEST(UhfRadio, InitPowersTheRadioWaitsThenDrivesChipSelectHigh) {
  PortSim port;
  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  Eic eic(eic_regs.get(), EventSink{});
  SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
  struct Seen {
    PortSim* port;
    bool power_on_during_wait = false;
    bool cs_output_during_wait = true;
  } seen{&port};
  DelaySim delay(&port);
  delay.on_delay = [](void* ctx, uint32_t) {
    auto* s = static_cast<Seen*>(ctx);
    s->power_on_during_wait = s->port->level(pc::kEnableRf) == pc::kEnableRfOn;
    s->cs_output_during_wait = (s->port->port().GROUP[1].DIR & (1u << pc::kRadio1Cs.pin)) != 0;
  };
  delay.on_delay_ctx = &seen;
  UhfRadio uhf(bus, port.port(), eic, kBoardWiring, kDio0Bit, delay.hook());

  ASSERT_EQ(uhf.init(), hal::Status::ok);
  EXPECT_EQ(delay.total_us(), pc::kRfPowerUpUs);  // one power-up wait, nothing else
  EXPECT_TRUE(seen.power_on_during_wait);
  EXPECT_FALSE(seen.cs_output_during_wait);  // CS comes after the supply (PyCubed's order)
  port.step();
  EXPECT_TRUE(port.level(pc::kEnableRf));
  EXPECT_TRUE(port.level(pc::kRadio1Cs));
  EXPECT_FALSE(port.driven_low(pc::kRadio1Cs));
  EXPECT_NE(port.port().GROUP[1].DIR & (1u << pc::kRadio1Cs.pin), 0u);
  // NRESET and DIO0 are the SX1276 driver's: untouched here.
  EXPECT_EQ(port.port().GROUP[1].DIR & (1u << pc::kRadio1Reset.pin), 0u);
  EXPECT_EQ(port.port().GROUP[1].PINCFG[pc::kRadio1Dio0.pin], 0u);
  EXPECT_EQ(uhf.dio0().edge_event(), kDio0Bit);
  EXPECT_EQ(uhf.reset().edge_event(), 0u);
}

TEST(UhfRadio, WithoutAPowerSwitchNothingElseIsDrivenOrWaited) {
  PortSim port;
  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  Eic eic(eic_regs.get(), EventSink{});
  SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
  DelaySim delay(&port);
  UhfRadioWiring w = kBoardWiring;
  w.power_enable = kNoPin;
  UhfRadio uhf(bus, port.port(), eic, w, kDio0Bit, delay.hook());
  ASSERT_EQ(uhf.init(), hal::Status::ok);
  EXPECT_EQ(delay.total_us(), 0u);
  EXPECT_EQ(port.port().GROUP[0].DIRSET, 0u);  // PA04 left alone
  EXPECT_EQ(port.port().GROUP[1].DIRSET, 1u << pc::kRadio1Cs.pin);
}

TEST(UhfRadio, MissingPinsOrLineAreRefusedAndNothingIsDriven) {
  for (int which = 0; which < 4; ++which) {
    PortSim port;
    RegBlock<regs::Sercom> sercom;
    RegBlock<regs::Eic> eic_regs;
    Eic eic(eic_regs.get(), EventSink{});
    SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
    DelaySim delay(&port);
    UhfRadioWiring w = kBoardWiring;
    if (which == 0) w.cs = PinId{1, 32};
    if (which == 1) w.reset = PinId{2, 0};
    if (which == 2) w.dio0 = kNoPin;
    if (which == 3) w.dio0_extint = 16;
    UhfRadio uhf(bus, port.port(), eic, w, kDio0Bit, delay.hook());
    EXPECT_EQ(uhf.init(), hal::Status::invalid_argument) << which;
    EXPECT_EQ(port.port().GROUP[0].DIRSET | port.port().GROUP[0].OUTSET, 0u) << which;  // no EN_RF
    EXPECT_EQ(port.port().GROUP[1].DIRSET, 0u) << which;
    EXPECT_EQ(delay.total_us(), 0u) << which;
  }
}

TEST(ParkChipSelects, EveryChipSelectHighThenDrivenAndBadPinsReported) {
  PortSim port;
  ASSERT_EQ(park_chip_selects(port.port(), pc::kSpiChipSelects, pc::kSpiChipSelectCount), hal::Status::ok);
  EXPECT_EQ(port.port().GROUP[0].OUTSET, 1u << pc::kSdCs.pin);
  EXPECT_EQ(port.port().GROUP[1].OUTSET, (1u << pc::kRadio1Cs.pin) | (1u << pc::kRadio2Cs.pin));
  port.step();
  for (size_t i = 0; i < pc::kSpiChipSelectCount; ++i) {
    EXPECT_TRUE(port.level(pc::kSpiChipSelects[i])) << i;
    EXPECT_NE(port.port().GROUP[pc::kSpiChipSelects[i].group].DIR & (1u << pc::kSpiChipSelects[i].pin), 0u) << i;
    EXPECT_EQ(port.low_pulses(pc::kSpiChipSelects[i]), 0u) << i;  // never a glitch low
  }

  PortSim port2;
  const PinId some[] = {pa(27), PinId{0, 40}, pb(9)};
  EXPECT_EQ(park_chip_selects(port2.port(), some, 3), hal::Status::invalid_argument);
  port2.step();
  EXPECT_TRUE(port2.level(pa(27)));  // the valid ones are parked anyway
  EXPECT_TRUE(port2.level(pb(9)));
}

TEST(UhfRadioOnTheBoardBus, Sx1276DriverBringsTheChipUpThroughTheComposedPins) {
  BoardRig rig;
  rig.start();
  if (HasFatalFailure()) return;

  // SERCOM2 SPI master, DOPO 0 / DIPO 2, mode 0, BAUD 2 (8 MHz from 48 MHz).
  const regs::SercomSpi& s = rig.sercom.get().spi;
  EXPECT_EQ(s.BAUD, 2u);
  EXPECT_EQ(rig.bus.clock_hz(), 8000000u);
  EXPECT_EQ(s.CTRLA & ~regs::sercom::kCtrlaEnable, SercomSpiBus::ctrla_for(pc::kSpiPins, SpiMode::mode0));
  EXPECT_NE(s.CTRLA & regs::sercom::kCtrlaEnable, 0u);
  const regs::PortGroup& a = rig.port.port().GROUP[0];
  EXPECT_EQ(a.PMUX[6], 0x22);  // PA12 MOSI, PA13 SCK: function C
  EXPECT_EQ(a.PMUX[7] & 0x0F, 0x02);  // PA14 MISO: function C
  EXPECT_EQ(a.PINCFG[14], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);

  drivers::Sx1276 sx(rig.uhf.spi(), rig.uhf.reset(), rig.uhf.dio0(), rig.clock);
  ASSERT_EQ(sx.init(drivers::sx1276_beacon_config()), hal::Status::ok);
  EXPECT_EQ(sx.state(), drivers::Sx1276State::standby);
  EXPECT_EQ(sx.counters().spi_errors, 0u);
  EXPECT_EQ(sx.counters().version_mismatches, 0u);
  EXPECT_EQ(rig.radio.reg[sxr::kOpMode], sxr::kOpLongRange | sxr::kModeStandby);  // LoRa standby, HF band

  // Reset: one pulse of >= 100 us, after the 10 ms power-up; no access for 5 ms after it.
  EXPECT_EQ(rig.radio.reset_pulses, 1);
  EXPECT_GE(rig.radio.reset_low_at, pc::kRfPowerUpUs);
  EXPECT_GE(rig.radio.reset_high_at - rig.radio.reset_low_at, 100u - PortGpio::kLevelPollUs);
  ASSERT_FALSE(rig.radio.bytes.empty());
  EXPECT_GE(rig.radio.bytes.front().at_us, rig.radio.reset_high_at + 5000 - PortGpio::kLevelPollUs);
  EXPECT_EQ(rig.radio.bytes.front().mosi, sxr::kVersion);  // the first thing asked: RegVersion
  for (size_t i = 0; i < rig.radio.bytes.size(); ++i) {
    const RadioSim::Byte& b = rig.radio.bytes[i];
    ASSERT_TRUE(b.radio_cs_low) << i;
    ASSERT_TRUE(b.other_cs_high) << i;  // SD card and radio 2 never selected
    ASSERT_TRUE(b.powered) << i;
  }

  // DIO0: PB05 on EIC line 5 (function A), rising edge, interrupt enabled.
  const regs::PortGroup& b = rig.port.port().GROUP[1];
  EXPECT_EQ(b.PMUX[2] >> 4, static_cast<uint8_t>(kFunctionEic));
  EXPECT_EQ(b.PINCFG[5], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_EQ(b.DIR & (1u << 5), 0u);
  EXPECT_EQ((rig.eic_regs.get().CONFIG[0] >> 20) & 0xFu, regs::eic::kSenseRise);  // no filter
  EXPECT_NE(rig.eic_regs.get().INTENSET & (1u << 5), 0u);
  EXPECT_EQ(sx.dio0_event(), kDio0Bit);
}

TEST(UhfRadioOnTheBoardBus, TxDoneOnDio0RaisesTheRadioEventBitThroughTheEic) {
  BoardRig rig;
  rig.start();
  if (HasFatalFailure()) return;
  drivers::Sx1276 sx(rig.uhf.spi(), rig.uhf.reset(), rig.uhf.dio0(), rig.clock);
  ASSERT_EQ(sx.init(drivers::sx1276_beacon_config()), hal::Status::ok);
  test::hw_set(rig.eic_regs.get().INTFLAG, 0u);  // the clears of configure_line, done by the hardware

  const uint8_t beacon[45] = {0x3A, 1, 2, 3};
  ASSERT_TRUE(sx.start_tx(beacon, sizeof(beacon)).ok());
  EXPECT_EQ(rig.radio.fifo.size(), sizeof(beacon));
  EXPECT_EQ(rig.radio.fifo[0], 0x3A);
  ASSERT_NE(rig.eic_regs.get().INTFLAG & (1u << 5), 0u);  // the edge reached line 5
  EXPECT_TRUE(rig.uhf.dio0().read());

  rig.eic.on_interrupt();  // EIC_5_Handler -> PyCubedBoard::on_eic
  EXPECT_EQ(rig.raised.events, kDio0Bit);
  EXPECT_EQ(rig.raised.calls, 1);
  EXPECT_EQ(rig.eic.edges(), 1u);

  EXPECT_EQ(sx.finish_tx(), hal::Status::ok);
  EXPECT_EQ(sx.counters().tx_done, 1u);
  EXPECT_EQ(rig.radio.reg[sxr::kIrqFlags], 0u);
  rig.port.step();
  EXPECT_FALSE(rig.uhf.dio0().read());  // DIO0 falls with the flags, ready for the next edge
}

TEST(UhfRadioOnTheBoardBus, UnpoweredRadioIsNoDeviceAndEveryWaitEnds) {
  BoardRig rig;
  UhfRadioWiring w = kBoardWiring;
  w.power_on_level = !pc::kEnableRfOn;  // the other load-switch footprint
  UhfRadio uhf(rig.bus, rig.port.port(), rig.eic, w, kDio0Bit, rig.delay.hook());
  ASSERT_EQ(rig.eic.init(EicClock::ulp32k), hal::Status::ok);
  ASSERT_EQ(uhf.init(), hal::Status::ok);
  rig.radio.tick();
  ASSERT_EQ(rig.bus.init(pc::kRadio1Spi), hal::Status::ok);
  drivers::Sx1276 sx(uhf.spi(), uhf.reset(), uhf.dio0(), rig.clock);
  EXPECT_EQ(sx.init(drivers::sx1276_beacon_config()), hal::Status::no_device);
  EXPECT_EQ(sx.counters().version_mismatches, 1u);
  EXPECT_LT(rig.delay.total_us(), 100000u);  // 10 ms power-up + the driver's reset, bounded
}

}  // namespace
}  // namespace swarmsat::bsp
