// The GPS receiver's UART and power switch as the PyCubed board composes
// them (board.cpp start_gps_enable, start_gps_uart): SERCOM5's bus and core
// clocks, USART frame, baud, pads and NVIC lines written into RAM register
// blocks; bytes received in the interrupt handler landing in the ring and
// raising the board's GPS bit (the host board's value); the firmware's own
// GPS driver reading a fix and sending a command through it; and standby held
// off while EN_GPS is high.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bsp_samd51/board.hpp"
#include "bsp_samd51/drivers/gps_receiver.hpp"
#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "firmware/drivers/gps/gps_driver.hpp"
#include "hal/wire/board_map.hpp"
#include "tests/bsp_samd51/io_sim.hpp"
#include "tests/unit/support/gps_frames.hpp"

namespace swarmsat::bsp {
namespace {

using test::PortSim;
using test::RegBlock;
namespace pc = pycubed;
namespace usart = regs::usart;
namespace sercom = regs::sercom;
namespace frames = swarmsat::test;  // the GPS tests' frame builders (tests/unit/support)

// The flight board raises the bits the host board does, so the App composes alike.
static_assert(kEventGpsRx == hal::wire::board::kEventGpsRx);
static_assert(kEventGpsRx == (1u << 2));
static_assert(kEventUhfDio0 == hal::wire::board::kEventUhfDio0);
static_assert(kEventConsoleRx == hal::wire::board::kEventConsoleRx);

constexpr uint32_t kGpsPriority = 6;  // board.cpp kPriorityGpsUart

struct GpsRig {
  GpsRig()
      : gps(sercom_block.get(), port.port(), pc::kGpsWiring, kDfllHz,
            EventSink{[](void* ctx, hal::EventMask e) { *static_cast<hal::EventMask*>(ctx) |= e; }, &raised},
            kEventGpsRx) {}

  hal::Status start() {
    return gps.start(GpsUartClocking{mclk.get(), gclk.get(), kGen48MHz, nvic.get(), kGpsPriority});
  }
  regs::SercomUsart& r() { return sercom_block.get().usart; }
  // One character as the SERCOM presents it, then the vector the NVIC takes
  // for it (SERCOM5_2 for RXC, SERCOM5_3 for ERROR: both the same body).
  void receive(uint8_t byte, uint16_t status = 0) {
    test::usart_receive(r(), byte, status, [this] { gps.on_rx_interrupt(); });
  }
  void receive(const frames::GpsBytes& bytes) {
    for (const uint8_t b : bytes) receive(b);
  }
  // SERCOM5_0 (DRE) until the handler switches DRE off; what it sent.
  frames::GpsBytes transmit() {
    return test::usart_transmit(r(), [this] { gps.on_dre_interrupt(); });
  }

