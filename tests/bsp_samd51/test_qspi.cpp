// QspiSpi (the QSPI in SPI mode) and LogFlash (the flight-log flash as the
// PyCubed board composes it) against a RAM QSPI block played by QspiSim, with
// a W25Q80DV behind it for the firmware's own SpiNor driver.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include "bsp_samd51/drivers/log_flash.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/qspi_spi.hpp"
#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::DelaySim;
using test::PortSim;
using test::RegBlock;
namespace q = regs::qspi;
namespace pc = pycubed;

constexpr uint32_t k120MHz = 120000000;
constexpr uint32_t k48MHz = 48000000;
// What TXDATA holds once the sim has taken a character: never an 8-bit write.
constexpr uint32_t kTaken = 0xDEAD0000u;

// One chip-select frame as the sim saw it.
struct Frame {
  std::vector<uint8_t> mosi;
  std::vector<bool> lastxfer;  // CTRLA.LASTXFER when each character was written
  bool closed = false;         // chip select rose
  uint32_t ctrlb = 0;
  uint32_t baud = 0;
};

// Plays the QSPI in SPI mode inside the driver's register waits:
//  - CTRLA.SWRST: every register back to its reset value, then SWRST reads 0;
//  - STATUS.ENABLE follows CTRLA.ENABLE;
//  - a character in TXDATA (anything but kTaken) is shifted at once: chip
//    select falls if it was high, the device answers into RXDATA, RXC rises
//    and DRE drops until the next step (as SpiSim does for the SERCOM); with
//    LASTXFER set chip select rises after it, CSRISE and TXC rise, and
//    LASTXFER reads 0 again;
//  - LASTXFER written while idle with chip select low ends the frame too.
// The device sees each character with its index in the frame and the end of
// each frame (chip select rising).
class QspiSim {
 public:
  QspiSim(regs::Qspi& r, PortSim& port) : r_(r), port_(port) { power_on_reset(); }
  PollHook hook() { return PollHook{&QspiSim::call, this}; }

  std::function<uint8_t(uint8_t mosi, size_t index)> device;
  std::function<void()> on_cs_rise;
  std::vector<Frame> frames;
  bool reset_stuck = false;
  bool enable_stuck = false;
  bool rxc_never = false;
  uint64_t polls = 0;
  int resets = 0;
  bool cs_low = false;
  bool cs_parked_high_at_reset = false;  // PB11 a driven-high PORT pin when SWRST was seen
  bool wp_hold_high_at_reset = false;

