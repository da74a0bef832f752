// The S-band radio as the PyCubed board composes it (bsp_samd51/board.cpp):
// radio 2 on the shared SERCOM2 bus (PA12-PA14) at radio 1's 8 MHz, CS PB09,
// NRESET PB14, BUSY PB07 (a plain input), DIO1 PB06 on EIC line 6, powered
// through EN_RF PA04. The firmware's own SX1280 driver runs on top, against a
// command-level SX1280 played inside the drivers' waits (BUSY high after
// every command and during boot); its DIO1 edge must come back as the App's
// wake-up bit through the EIC, and every BUSY wait must end within its bound.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "bsp_samd51/board.hpp"
#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/sband_radio.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "bsp_samd51/drivers/uhf_radio.hpp"
#include "firmware/drivers/sx1280/sx1280.hpp"
#include "firmware/drivers/sx1280/sx1280_regs.hpp"
#include "hal/wire/board_map.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::DelaySim;
using test::PortSim;
using test::RegBlock;
namespace pc = pycubed;
namespace spi = regs::spi;
namespace sxr = drivers::sx1280_reg;

constexpr uint32_t k48MHz = 48000000;

// The board's bit is the host board's, apart from the others and shutdown.
static_assert(kEventSbandDio1 == hal::wire::board::kEventSbandDio1);
static_assert(kEventSbandDio1 == (1u << 3));
static_assert((kEventSbandDio1 & (kEventConsoleRx | kEventUhfDio0 | kEventGpsRx | hal::kEventShutdown)) == 0);

// The wiring board.cpp composes.
constexpr SbandRadioWiring kBoardWiring = pc::kRadio2Wiring;

struct Raised {
  hal::EventMask events = 0;
  int calls = 0;
};
EventSink sink_into(Raised& r) {
  return EventSink{[](void* ctx, hal::EventMask e) {
                     auto* raised = static_cast<Raised*>(ctx);
                     raised->events |= e;
                     ++raised->calls;
                   },
                   &r};
}

// An SX1280 behind the SERCOM (as RadioSim in test_uhf_radio.cpp plays the
// SX1276): opcode, then parameters; the status byte on every byte of the
// opcode/address phase, data after the NOP of a Get / ReadRegister. A command
// takes effect when its chip select rises, and BUSY is high from then for
// kCommandBusyUs (and for kBootUs after NRESET rises). The chip answers only
// while EN_RF is on, NRESET is high and its chip select is low. SetTx sets
// TxDone at once; an IRQ mapped to DIO1 raises the pin and, if PB06 is on
// the EIC (function A) and line 6 senses a rise, the line's INTFLAG.
class SbandSim {
 public:
  static constexpr uint64_t kBootUs = 1500;
  static constexpr uint64_t kCommandBusyUs = 12;

  SbandSim(regs::Sercom& sercom, PortSim& port, regs::Eic& eic, const DelaySim& clock)
      : spi_(sercom.spi), port_(port), eic_(eic), clock_(clock) {
    chip_reset();
    port_.set_input(pc::kRadio2Reset, true);  // NRESET idles high on the module
    port_.set_input(pc::kRadio2Busy, false);  // booted long ago
  }
  PollHook hook() { return PollHook{&SbandSim::call, this}; }
  static void delay_step(void* ctx, uint32_t /*call*/) { static_cast<SbandSim*>(ctx)->tick(); }

  // The PORT and the chip's pins, without clocking a byte.
  void tick() {
    const regs::PortGroup& b = port_.port().GROUP[pc::kRadio2Cs.group];
    // CS rising (its OUTSET strobe not yet applied) ends a transaction.
    if ((b.OUTSET & (1u << pc::kRadio2Cs.pin)) != 0 && frame_ > 0) end_frame();
    port_.step();
    const uint64_t now = clock_.total_us();
    const bool reset_high = port_.level(pc::kRadio2Reset);
    if (reset_was_high_ && !reset_high) reset_low_at = now;
    if (!reset_was_high_ && reset_high) {
      reset_high_at = now;
      ++reset_pulses;
      chip_reset();
      busy_until_ = now + kBootUs;
    }
    reset_was_high_ = reset_high;
    update_busy();
  }
  bool busy_now() const { return stuck_busy || !reset_was_high_ || clock_.total_us() < busy_until_; }