  RegBlock<regs::Sercom> sercom_block;
  RegBlock<regs::Mclk> mclk;
  RegBlock<regs::Gclk> gclk;
  RegBlock<regs::Nvic> nvic;
  PortSim port;
  hal::EventMask raised = 0;
  GpsUart gps;
};

TEST(GpsUart, Sercom5GetsItsBusClockAndGclk1) {
  GpsRig rig;
  rig.mclk.get().APBDMASK = 1u << 7;  // ADC0, switched on earlier in the boot
  ASSERT_EQ(rig.start(), hal::Status::ok);
  EXPECT_EQ(rig.mclk.get().APBDMASK, (1u << 7) | (1u << 1));  // SERCOM5 is APBD bit 1; the rest kept
  EXPECT_EQ(rig.mclk.get().APBAMASK, 0u);
  EXPECT_EQ(rig.mclk.get().APBBMASK, 0u);
  EXPECT_EQ(rig.mclk.get().APBCMASK, 0u);
  // GCLK_SERCOM5_CORE is peripheral channel 35: generator 1 (48 MHz), CHEN.
  EXPECT_EQ(rig.gclk.get().PCHCTRL[35], 1u | regs::gclk::kPchctrlChen);
  for (uint32_t ch = 0; ch < 48; ++ch) {
    if (ch != 35) {
      EXPECT_EQ(rig.gclk.get().PCHCTRL[ch], 0u) << "channel " << ch;
    }
  }
  EXPECT_EQ(rig.gclk.get().PCHCTRL[regs::kGclkSercomSlow], 0u);  // no SLOW clock for a USART
}

TEST(GpsUart, UsartFrameIs8N1At9600LsbFirstOnPad0TxPad1Rx) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  const uint32_t ctrla = rig.r().CTRLA;
  EXPECT_EQ((ctrla >> 2) & 0x7u, 1u);             // MODE 1: USART with internal clock
  EXPECT_EQ((ctrla >> 16) & 0x3u, 0u);            // TXPO 0: TX on PAD0 (PB02)
  EXPECT_EQ((ctrla >> 20) & 0x3u, 1u);            // RXPO 1: RX on PAD1 (PB03)
  EXPECT_EQ((ctrla >> 30) & 0x1u, 1u);            // DORD 1: LSB first, as a UART frame
  EXPECT_EQ((ctrla >> 13) & 0x7u, 0u);            // SAMPR 0: 16x arithmetic
  EXPECT_EQ((ctrla >> 24) & 0xFu, 0u);            // FORM 0: no parity
  EXPECT_EQ(ctrla & usart::kCtrlaCmodeSync, 0u);  // asynchronous
  EXPECT_EQ(ctrla & sercom::kCtrlaRunstdby, 0u);  // never asked to run in standby (standby is held off)
  EXPECT_NE(ctrla & sercom::kCtrlaEnable, 0u);
  EXPECT_EQ(ctrla, (1u << 2) | (1u << 20) | (1u << 30) | sercom::kCtrlaEnable);
  EXPECT_EQ(rig.r().CTRLB, usart::kCtrlbTxen | usart::kCtrlbRxen);  // CHSIZE 0 (8 bits), SBMODE 0 (1 stop)
  EXPECT_EQ(rig.r().INTENSET, usart::kIntRxc | usart::kIntError);   // DRE only while sending
}

TEST(GpsUart, BaudIs65326From48MHz) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  // BAUD = 65536 (1 - 16 * 9600 / 48 MHz) = 65326.3 -> 65326.
  EXPECT_EQ(rig.r().BAUD, 65326);
  const double actual = kDfllHz / 16.0 * (1.0 - rig.r().BAUD / 65536.0);
  EXPECT_NEAR(actual, 9600.0, 9600.0 * 0.0025);
}

TEST(GpsUart, Pb02AndPb03AreOnMuxD) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  const regs::PortGroup& b = rig.port.port().GROUP[1];
  EXPECT_EQ(b.PMUX[1], 0x33);                         // PMUX[1] holds PB02 (low nibble) and PB03 (high): D = 3
  EXPECT_EQ(b.PINCFG[2], regs::port::kPincfgPmuxen);  // TX: peripheral
  EXPECT_EQ(b.PINCFG[3], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);  // RX: and its input
  EXPECT_EQ(b.PINCFG[1], 0u);                                                   // EN_GPS (PB01) is not this driver's
  const regs::PortGroup& a = rig.port.port().GROUP[0];
  for (int i = 0; i < 16; ++i) EXPECT_EQ(a.PMUX[i], 0u);
}

TEST(GpsUart, NvicLinesForDreRxcAndErrorAtTheBoardsPriority) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  const regs::Nvic& n = rig.nvic.get();
  // IRQ 66 (SERCOM5_0, DRE), 68 (_2, RXC), 69 (_3, ERROR) in word 2; not 67 (_1, TXC).
  EXPECT_EQ(n.ISER[2], (1u << 2) | (1u << 4) | (1u << 5));
  EXPECT_EQ(n.ICPR[2], (1u << 2) | (1u << 4) | (1u << 5));  // stale pending state cleared
  for (uint32_t w = 0; w < 8; ++w) {
    if (w != 2) {
      EXPECT_EQ(n.ISER[w], 0u) << "word " << w;
    }
  }
  EXPECT_EQ(n.IPR[66], regs::nvic::priority_byte(kGpsPriority));
  EXPECT_EQ(n.IPR[67], 0u);
  EXPECT_EQ(n.IPR[68], regs::nvic::priority_byte(kGpsPriority));
  EXPECT_EQ(n.IPR[69], regs::nvic::priority_byte(kGpsPriority));
  EXPECT_EQ(regs::nvic::priority_byte(kGpsPriority), 0xC0);
}

TEST(GpsUart, NvicEnableAllWritesEachWordOnceAcrossABoundary) {
  RegBlock<regs::Nvic> nvic;
  const uint32_t sercom4[] = {62, 63, 64, 65, 200};  // words 1 and 2; 200 is no interrupt
  regs::nvic_enable_all(nvic.get(), sercom4, 5, 7);
  EXPECT_EQ(nvic.get().ISER[1], (1u << 30) | (1u << 31));
  EXPECT_EQ(nvic.get().ISER[2], (1u << 0) | (1u << 1));
  EXPECT_EQ(nvic.get().ICPR[1], (1u << 30) | (1u << 31));
  EXPECT_EQ(nvic.get().ICPR[2], (1u << 0) | (1u << 1));
  for (uint32_t irq = 62; irq <= 65; ++irq) EXPECT_EQ(nvic.get().IPR[irq], 0xE0) << irq;
  EXPECT_EQ(nvic.get().ISER[6], 0u);
}