 private:
  static void call(void* ctx) { static_cast<QspiSim*>(ctx)->step(); }
  void power_on_reset() {
    test::hw_set(r_.CTRLA, 0u);
    test::hw_set(r_.CTRLB, 0u);
    test::hw_set(r_.BAUD, 0u);
    test::hw_set(r_.INTFLAG, 0u);
    test::hw_set(r_.STATUS, q::kStatusCsstatus);
    test::hw_set(r_.TXDATA, kTaken);
  }
  bool driven_high(PinId p) {
    const regs::PortGroup& g = port_.port().GROUP[p.group];
    const uint32_t m = 1u << p.pin;
    return (g.DIR & m) != 0 && (g.OUT & m) != 0 && (g.PINCFG[p.pin] & regs::port::kPincfgPmuxen) == 0;
  }
  void end_frame() {
    cs_low = false;
    if (!frames.empty()) frames.back().closed = true;
    test::hw_set(r_.CTRLA, r_.CTRLA & ~q::kCtrlaLastxfer);
    if (on_cs_rise) on_cs_rise();
  }
  void step() {
    ++polls;
    port_.step();
    if ((r_.CTRLA & q::kCtrlaSwrst) != 0) {
      if (reset_stuck) return;
      cs_parked_high_at_reset = driven_high(pc::kLogFlashPins.cs);
      wp_hold_high_at_reset = driven_high(pc::kLogFlashPins.wp) && driven_high(pc::kLogFlashPins.hold);
      const bool was_low = cs_low;
      power_on_reset();
      if (was_low) end_frame();
      ++resets;
      return;
    }
    const bool enabled = (r_.CTRLA & q::kCtrlaEnable) != 0;
    test::hw_set(r_.STATUS,
                 (enabled && !enable_stuck ? q::kStatusEnable : 0u) | (cs_low ? 0u : q::kStatusCsstatus));
    if (!enabled) {
      test::hw_set(r_.INTFLAG, 0u);
      return;
    }
    if (r_.TXDATA != kTaken) {
      const auto byte = static_cast<uint8_t>(r_.TXDATA & 0xFFu);
      const bool last = (r_.CTRLA & q::kCtrlaLastxfer) != 0;
      test::hw_set(r_.TXDATA, kTaken);
      if (!cs_low) {
        cs_low = true;
        frames.push_back(Frame{{}, {}, false, r_.CTRLB, r_.BAUD});
      }
      Frame& f = frames.back();
      f.mosi.push_back(byte);
      f.lastxfer.push_back(last);
      if (rxc_never) {  // the shifter never finishes: TXDATA is free, no answer
        test::hw_set(r_.INTFLAG, q::kIntDre);
        return;
      }
      test::hw_set(r_.RXDATA, uint32_t{device ? device(byte, f.mosi.size() - 1) : uint8_t{0xFF}});
      uint32_t flags = q::kIntRxc;
      if (last) {
        end_frame();
        flags |= q::kIntCsrise | q::kIntTxc;
      }
      test::hw_set(r_.INTFLAG, flags);
      return;
    }
    uint32_t flags = rxc_never ? q::kIntDre : q::kIntDre | q::kIntTxc;
    if (cs_low && (r_.CTRLA & q::kCtrlaLastxfer) != 0) {
      end_frame();
      flags |= q::kIntCsrise;
    }
    test::hw_set(r_.INTFLAG, flags);
  }

  regs::Qspi& r_;
  PortSim& port_;
};

// A W25Q80DV behind the pins (datasheet command subset of SpiNor): JEDEC ID,
// status register 1 (BUSY for a few reads after a program or erase), write
// enable, read, page program, 4 KiB sector erase, power-down and release.
// Commands act when chip select rises, as on the chip.
class W25q80 {
 public:
  static constexpr uint32_t kSize = 1u << 20;
  explicit W25q80(QspiSim& sim) : mem_(kSize, 0xFF) {
    sim.device = [this](uint8_t b, size_t i) { return on_byte(b, i); };
    sim.on_cs_rise = [this] { on_cs_rise(); };
  }
  uint8_t id[3] = {0xEF, 0x40, 0x14};
  bool absent = false;  // nobody drives MISO: 0xFF
  int busy_reads = 2;   // status reads that still show BUSY after an operation
  uint8_t at(uint32_t a) const { return mem_[a]; }
  int programs = 0;
  int erases = 0;