  struct Byte {
    uint8_t mosi;
    bool radio2_cs_low;
    bool others_high;  // radio 1 and the SD card not selected
    bool busy_at_frame_start;
    bool powered;
  };
  std::vector<Byte> bytes;
  std::vector<uint8_t> opcodes;  // one per transaction
  std::vector<uint8_t> buffer;   // the last WriteBuffer's payload
  bool stuck_busy = false;
  int reset_pulses = 0;
  uint64_t reset_low_at = 0;
  uint64_t reset_high_at = 0;
  uint16_t irq = 0;
  uint16_t dio1_mask = 0;

 private:
  static void call(void* ctx) { static_cast<SbandSim*>(ctx)->step(); }

  void chip_reset() {
    std::memset(reg_, 0, sizeof(reg_));
    static constexpr char kVersion[] = "SX1280 V2B 1.0";
    std::memcpy(&reg_[sxr::kRegVersionString], kVersion, sizeof(kVersion));
    packet_type_ = 0;
    irq = 0;
    dio1_mask = 0;
    set_dio1(false);
  }

  void update_busy() {
    // While a transaction is clocked the pin reads high too: the driver never
    // looks during one, and right after it (before this model sees the chip
    // select rise) the chip is processing the command.
    port_.set_input(pc::kRadio2Busy, busy_now() || frame_ > 0);
  }

  void step() {
    tick();
    if ((spi_.INTFLAG & spi::kIntDre) == 0) {
      spi_.INTFLAG = spi::kIntDre | spi::kIntTxc;
      return;
    }
    const auto mosi = static_cast<uint8_t>(spi_.DATA);
    const bool cs_low = port_.driven_low(pc::kRadio2Cs);
    const bool others = port_.level(pc::kRadio1Cs) && port_.level(pc::kSdCs) && !port_.driven_low(pc::kRadio1Cs) &&
                        !port_.driven_low(pc::kSdCs);
    const bool powered = port_.level(pc::kEnableRf) == pc::kEnableRfOn;
    if (frame_ == 0) frame_busy_ = busy_now();
    bytes.push_back({mosi, cs_low, others, frame_busy_, powered});
    uint8_t miso = 0x00;
    if (cs_low && powered && reset_was_high_) miso = clock(mosi);
    update_busy();
    spi_.DATA = miso;
    spi_.INTFLAG = spi::kIntRxc;
  }

  uint8_t status() const { return static_cast<uint8_t>((sxr::kModeStdbyRc << sxr::kStatusModeShift) | (1u << 2)); }

  uint8_t clock(uint8_t mosi) {
    const size_t i = frame_++;
    if (i == 0) {
      op_ = mosi;
      args_.clear();
    } else {
      args_.push_back(mosi);
    }
    if (op_ == sxr::kReadRegister && i >= 4) return reg_[(address() + (i - 4)) % sizeof(reg_)];
    if (op_ == sxr::kGetPacketType && i == 2) return packet_type_;
    if (op_ == sxr::kGetIrqStatus && i == 2) return static_cast<uint8_t>(irq >> 8);
    if (op_ == sxr::kGetIrqStatus && i == 3) return static_cast<uint8_t>(irq);
    return status();
  }
  uint16_t address() const { return args_.size() >= 2 ? static_cast<uint16_t>((args_[0] << 8) | args_[1]) : 0; }
  uint16_t arg16(size_t at) const {
    return args_.size() >= at + 2 ? static_cast<uint16_t>((args_[at] << 8) | args_[at + 1]) : 0;
  }