TEST(GpsUart, ReceivedBytesLandInTheRingAndRaiseTheGpsBit) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  EXPECT_EQ(rig.gps.uart().rx_event(), hal::wire::board::kEventGpsRx);
  EXPECT_EQ(rig.raised, 0u);
  rig.receive(frames::bytes("$GPGGA"));
  EXPECT_EQ(rig.raised, kEventGpsRx);  // exactly the GPS bit
  uint8_t out[16] = {};
  ASSERT_EQ(rig.gps.uart().read(out, sizeof out), 6u);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out), 6), "$GPGGA");
  EXPECT_EQ(rig.gps.uart().read(out, sizeof out), 0u);  // empty: returns at once
  EXPECT_EQ(rig.gps.uart().rx_overruns(), 0u);

  // An entry with nothing received (ERROR only, a framing error) raises nothing.
  rig.raised = 0;
  rig.receive('x', usart::kStatusFerr);
  EXPECT_EQ(rig.raised, 0u);
  EXPECT_EQ(rig.gps.usart().rx_errors(), 1u);
  EXPECT_EQ(rig.gps.uart().read(out, sizeof out), 0u);
}

TEST(GpsUart, OneSecondOfReceiverOutputGivesTheFirmwareAFix) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  // One epoch in NMEA and in binary (0xA8): what the nav task drains each second.
  frames::NavFields nav;
  const frames::GpsBytes epoch = frames::cat({frames::bytes(frames::nmea_epoch()), frames::nav_frame(nav)});
  ASSERT_GT(epoch.size(), 300u);
  ASSERT_LT(epoch.size(), SercomUsart::kRxCapacity);
  rig.receive(epoch);
  EXPECT_EQ(rig.raised, kEventGpsRx);

  drivers::GpsDriver driver(rig.gps.uart());
  EXPECT_GE(driver.poll(1000000), 1u);
  const drivers::GpsFix& fix = driver.last_fix();
  int32_t ecef[3];
  nav.ecef(ecef);
  EXPECT_TRUE(fix.has_ecef);
  EXPECT_EQ(fix.ecef_cm[0], ecef[0]);
  EXPECT_EQ(fix.ecef_cm[1], ecef[1]);
  EXPECT_EQ(fix.ecef_cm[2], ecef[2]);
  EXPECT_EQ(fix.gps_week, nav.week);
  EXPECT_EQ(rig.gps.uart().rx_overruns(), 0u);
  EXPECT_EQ(driver.parser_counters().sentences, 4u);  // GGA, GSA, GSV, RMC
  EXPECT_EQ(driver.parser_counters().binary_frames, 1u);
  EXPECT_EQ(driver.parser_counters().total_rejected(), 0u);
  EXPECT_EQ(driver.parser_counters().garbage_bytes, 0u);
}

TEST(GpsUart, ASecondAtFullLineRateFitsAndOverflowIsCountedNotWaitedOn) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  // 9600 baud 8N1 is 960 characters a second: all of them fit between two drains.
  for (int i = 0; i < 960; ++i) rig.receive(static_cast<uint8_t>(i));
  EXPECT_EQ(rig.gps.uart().rx_overruns(), 0u);
  // A reader that stays away longer loses the newest bytes, counted.
  for (size_t i = 960; i < SercomUsart::kRxCapacity + 40; ++i) rig.receive(static_cast<uint8_t>(i));
  EXPECT_EQ(rig.gps.uart().rx_overruns(), 40u);
  // The hardware's own overflow (a handler entered too late) counts too.
  rig.receive('!', usart::kStatusBufovf);
  EXPECT_EQ(rig.gps.usart().hw_overruns(), 1u);
  EXPECT_EQ(rig.gps.uart().rx_overruns(), 42u);  // and '!' found the ring full
  std::vector<uint8_t> out(SercomUsart::kRxCapacity + 64);
  ASSERT_EQ(rig.gps.uart().read(out.data(), out.size()), SercomUsart::kRxCapacity);
  EXPECT_EQ(out[0], 0);  // the oldest bytes kept, in order
  EXPECT_EQ(out[959], static_cast<uint8_t>(959));
}