 private:
  uint32_t addr() const { return (uint32_t{frame_[1]} << 16) | (uint32_t{frame_[2]} << 8) | frame_[3]; }
  uint8_t on_byte(uint8_t b, size_t i) {
    if (i == 0) frame_.clear();
    frame_.push_back(b);
    if (absent || (down_ && frame_[0] != 0xAB)) return 0xFF;
    switch (frame_[0]) {
      case 0x9F:
        return i >= 1 && i <= 3 ? id[i - 1] : 0xFF;
      case 0x05: {
        if (i == 0) return 0xFF;
        uint8_t st = wel_ ? 0x02 : 0x00;
        if (busy_left_ > 0) {
          --busy_left_;
          st |= 0x01;
        }
        return st;
      }
      case 0x03:
        return i >= 4 ? mem_[(addr() + (i - 4)) % kSize] : 0xFF;
      default:
        return 0xFF;
    }
  }
  void on_cs_rise() {
    if (absent || frame_.empty()) return;
    const uint8_t c = frame_[0];
    if (down_) {
      if (c == 0xAB) down_ = false;
      return;
    }
    if (busy_left_ > 0 && c != 0x05) return;  // ignored while busy
    switch (c) {
      case 0x06:
        wel_ = frame_.size() == 1;
        break;
      case 0x02:
        if (wel_ && frame_.size() > 4) {
          const uint32_t a = addr();
          for (size_t k = 4; k < frame_.size(); ++k) {
            const uint32_t p = (a & ~0xFFu) | ((a + (k - 4)) & 0xFFu);  // wraps in the page
            mem_[p] = static_cast<uint8_t>(mem_[p] & frame_[k]);
          }
          ++programs;
          wel_ = false;
          busy_left_ = busy_reads;
        }
        break;
      case 0x20:
        if (wel_ && frame_.size() == 4) {
          const uint32_t a = addr() & ~0xFFFu;
          for (uint32_t k = 0; k < 4096; ++k) mem_[a + k] = 0xFF;
          ++erases;
          wel_ = false;
          busy_left_ = busy_reads;
        }
        break;
      case 0xB9:
        down_ = true;
        break;
      default:
        break;
    }
  }

  std::vector<uint8_t> mem_;
  std::vector<uint8_t> frame_;
  bool wel_ = false;
  bool down_ = false;
  int busy_left_ = 0;
};

struct Rig {
  explicit Rig(uint32_t ahb_hz = k120MHz)
      : sim(qspi.get(), port),
        delay(&port),
        spi(qspi.get(), port.port(), pc::kLogFlashPins, ahb_hz, delay.hook(), sim.hook()) {}
  RegBlock<regs::Qspi> qspi;
  PortSim port;
  QspiSim sim;
  DelaySim delay;
  QspiSpi spi;
};

TEST(QspiBaud, SckNeverExceedsTheRequestAndDlycsRoundsUp) {
  uint8_t b = 0;
  ASSERT_TRUE(qspi_baud_for(k120MHz, 20000000, b));
  EXPECT_EQ(b, 5);  // 120 / 6 = 20 MHz
  EXPECT_EQ(qspi_sck_hz(k120MHz, b), 20000000u);
  ASSERT_TRUE(qspi_baud_for(k48MHz, 20000000, b));
  EXPECT_EQ(b, 2);  // 16 MHz, not 24
  ASSERT_TRUE(qspi_baud_for(k120MHz, 7000000, b));
  EXPECT_EQ(b, 17);  // 6.67 MHz
  EXPECT_LE(qspi_sck_hz(k120MHz, b), 7000000u);
  ASSERT_TRUE(qspi_baud_for(k120MHz, 200000000, b));  // faster than the clock: BAUD 0
  EXPECT_EQ(b, 0);
  EXPECT_FALSE(qspi_baud_for(k120MHz, 400000, b));  // BAUD would be 299
  EXPECT_FALSE(qspi_baud_for(k120MHz, 0, b));
  EXPECT_EQ(qspi_dlycs_for(k120MHz, 100), 12u);
  EXPECT_EQ(qspi_dlycs_for(k48MHz, 100), 5u);  // 4.8 cycles -> 5
  EXPECT_EQ(qspi_dlycs_for(k120MHz, 10000), 255u);
}