  void end_frame() {
    frame_ = 0;
    opcodes.push_back(op_);
    busy_until_ = clock_.total_us() + kCommandBusyUs;
    switch (op_) {
      case sxr::kWriteRegister:
        for (size_t k = 2; k < args_.size(); ++k) reg_[(address() + (k - 2)) % sizeof(reg_)] = args_[k];
        break;
      case sxr::kSetPacketType:
        if (!args_.empty()) packet_type_ = args_[0];
        break;
      case sxr::kWriteBuffer:
        buffer.assign(args_.begin() + (args_.empty() ? 0 : 1), args_.end());
        break;
      case sxr::kSetDioIrqParams:
        dio1_mask = arg16(2);
        break;
      case sxr::kClrIrqStatus:
        irq = static_cast<uint16_t>(irq & ~arg16(0));
        set_dio1((irq & dio1_mask) != 0);
        break;
      case sxr::kSetTx:
        irq = static_cast<uint16_t>(irq | sxr::kIrqTxDone);
        set_dio1((irq & dio1_mask) != 0);
        break;
      default:
        break;
    }
  }

  void set_dio1(bool level) {
    const bool was = dio1_;
    dio1_ = level;
    port_.set_input(pc::kRadio2Dio1, level);
    if (!level || was) return;
    // The EIC sees the edge only if PB06 is muxed to it and line 6 senses a rise.
    const regs::PortGroup& b = port_.port().GROUP[pc::kRadio2Dio1.group];
    const bool muxed = (b.PINCFG[pc::kRadio2Dio1.pin] & regs::port::kPincfgPmuxen) != 0 &&
                       (b.PMUX[pc::kRadio2Dio1.pin / 2] & regs::port::kPmuxEvenMask) ==
                           static_cast<uint8_t>(kFunctionEic);
    const uint32_t sense = (eic_.CONFIG[0] >> (pc::kRadio2Dio1Extint * 4)) & regs::eic::kSenseMask;
    if (muxed && sense == regs::eic::kSenseRise) eic_.INTFLAG = eic_.INTFLAG | (1u << pc::kRadio2Dio1Extint);
  }

  regs::SercomSpi& spi_;
  PortSim& port_;
  regs::Eic& eic_;
  const DelaySim& clock_;
  uint8_t reg_[0x1000] = {};
  uint8_t packet_type_ = 0;
  size_t frame_ = 0;
  bool frame_busy_ = false;
  uint8_t op_ = 0;
  std::vector<uint8_t> args_;
  bool reset_was_high_ = true;
  bool dio1_ = false;
  uint64_t busy_until_ = 0;
};

// Time for the SX1280 driver: what the drivers' delays have added up to.
class SimClock final : public hal::Clock {
 public:
  SimClock(const DelaySim& d, SbandSim& radio) : delay_(d), radio_(radio) {}
  uint64_t now_us() override {
    radio_.tick();
    return delay_.total_us();
  }

 private:
  const DelaySim& delay_;
  SbandSim& radio_;
};

// The board's composition of the bus and both radios, in the board's order
// (start_radio_bus): radio 1, radio 2, the chip selects parked, the bus.
struct BoardRig {
  BoardRig()
      : radio(sercom.get(), port, eic_regs.get(), delay),
        eic(eic_regs.get(), sink_into(raised)),
        bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz, radio.hook()),
        uhf(bus, port.port(), eic, pc::kRadio1Wiring, kEventUhfDio0, delay.hook()),
        sband(bus, port.port(), eic, kBoardWiring, kEventSbandDio1, delay.hook()),
        clock(delay, radio) {
    delay.on_delay = &SbandSim::delay_step;
    delay.on_delay_ctx = &radio;
  }

  void start() {
    ASSERT_EQ(eic.init(EicClock::ulp32k), hal::Status::ok);
    ASSERT_EQ(uhf.init(), hal::Status::ok);
    ASSERT_EQ(sband.init(), hal::Status::ok);
    ASSERT_EQ(park_chip_selects(port.port(), pc::kSpiChipSelects, pc::kSpiChipSelectCount), hal::Status::ok);
    radio.tick();
    ASSERT_EQ(bus.init(pc::kRadio1Spi), hal::Status::ok);
    boot_us = delay.total_us();
  }

  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  PortSim port;
  DelaySim delay;  // steps the PORT through SbandSim (on_delay)
  SbandSim radio;
  Raised raised;
  Eic eic;
  SercomSpiBus bus;
  UhfRadio uhf;
  SbandRadio sband;
  SimClock clock;
  uint64_t boot_us = 0;
};