TEST(GpsUart, CommandsGoOutThroughTheDreInterruptAndTransmitIsBounded) {
  GpsRig rig;
  ASSERT_EQ(rig.start(), hal::Status::ok);
  drivers::GpsDriver driver(rig.gps.uart());
  ASSERT_EQ(driver.set_message_type(drivers::skytraq::MessageType::binary, drivers::skytraq::Attribute::ram, 0),
            hal::Status::ok);
  EXPECT_EQ(rig.r().INTENSET, usart::kIntDre);  // the write only queued and armed DRE
  const frames::GpsBytes sent = rig.transmit();
  // Message 0x09 (configure message type), binary (2), RAM (0).
  EXPECT_EQ(sent, frames::skytraq_frame({0x09, 0x02, 0x00}));
  EXPECT_EQ(rig.r().INTENCLR, usart::kIntDre);  // DRE off once the ring is empty

  // More than the TX ring holds: the rest is dropped and counted, never waited for.
  std::vector<uint8_t> big(SercomUsart::kTxCapacity + 10, 0x55);
  EXPECT_EQ(rig.gps.uart().write(big.data(), big.size()), hal::Status::overflow);
  EXPECT_EQ(rig.gps.usart().tx_dropped(), 10u);
  EXPECT_EQ(rig.transmit().size(), SercomUsart::kTxCapacity);
}

TEST(GpsUart, AStuckSercomIsATimeoutAndNoInterruptIsEnabled) {
  GpsRig rig;
  test::hw_set(rig.r().SYNCBUSY, sercom::kSyncbusySwrst);  // the reset never completes
  EXPECT_EQ(rig.start(), hal::Status::timeout);
  for (uint32_t w = 0; w < 8; ++w) EXPECT_EQ(rig.nvic.get().ISER[w], 0u);
  const uint8_t b = 'x';
  EXPECT_EQ(rig.gps.uart().write(&b, 1), hal::Status::io_error);
}

TEST(GpsUart, ALockedClockChannelStopsBeforeTheUsart) {
  GpsRig rig;
  rig.gclk.get().PCHCTRL[35] = regs::gclk::kPchctrlWrtlock;
  EXPECT_EQ(rig.start(), hal::Status::not_supported);
  EXPECT_EQ(rig.r().CTRLA, 0u);  // the SERCOM was not touched
  for (uint32_t w = 0; w < 8; ++w) EXPECT_EQ(rig.nvic.get().ISER[w], 0u);
}

// EN_GPS through GpsPowerSwitch: the pin as before (test_gpio.cpp), and the
// board's sleep held out of standby exactly while it is high.
struct PowerRig {
  RegBlock<regs::RtcMode0> rtc;
  RegBlock<regs::Pm> pm;
  RegBlock<regs::Scb> scb;
  RegBlock<regs::TcCount32> tc;
  PortSim port;
  Timebase timebase{tc.get(), kTimebaseGclkHz, CpuOps{}};
  RtcSleep sleep{rtc.get(), pm.get(), scb.get(), timebase, CpuOps{}};
  GpsPowerSwitch power{port.port(), pc::kGpsEnable, DelayUs{}, sleep};
};

TEST(GpsPowerSwitch, StandbyIsHeldOffExactlyWhileTheReceiverIsPowered) {
  PowerRig rig;
  rig.port.set_input(pc::kGpsEnable, true);
  // As board.cpp starts it and the App's boot repeats it.
  rig.power.write(false);
  ASSERT_EQ(rig.power.configure(hal::PinMode::output, hal::Edge::none), hal::Status::ok);
  rig.port.step();
  EXPECT_TRUE(rig.port.driven_low(pc::kGpsEnable));
  EXPECT_FALSE(rig.sleep.standby_held());

  rig.power.write(true);  // nominal mode
  rig.port.step();
  EXPECT_TRUE(rig.port.level(pc::kGpsEnable));
  EXPECT_TRUE(rig.power.read());
  EXPECT_TRUE(rig.sleep.standby_held());

  rig.power.write(true);  // again: still held
  EXPECT_TRUE(rig.sleep.standby_held());

  rig.power.write(false);  // safe mode
  rig.port.step();
  EXPECT_TRUE(rig.port.driven_low(pc::kGpsEnable));
  EXPECT_FALSE(rig.sleep.standby_held());
  EXPECT_EQ(rig.power.edge_event(), 0u);
}

}  // namespace
}  // namespace swarmsat::bsp