TEST(QspiSpi, InitSetsSpiModeLastxferChipSelectAndBaud) {
  Rig r;
  ASSERT_EQ(r.spi.init(pc::kLogFlashSpi), hal::Status::ok);
  const regs::Qspi& s = r.qspi.get();
  // MODE = SPI (bit 0 clear), WDRBT, CSMODE = LASTXFER, DATALEN 8 bits,
  // DLYBCT 0, DLYCS 12 cycles (100 ns at 120 MHz).
  EXPECT_EQ(s.CTRLB, q::kCtrlbWdrbt | (1u << 4) | (12u << 24));
  EXPECT_EQ(s.CTRLB & q::kCtrlbModeMemory, 0u);
  EXPECT_EQ(s.CTRLB & q::kCtrlbDatalenMask, 0u);
  EXPECT_EQ(s.BAUD, 5u << 8);  // mode 0, BAUD 5 = 20 MHz, DLYBS 0
  EXPECT_EQ(s.CTRLA, q::kCtrlaEnable);
  EXPECT_EQ(s.INTENCLR, q::kIntAll);
  EXPECT_EQ(r.spi.clock_hz(), 20000000u);
  EXPECT_EQ(r.sim.resets, 1);
  // CS (and /WP, /HOLD) were driven high before the peripheral was reset.
  EXPECT_TRUE(r.sim.cs_parked_high_at_reset);
  EXPECT_TRUE(r.sim.wp_hold_high_at_reset);

  // Pins: PA08/PA09 (PMUX[4]) and PB10/PB11 (PMUX[5]) on function H (7).
  const regs::PortGroup& a = r.port.port().GROUP[0];
  const regs::PortGroup& b = r.port.port().GROUP[1];
  EXPECT_EQ(a.PMUX[4], 0x77);
  EXPECT_EQ(b.PMUX[5], 0x77);
  EXPECT_EQ(a.PINCFG[8], regs::port::kPincfgPmuxen);                            // DATA0 out
  EXPECT_EQ(a.PINCFG[9], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);  // DATA1 in
  EXPECT_EQ(b.PINCFG[10], regs::port::kPincfgPmuxen);                           // SCK
  EXPECT_EQ(b.PINCFG[11], regs::port::kPincfgPmuxen);                           // CS
  // DATA2/DATA3 stay PORT outputs, high: /WP and /HOLD inactive.
  r.port.step();
  for (const PinId p : {pc::kLogFlashPins.wp, pc::kLogFlashPins.hold}) {
    EXPECT_EQ(a.PINCFG[p.pin] & regs::port::kPincfgPmuxen, 0);
    EXPECT_TRUE(r.port.level(p));
    EXPECT_NE(a.DIR & (1u << p.pin), 0u);
  }
}

TEST(QspiSpi, ModesSetCpolAndCphaIn48MHzFallback) {
  Rig r(k48MHz);
  ASSERT_EQ(r.spi.init(SpiConfig{SpiMode::mode3, 20000000}), hal::Status::ok);
  EXPECT_EQ(r.qspi.get().BAUD, (2u << 8) | q::kBaudCpol | q::kBaudCpha);
  EXPECT_EQ(r.qspi.get().CTRLB >> 24, 5u);
  EXPECT_EQ(r.spi.clock_hz(), 16000000u);
  EXPECT_EQ(QspiSpi::baud_reg_for(SpiMode::mode1, 0), q::kBaudCpha);
  EXPECT_EQ(QspiSpi::baud_reg_for(SpiMode::mode2, 0), q::kBaudCpol);
}