uint32_t bit(PinId p) { return 1u << p.pin; }

TEST(SbandRadio, RadioTwoIsTheV04SlotOnTheSharedBusAtRadioOnesClock) {
  EXPECT_EQ(kBoardWiring.cs, pb(9));
  EXPECT_EQ(kBoardWiring.reset, pb(14));
  EXPECT_EQ(kBoardWiring.busy, pb(7));
  EXPECT_EQ(kBoardWiring.dio1, pb(6));
  EXPECT_EQ(kBoardWiring.dio1_extint, 6);
  EXPECT_EQ(kBoardWiring.dio1_extint, kBoardWiring.dio1.pin);  // EXTINT n is PBn for these pins
  EXPECT_NE(kBoardWiring.dio1_extint, pc::kRadio1Wiring.dio0_extint);
  EXPECT_EQ(kBoardWiring.power_enable, pc::kEnableRf);  // the switch radio 1 also drives
  EXPECT_EQ(kBoardWiring.power_on_level, pc::kEnableRfOn);
  EXPECT_EQ(kBoardWiring.power_up_us, 0u);  // radio 1 has waited; the driver waits for BUSY
  // One bus configuration for both radios: no SERCOM disable between them.
  EXPECT_EQ(kBoardWiring.spi, pc::kRadio1Wiring.spi);
  EXPECT_EQ(kBoardWiring.spi.mode, SpiMode::mode0);
  uint8_t baud = 0;
  ASSERT_TRUE(spi_baud_for(k48MHz, kBoardWiring.spi.clock_hz, baud));
  EXPECT_EQ(baud, 2);
  EXPECT_LE(spi_sck_hz(k48MHz * 125 / 100, baud), 18000000u);  // the SX1280's limit, DFLL 25 % fast
  // Radio 2's chip select is among those parked before the bus's first transfer.
  bool parked = false;
  for (size_t i = 0; i < pc::kSpiChipSelectCount; ++i) parked = parked || pc::kSpiChipSelects[i] == kBoardWiring.cs;
  EXPECT_TRUE(parked);
  // DIO1's NVIC line: EIC_6 = IRQ 18.
  EXPECT_EQ(static_cast<uint32_t>(regs::kEic.irq_first + kBoardWiring.dio1_extint), 18u);
}

TEST(SbandRadio, InitDrivesOnlyChipSelectHighAndLeavesTheDriversPinsAlone) {
  PortSim port;
  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  Eic eic(eic_regs.get(), EventSink{});
  SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
  DelaySim delay(&port);
  SbandRadio sband(bus, port.port(), eic, kBoardWiring, kEventSbandDio1, delay.hook());

  ASSERT_EQ(sband.init(), hal::Status::ok);
  EXPECT_EQ(delay.total_us(), 0u);  // no second power-up wait
  port.step();
  const regs::PortGroup& b = port.port().GROUP[1];
  EXPECT_TRUE(port.level(pc::kEnableRf));
  EXPECT_NE(port.port().GROUP[0].DIR & bit(pc::kEnableRf), 0u);
  EXPECT_TRUE(port.level(pc::kRadio2Cs));
  EXPECT_NE(b.DIR & bit(pc::kRadio2Cs), 0u);
  EXPECT_EQ(port.low_pulses(pc::kRadio2Cs), 0u);  // high before it is driven
  EXPECT_EQ(b.PINCFG[pc::kRadio2Cs.pin], regs::port::kPincfgInen);
  // NRESET, BUSY and DIO1 are the SX1280 driver's: untouched here.
  EXPECT_EQ(b.DIR & (bit(pc::kRadio2Reset) | bit(pc::kRadio2Busy) | bit(pc::kRadio2Dio1)), 0u);
  EXPECT_EQ(b.PINCFG[pc::kRadio2Reset.pin], 0u);
  EXPECT_EQ(b.PINCFG[pc::kRadio2Busy.pin], 0u);
  EXPECT_EQ(b.PINCFG[pc::kRadio2Dio1.pin], 0u);
  EXPECT_EQ(eic_regs.get().INTENSET, 0u);
  EXPECT_EQ(sband.dio1().edge_event(), kEventSbandDio1);
  EXPECT_EQ(sband.busy().edge_event(), 0u);  // BUSY is waited for by level, not by edge
  EXPECT_EQ(sband.reset().edge_event(), 0u);
}