TEST(QspiSpi, JedecIdIsOneFrameByteByByteWithLastxferOnTheLastByte) {
  Rig r;
  ASSERT_EQ(r.spi.init(pc::kLogFlashSpi), hal::Status::ok);
  r.sim.device = [](uint8_t, size_t i) {
    constexpr uint8_t kAnswer[4] = {0xFF, 0xEF, 0x40, 0x14};
    return kAnswer[i % 4];
  };
  const uint8_t tx[4] = {0x9F, 0, 0, 0};
  uint8_t rx[4] = {0xAA, 0xAA, 0xAA, 0xAA};
  ASSERT_EQ(r.spi.transfer(tx, rx, 4), hal::Status::ok);
  EXPECT_EQ(rx[1], 0xEF);
  EXPECT_EQ(rx[2], 0x40);
  EXPECT_EQ(rx[3], 0x14);
  ASSERT_EQ(r.sim.frames.size(), 1u);
  const Frame& f = r.sim.frames[0];
  EXPECT_EQ(f.mosi, (std::vector<uint8_t>{0x9F, 0, 0, 0}));
  EXPECT_EQ(f.lastxfer, (std::vector<bool>{false, false, false, true}));
  EXPECT_TRUE(f.closed);
  EXPECT_FALSE(r.sim.cs_low);
  EXPECT_EQ(f.ctrlb & q::kCtrlbCsmodeMask, 1u << 4);  // LASTXFER mode while it ran

  // Two transactions are two frames; a one-byte command has LASTXFER on it.
  const uint8_t wren = 0x06;
  ASSERT_EQ(r.spi.transfer(&wren, nullptr, 1), hal::Status::ok);
  ASSERT_EQ(r.sim.frames.size(), 2u);
  EXPECT_EQ(r.sim.frames[1].lastxfer, (std::vector<bool>{true}));
  EXPECT_TRUE(r.sim.frames[1].closed);

  // Null tx clocks zeros; a 0-byte transfer clocks nothing.
  ASSERT_EQ(r.spi.transfer(nullptr, nullptr, 3), hal::Status::ok);
  EXPECT_EQ(r.sim.frames.back().mosi, (std::vector<uint8_t>{0, 0, 0}));
  ASSERT_EQ(r.spi.transfer(nullptr, nullptr, 0), hal::Status::ok);
  EXPECT_EQ(r.sim.frames.size(), 3u);
  EXPECT_EQ(r.spi.counters().timeouts, 0u);
}

TEST(QspiSpi, RxcThatNeverSetsTimesOutWithinItsBoundEndsTheFrameAndRecovers) {
  Rig r;
  ASSERT_EQ(r.spi.init(pc::kLogFlashSpi), hal::Status::ok);
  r.sim.rxc_never = true;
  const uint64_t before = r.sim.polls;
  uint8_t buf[4] = {0x9F, 0, 0, 0};
  EXPECT_EQ(r.spi.transfer(buf, buf, 4), hal::Status::timeout);
  // 20 MHz: a character is 0.4 us, rounded to 1; one wait is 4 x 1 + 10 us.
  const uint64_t bound = polls_for_us(4 * 1 + 10);
  EXPECT_GE(r.sim.polls - before, bound);      // it did wait its bound...
  EXPECT_LE(r.sim.polls - before, bound + 2);  // ...and no longer
  EXPECT_EQ(r.spi.counters().timeouts, 1u);
  // The frame was ended: LASTXFER written after the stuck first character.
  EXPECT_NE(r.qspi.get().CTRLA & q::kCtrlaLastxfer, 0u);
  ASSERT_EQ(r.sim.frames.size(), 1u);
  EXPECT_EQ(r.sim.frames[0].mosi.size(), 1u);
  EXPECT_FALSE(r.spi.ready());

  // The next transaction resets and reconfigures the QSPI first, then works.
  r.sim.rxc_never = false;
  r.sim.device = [](uint8_t, size_t i) { return static_cast<uint8_t>(0x10 + i); };
  uint8_t rx[2] = {};
  const uint8_t tx[2] = {0x05, 0x00};
  ASSERT_EQ(r.spi.transfer(tx, rx, 2), hal::Status::ok);
  EXPECT_EQ(rx[1], 0x11);
  EXPECT_EQ(r.sim.resets, 2);
  EXPECT_EQ(r.spi.counters().resets, 1u);
  EXPECT_EQ(r.qspi.get().CTRLB, QspiSpi::ctrlb_for(k120MHz));
  EXPECT_EQ(r.qspi.get().BAUD, 5u << 8);
  EXPECT_TRUE(r.sim.frames.back().closed);
  EXPECT_EQ(r.sim.frames.back().mosi, (std::vector<uint8_t>{0x05, 0x00}));
}