TEST(SbandRadio, MissingOrSharedPinsOrLineAreRefusedAndNothingIsDriven) {
  for (int which = 0; which < 7; ++which) {
    PortSim port;
    RegBlock<regs::Sercom> sercom;
    RegBlock<regs::Eic> eic_regs;
    Eic eic(eic_regs.get(), EventSink{});
    SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
    DelaySim delay(&port);
    SbandRadioWiring w = kBoardWiring;
    if (which == 0) w.cs = PinId{1, 32};
    if (which == 1) w.reset = PinId{2, 0};
    if (which == 2) w.busy = kNoPin;
    if (which == 3) w.dio1 = kNoPin;
    if (which == 4) w.dio1_extint = 16;
    if (which == 5) w.busy = w.dio1;
    if (which == 6) w.reset = w.cs;
    SbandRadio sband(bus, port.port(), eic, w, kEventSbandDio1, delay.hook());
    EXPECT_EQ(sband.init(), hal::Status::invalid_argument) << which;
    EXPECT_EQ(port.port().GROUP[0].DIRSET | port.port().GROUP[0].OUTSET, 0u) << which;  // no EN_RF
    EXPECT_EQ(port.port().GROUP[1].DIRSET | port.port().GROUP[1].OUTSET, 0u) << which;
    EXPECT_EQ(delay.total_us(), 0u) << which;
  }
}

TEST(SbandRadioOnTheBoardBus, Sx1280DriverMuxesThePinsAndBringsTheChipUp) {
  BoardRig rig;
  // A bootloader's leftovers in PB06/PB07's mux byte: the driver's DIO1
  // must still end up on function A.
  test::hw_set(rig.port.port().GROUP[1].PMUX[pc::kRadio2Dio1.pin / 2], uint8_t{0xFF});
  rig.start();
  if (HasFatalFailure()) return;

  drivers::Sx1280 sx(rig.sband.spi(), rig.sband.reset(), rig.sband.busy(), rig.sband.dio1(), rig.clock);
  ASSERT_EQ(sx.init(drivers::sx1280_crosslink_config()), hal::Status::ok);
  EXPECT_EQ(sx.state(), drivers::Sx1280State::standby);
  EXPECT_EQ(sx.counters().busy_timeouts, 0u);
  EXPECT_EQ(sx.counters().bad_status, 0u);
  EXPECT_EQ(sx.counters().version_mismatches, 0u);
  EXPECT_EQ(sx.counters().spi_errors, 0u);
  rig.radio.tick();  // the last transaction's chip select rise reaches the PORT

  const regs::PortGroup& b = rig.port.port().GROUP[1];
  // PB14 NRESET: a plain output, high after the pulse.
  EXPECT_NE(b.DIR & bit(pc::kRadio2Reset), 0u);
  EXPECT_NE(b.OUT & bit(pc::kRadio2Reset), 0u);
  EXPECT_EQ(b.PINCFG[pc::kRadio2Reset.pin], regs::port::kPincfgInen);
  // PB07 BUSY: a plain input, no pull, not on the EIC.
  EXPECT_EQ(b.DIR & bit(pc::kRadio2Busy), 0u);
  EXPECT_EQ(b.PINCFG[pc::kRadio2Busy.pin], regs::port::kPincfgInen);
  // PB06 DIO1: an input on EIC line 6 (function A in PMUX[3]'s even nibble);
  // PB07's odd nibble is left as it was (PMUXEN is off for PB07).
  EXPECT_EQ(b.DIR & bit(pc::kRadio2Dio1), 0u);
  EXPECT_EQ(b.PINCFG[pc::kRadio2Dio1.pin], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);
  EXPECT_EQ(b.PMUX[3] & regs::port::kPmuxEvenMask, static_cast<int>(kFunctionEic));
  EXPECT_EQ(b.PMUX[3] >> regs::port::kPmuxOddShift, 0xF);
  // PB09 CS: a driven output, high between transactions.
  EXPECT_NE(b.DIR & bit(pc::kRadio2Cs), 0u);
  EXPECT_TRUE(rig.port.level(pc::kRadio2Cs));
  EXPECT_EQ(b.PINCFG[pc::kRadio2Cs.pin], regs::port::kPincfgInen);

  // EIC: line 6 senses a rising edge, no filter, interrupt enabled; no line for BUSY (7).
  const regs::Eic& e = rig.eic_regs.get();
  EXPECT_EQ((e.CONFIG[0] >> 24) & 0xFu, regs::eic::kSenseRise);
  EXPECT_EQ((e.CONFIG[0] >> 28) & 0xFu, regs::eic::kSenseNone);
  EXPECT_EQ(e.INTENSET, 1u << 6);
  EXPECT_EQ(rig.eic.line_event(6), kEventSbandDio1);
  EXPECT_EQ(rig.eic.line_event(7), 0u);
  EXPECT_EQ(sx.dio1_event(), kEventSbandDio1);

  // Reset: one pulse of >= 1 ms, then the first byte only once BUSY fell.
  EXPECT_EQ(rig.radio.reset_pulses, 1);
  EXPECT_GE(rig.radio.reset_high_at - rig.radio.reset_low_at, drivers::Sx1280::kResetLowUs);
  EXPECT_GE(rig.delay.total_us(), rig.radio.reset_high_at + SbandSim::kBootUs);
  ASSERT_FALSE(rig.radio.opcodes.empty());
  EXPECT_EQ(rig.radio.opcodes.front(), sxr::kGetStatus);  // the first thing asked
  EXPECT_EQ(rig.radio.opcodes[1], sxr::kReadRegister);    // then the version string
  for (size_t i = 0; i < rig.radio.bytes.size(); ++i) {
    const SbandSim::Byte& by = rig.radio.bytes[i];
    ASSERT_TRUE(by.radio2_cs_low) << i;
    ASSERT_TRUE(by.others_high) << i;  // radio 1 and the SD card never selected
    ASSERT_FALSE(by.busy_at_frame_start) << i;  // every command waited for BUSY low
    ASSERT_TRUE(by.powered) << i;
  }
  // The bus kept radio 1's configuration: 8 MHz, BAUD 2.
  EXPECT_EQ(rig.sercom.get().spi.BAUD, 2u);
  EXPECT_EQ(rig.bus.clock_hz(), 8000000u);
}

TEST(SbandRadioOnTheBoardBus, TxDoneOnDio1RaisesTheSbandEventBitThroughTheEic) {
  BoardRig rig;
  rig.start();
  if (HasFatalFailure()) return;
  drivers::Sx1280 sx(rig.sband.spi(), rig.sband.reset(), rig.sband.busy(), rig.sband.dio1(), rig.clock);
  ASSERT_EQ(sx.init(drivers::sx1280_crosslink_config()), hal::Status::ok);
  test::hw_set(rig.eic_regs.get().INTFLAG, 0u);  // the clears of configure_line, done by the hardware

  const uint8_t frame[40] = {0xC5, 1, 2, 3};
  ASSERT_TRUE(sx.start_tx(frame, sizeof(frame)).ok());
  EXPECT_EQ(rig.radio.buffer.size(), sizeof(frame));
  EXPECT_EQ(rig.radio.buffer[0], 0xC5);
  rig.radio.tick();  // the SetTx's chip select rise reaches the chip
  ASSERT_NE(rig.radio.irq & sxr::kIrqTxDone, 0u);
  ASSERT_NE(rig.eic_regs.get().INTFLAG & (1u << 6), 0u);  // the edge reached line 6
  EXPECT_TRUE(rig.sband.dio1().read());                    // IN still reads the EIC-muxed pin

  rig.eic.on_interrupt();  // EIC_6_Handler -> PyCubedBoard::on_eic
  EXPECT_EQ(rig.raised.events, kEventSbandDio1);  // exactly the S-band bit
  EXPECT_EQ(rig.raised.calls, 1);
  EXPECT_EQ(rig.eic.edges(), 1u);
  EXPECT_EQ(rig.eic.spurious_irqs(), 0u);

  EXPECT_EQ(sx.finish_tx(), hal::Status::ok);
  EXPECT_EQ(sx.counters().tx_done, 1u);
  rig.radio.tick();
  EXPECT_EQ(rig.radio.irq, 0u);
  EXPECT_FALSE(rig.sband.dio1().read());  // DIO1 falls with the flags, ready for the next edge
}