TEST(QspiSpi, ResetOrEnableThatNeverCompletesIsATimeoutWithinItsBound) {
  for (const bool reset_stuck : {true, false}) {
    Rig r;
    r.sim.reset_stuck = reset_stuck;
    r.sim.enable_stuck = !reset_stuck;
    EXPECT_EQ(r.spi.init(pc::kLogFlashSpi), hal::Status::timeout);
    EXPECT_LE(r.sim.polls, uint64_t{kIoSyncPolls} * 2 + 2);
    EXPECT_FALSE(r.spi.ready());
    // Pins stay PORT pins: CS is never handed to a peripheral that is not up.
    EXPECT_EQ(r.port.port().GROUP[1].PINCFG[11] & regs::port::kPincfgPmuxen, 0);
    // A later transfer retries the bring-up and reports the same.
    uint8_t b = 0;
    EXPECT_EQ(r.spi.transfer(&b, &b, 1), hal::Status::timeout);
  }
}

TEST(QspiSpi, RefusesMissingPinsAndUnreachableClocks) {
  RegBlock<regs::Qspi> regs;
  PortSim port;
  DelaySim delay(&port);
  QspiPins bad = pc::kLogFlashPins;
  bad.cs = kNoPin;
  QspiSpi no_cs(regs.get(), port.port(), bad, k120MHz, delay.hook());
  EXPECT_EQ(no_cs.init(pc::kLogFlashSpi), hal::Status::invalid_argument);
  uint8_t b = 0;
  EXPECT_EQ(no_cs.transfer(&b, &b, 1), hal::Status::io_error);  // never initialised
  EXPECT_EQ(no_cs.poll(&b, &b, 1, 0, 1, 0, 1, 10), hal::Status::io_error);
  QspiSpi slow(regs.get(), port.port(), pc::kLogFlashPins, k120MHz, delay.hook());
  EXPECT_EQ(slow.init(SpiConfig{SpiMode::mode0, 100000}), hal::Status::invalid_argument);
  EXPECT_EQ(regs.get().CTRLA, 0u);  // nothing written to the peripheral
}

TEST(QspiSpi, PollRepeatsUntilTheStatusMatchesAndIsBounded) {
  Rig r;
  ASSERT_EQ(r.spi.init(pc::kLogFlashSpi), hal::Status::ok);
  int busy = 3;
  r.sim.device = [&busy](uint8_t, size_t i) -> uint8_t {
    if (i == 0) return 0xFF;
    return busy-- > 0 ? 0x03 : 0x00;
  };
  const uint8_t tx[2] = {0x05, 0x00};
  uint8_t rx[2] = {};
  ASSERT_EQ(r.spi.poll(tx, rx, 2, 1, 0x01, 0x00, 50, 5000), hal::Status::ok);
  EXPECT_EQ(r.sim.frames.size(), 4u);  // three busy answers, then idle
  EXPECT_EQ(r.delay.total_us(), 150u);

  r.sim.frames.clear();
  busy = 1000000;
  EXPECT_EQ(r.spi.poll(tx, rx, 2, 1, 0x01, 0x00, 50, 1000), hal::Status::timeout);
  EXPECT_LE(r.delay.total_us(), 150u + 1000u);
  EXPECT_LE(r.sim.frames.size(), 21u);  // 1 ms of 50 us pauses (plus the frames' own time)
  EXPECT_EQ(r.spi.poll(tx, nullptr, 2, 1, 1, 0, 50, 1000), hal::Status::invalid_argument);
  EXPECT_EQ(r.spi.poll(tx, rx, 2, 2, 1, 0, 50, 1000), hal::Status::invalid_argument);
}

// The flight-log flash as board.cpp composes it: pycubed::kLogFlashWiring on
// the QSPI from the 120 MHz CPU clock. app::Board::log_flash is
// LogFlash::device() when start() is ok, else null.
struct FlashRig {
  FlashRig()
      : sim(qspi.get(), port),
        chip(sim),
        delay(&port),
        flash(qspi.get(), port.port(), pc::kLogFlashWiring, k120MHz, delay.hook(), sim.hook()) {}
  RegBlock<regs::Qspi> qspi;
  PortSim port;
  QspiSim sim;
  W25q80 chip;
  DelaySim delay;
  LogFlash flash;
};