TEST(SbandRadioOnTheBoardBus, BothRadiosLinesRaiseTheirOwnBits) {
  BoardRig rig;
  rig.start();
  if (HasFatalFailure()) return;
  // DIO0 as the SX1276 driver configures it, then the SX1280's DIO1.
  ASSERT_EQ(rig.uhf.dio0().configure(hal::PinMode::input, hal::Edge::rising), hal::Status::ok);
  drivers::Sx1280 sx(rig.sband.spi(), rig.sband.reset(), rig.sband.busy(), rig.sband.dio1(), rig.clock);
  ASSERT_EQ(sx.init(drivers::sx1280_crosslink_config()), hal::Status::ok);
  const regs::Eic& e = rig.eic_regs.get();
  EXPECT_EQ((e.CONFIG[0] >> 20) & 0xFu, regs::eic::kSenseRise);  // line 5 kept by line 6's set-up
  EXPECT_EQ((e.CONFIG[0] >> 24) & 0xFu, regs::eic::kSenseRise);
  EXPECT_EQ(rig.eic.line_event(5), kEventUhfDio0);
  EXPECT_EQ(rig.eic.line_event(6), kEventSbandDio1);

  test::hw_set(rig.eic_regs.get().INTFLAG, 1u << 6);
  rig.eic.on_interrupt();
  EXPECT_EQ(rig.raised.events, kEventSbandDio1);
  rig.raised = {};
  test::hw_set(rig.eic_regs.get().INTFLAG, (1u << 5) | (1u << 6));
  rig.eic.on_interrupt();
  EXPECT_EQ(rig.raised.events, kEventUhfDio0 | kEventSbandDio1);
  EXPECT_EQ(rig.raised.calls, 1);
}

TEST(SbandRadioBusy, WaitLevelEndsAtItsBoundWhenBusyIsStuckHigh) {
  PortSim port;
  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  Eic eic(eic_regs.get(), EventSink{});
  SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
  DelaySim delay(&port, 1000000);
  SbandRadio sband(bus, port.port(), eic, kBoardWiring, kEventSbandDio1, delay.hook());
  ASSERT_EQ(sband.busy().configure(hal::PinMode::input, hal::Edge::none), hal::Status::ok);
  port.set_input(pc::kRadio2Busy, true);  // stuck: a chip that never finishes

  EXPECT_EQ(sband.busy().wait_level(false, drivers::Sx1280::kBusyTimeoutUs), hal::Status::timeout);
  EXPECT_EQ(delay.total_us(), drivers::Sx1280::kBusyTimeoutUs);  // exactly the bound, not more
  EXPECT_LE(delay.calls(), drivers::Sx1280::kBusyTimeoutUs / PortGpio::kLevelPollUs + 1);
  // A timeout of 0 looks once and waits for nothing.
  EXPECT_EQ(sband.busy().wait_level(false, 0), hal::Status::timeout);
  EXPECT_EQ(delay.total_us(), drivers::Sx1280::kBusyTimeoutUs);
  // A level already there returns at once.
  EXPECT_EQ(sband.busy().wait_level(true, 1000), hal::Status::ok);
  EXPECT_EQ(delay.total_us(), drivers::Sx1280::kBusyTimeoutUs);
}