TEST(LogFlash, BoardComposesTheFlashWhenTheProbeAnswers) {
  FlashRig r;
  ASSERT_EQ(r.flash.start(), hal::Status::ok);
  ASSERT_NE(r.flash.device(), nullptr);
  EXPECT_EQ(r.flash.id().packed(), 0xEF4014u);
  EXPECT_TRUE(r.flash.expected_id_seen());
  EXPECT_EQ(r.flash.size(), 1u << 20);
  // The probe: release from power-down, status, JEDEC ID, each its own frame.
  ASSERT_GE(r.sim.frames.size(), 3u);
  EXPECT_EQ(r.sim.frames.front().mosi, (std::vector<uint8_t>{0xAB}));
  EXPECT_EQ(r.sim.frames.back().mosi, (std::vector<uint8_t>{0x9F, 0, 0, 0}));
  for (const Frame& f : r.sim.frames) EXPECT_TRUE(f.closed);

  // The firmware's SpiNor (as the App's FlightLog builds it) runs unchanged
  // on the device: W25Q80DV geometry, erase, program across a page, read.
  drivers::SpiNor nor(*r.flash.device());
  ASSERT_EQ(nor.init(), hal::Status::ok);
  const hal::StorageGeometry g = nor.geometry();
  EXPECT_EQ(g.size, 1u << 20);
  EXPECT_EQ(g.page_size, 256u);
  EXPECT_EQ(g.erase_size, 4096u);
  ASSERT_EQ(nor.erase(0x1000), hal::Status::ok);
  uint8_t data[300];
  for (size_t i = 0; i < sizeof(data); ++i) data[i] = static_cast<uint8_t>(i * 7 + 1);
  ASSERT_EQ(nor.program(0x10F0, data, sizeof(data)), hal::Status::ok);  // crosses 0x1100
  EXPECT_EQ(r.chip.programs, 3);                                        // 16 + 256 + 28 bytes
  uint8_t back[300] = {};
  ASSERT_EQ(nor.read(0x10F0, back, sizeof(back)), hal::Status::ok);
  EXPECT_EQ(0, std::memcmp(back, data, sizeof(data)));
  EXPECT_EQ(r.chip.at(0x10F0), data[0]);
  EXPECT_EQ(nor.program(0x10F0, data + 1, 1), hal::Status::not_erased);  // 0 -> 1 refused
  EXPECT_EQ(nor.counters().timeouts, 0u);
  EXPECT_EQ(r.flash.qspi().counters().timeouts, 0u);
}

TEST(LogFlash, NoFlashAnsweringLeavesTheBoardWithoutALogFlash) {
  FlashRig r;
  r.chip.absent = true;  // MISO reads 0xFF
  EXPECT_EQ(r.flash.start(), hal::Status::no_device);
  EXPECT_EQ(r.flash.device(), nullptr);
  EXPECT_FALSE(r.flash.expected_id_seen());
  // Bounded: SpiNor's wake wait (10 ms) in 50 us pauses.
  EXPECT_LE(r.delay.total_us(), drivers::SpiNorLimits{}.wake_timeout_us);
}

TEST(LogFlash, AQspiThatNeverComesUpIsReportedAndNotComposed) {
  FlashRig r;
  r.sim.enable_stuck = true;
  EXPECT_EQ(r.flash.start(), hal::Status::timeout);
  EXPECT_EQ(r.flash.device(), nullptr);
}

TEST(LogFlash, AnotherW25qIsKeptAndSizedFromItsId) {
  FlashRig r;
  r.chip.id[2] = 0x15;  // a W25Q16 (2 MiB) fitted instead
  ASSERT_EQ(r.flash.start(), hal::Status::ok);
  EXPECT_NE(r.flash.device(), nullptr);
  EXPECT_FALSE(r.flash.expected_id_seen());
  EXPECT_EQ(r.flash.size(), 2u << 20);
}

}  // namespace
}  // namespace swarmsat::bsp