TEST(SbandRadioBusy, WaitLevelReturnsSoonAfterBusyFalls) {
  PortSim port;
  RegBlock<regs::Sercom> sercom;
  RegBlock<regs::Eic> eic_regs;
  Eic eic(eic_regs.get(), EventSink{});
  SercomSpiBus bus(sercom.get(), port.port(), pc::kSpiPins, k48MHz);
  struct Fall {
    PortSim* port;
    const DelaySim* delay;
  } fall{&port, nullptr};
  DelaySim delay(&port, 1000000);
  fall.delay = &delay;
  delay.on_delay = [](void* ctx, uint32_t) {
    auto* f = static_cast<Fall*>(ctx);
    f->port->set_input(pc::kRadio2Busy, f->delay->total_us() < 3000);
  };
  delay.on_delay_ctx = &fall;
  SbandRadio sband(bus, port.port(), eic, kBoardWiring, kEventSbandDio1, delay.hook());
  ASSERT_EQ(sband.busy().configure(hal::PinMode::input, hal::Edge::none), hal::Status::ok);
  port.set_input(pc::kRadio2Busy, true);
  EXPECT_EQ(sband.busy().wait_level(false, drivers::Sx1280::kBootTimeoutUs), hal::Status::ok);
  EXPECT_GE(delay.total_us(), 3000u);
  EXPECT_LE(delay.total_us(), 3000u + PortGpio::kLevelPollUs);
}

TEST(SbandRadioBusy, DriverInitWithBusyStuckHighTimesOutWithoutClockingAByte) {
  BoardRig rig;
  rig.start();
  if (HasFatalFailure()) return;
  rig.radio.stuck_busy = true;
  drivers::Sx1280 sx(rig.sband.spi(), rig.sband.reset(), rig.sband.busy(), rig.sband.dio1(), rig.clock);
  EXPECT_EQ(sx.init(drivers::sx1280_crosslink_config()), hal::Status::timeout);
  EXPECT_EQ(sx.counters().busy_timeouts, 1u);
  EXPECT_EQ(sx.state(), drivers::Sx1280State::off);
  EXPECT_TRUE(rig.radio.bytes.empty());  // no command sent to a busy chip
  // The reset pulse plus the boot bound, and not much more.
  const uint64_t waited = rig.delay.total_us() - rig.boot_us;
  EXPECT_GE(waited, drivers::Sx1280::kResetLowUs + drivers::Sx1280::kBootTimeoutUs);
  EXPECT_LE(waited, drivers::Sx1280::kResetLowUs + drivers::Sx1280::kBootTimeoutUs + 2 * PortGpio::kLevelPollUs);
  EXPECT_FALSE(rig.port.driven_low(pc::kRadio2Cs));
}

TEST(SbandRadioBusy, BusyStuckAfterACommandEndsTheNextOneWithinItsBound) {
  BoardRig rig;
  rig.start();
  if (HasFatalFailure()) return;
  drivers::Sx1280 sx(rig.sband.spi(), rig.sband.reset(), rig.sband.busy(), rig.sband.dio1(), rig.clock);
  ASSERT_EQ(sx.init(drivers::sx1280_crosslink_config()), hal::Status::ok);
  const size_t sent = rig.radio.bytes.size();
  rig.radio.stuck_busy = true;
  const uint64_t before = rig.delay.total_us();
  const uint8_t frame[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  const auto r = sx.start_tx(frame, sizeof(frame));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status(), hal::Status::timeout);
  EXPECT_GE(sx.counters().busy_timeouts, 1u);
  EXPECT_EQ(rig.radio.bytes.size(), sent);  // nothing clocked while BUSY was high
  // start_tx gives up after its first wait and its standby attempt: two bounds at most.
  EXPECT_LE(rig.delay.total_us() - before, 2 * (drivers::Sx1280::kBusyTimeoutUs + PortGpio::kLevelPollUs));
}

}  // namespace
}  // namespace swarmsat::bsp
