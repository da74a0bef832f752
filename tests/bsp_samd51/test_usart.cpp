// SercomUsart against a RAM SERCOM: the test plays the IRQs by setting the
// flags and calling the handlers as the NVIC would.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bsp_samd51/drivers/pins_pycubed.hpp"
#include "bsp_samd51/drivers/sercom_usart.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::PollCounter;
using test::PortSim;
using test::RegBlock;
namespace usart = regs::usart;

constexpr uint32_t k48MHz = 48000000;
constexpr hal::EventMask kGpsRx = 1u << 2;

struct Rig {
  Rig() : uart(sercom.get(), port.port(), pycubed::kGpsPins, k48MHz,
               EventSink{[](void* ctx, hal::EventMask e) { *static_cast<hal::EventMask*>(ctx) |= e; }, &raised},
               kGpsRx) {}
  RegBlock<regs::Sercom> sercom;
  PortSim port;
  hal::EventMask raised = 0;
  SercomUsart uart;

  regs::SercomUsart& r() { return sercom.get().usart; }
  // One received character as the hardware presents it.
  void receive(uint8_t byte, uint16_t status = 0) {
    test::usart_receive(r(), byte, status, [this] { uart.on_rx_interrupt(); });
  }
  // Runs the DRE handler until it disables itself; returns what it sent.
  std::string drain() {
    const std::vector<uint8_t> sent = test::usart_transmit(r(), [this] { uart.on_tx_interrupt(); });
    return std::string(sent.begin(), sent.end());
  }
};

TEST(UsartBaud, ArithmeticSixteenTimesOversampling) {
  uint16_t b = 0;
  ASSERT_TRUE(usart_baud_for(k48MHz, 9600, b));
  EXPECT_EQ(b, 65326);
  ASSERT_TRUE(usart_baud_for(k48MHz, 38400, b));
  EXPECT_EQ(b, 64697);
  ASSERT_TRUE(usart_baud_for(k48MHz, 115200, b));
  EXPECT_EQ(b, 63019);
  ASSERT_TRUE(usart_baud_for(120000000, 9600, b));
  EXPECT_EQ(b, 65452);
  ASSERT_TRUE(usart_baud_for(12000000, 9600, b));
  EXPECT_EQ(b, 64697);
  // The rate the value gives back is within 0.25% of 9600 at 48 MHz (one
  // BAUD step is 46 Hz there; a UART tolerates about 2%).
  ASSERT_TRUE(usart_baud_for(k48MHz, 9600, b));
  const double actual = 48e6 / 16.0 * (1.0 - b / 65536.0);
  EXPECT_NEAR(actual, 9600.0, 24.0);
  EXPECT_FALSE(usart_baud_for(k48MHz, 0, b));
  EXPECT_FALSE(usart_baud_for(k48MHz, 3000000, b));  // f_ref / 16
}

TEST(Usart, InitWritesFramePadsBaudAndInterrupts) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  // MODE 1 (internal clock), RUNSTDBY, TXPO 0, RXPO 1, FORM 0, LSB first, enabled.
  EXPECT_EQ(rig.r().CTRLA, (1u << 2) | (1u << 7) | (1u << 20) | (1u << 30) | regs::sercom::kCtrlaEnable);
  EXPECT_EQ(rig.r().CTRLB, usart::kCtrlbTxen | usart::kCtrlbRxen);  // 8 bits, 1 stop
  EXPECT_EQ(rig.r().BAUD, 65326);
  EXPECT_EQ(rig.r().INTENSET, usart::kIntRxc | usart::kIntError);
  const regs::PortGroup& b = rig.port.port().GROUP[1];
  EXPECT_EQ(b.PMUX[1], 0x33);  // PB02, PB03: function D
  EXPECT_EQ(b.PINCFG[2], regs::port::kPincfgPmuxen);
  EXPECT_EQ(b.PINCFG[3], regs::port::kPincfgPmuxen | regs::port::kPincfgInen);

  Rig awake;
  ASSERT_EQ(awake.uart.init(9600, false), hal::Status::ok);
  EXPECT_EQ(awake.r().CTRLA & regs::sercom::kCtrlaRunstdby, 0u);
}

TEST(Usart, StuckSyncIsATimeoutWithinItsBound) {
  RegBlock<regs::Sercom> sercom;
  PortSim port;
  PollCounter polls;
  SercomUsart uart(sercom.get(), port.port(), pycubed::kGpsPins, k48MHz, EventSink{}, kGpsRx, polls.hook());
  test::hw_set(sercom.get().usart.SYNCBUSY, usart::kSyncbusyCtrlb);
  EXPECT_EQ(uart.init(9600, true), hal::Status::timeout);
  EXPECT_LE(polls.polls(), kIoSyncPolls);
  const uint8_t b = 'x';
  EXPECT_EQ(uart.write(&b, 1), hal::Status::io_error);
}

TEST(Usart, ReceivedBytesLandInTheRingAndRaiseTheEvent) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  EXPECT_EQ(rig.uart.rx_event(), kGpsRx);
  for (const char c : std::string("$GPGGA")) rig.receive(static_cast<uint8_t>(c));
  EXPECT_EQ(rig.raised, kGpsRx);
  uint8_t out[16] = {};
  ASSERT_EQ(rig.uart.read(out, 4), 4u);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out), 4), "$GPG");
  ASSERT_EQ(rig.uart.read(out, sizeof out), 2u);
  EXPECT_EQ(rig.uart.read(out, sizeof out), 0u);
  EXPECT_EQ(rig.uart.rx_overruns(), 0u);

  rig.raised = 0;
  rig.r().INTFLAG = 0;
  rig.uart.on_rx_interrupt();  // nothing arrived: no event
  EXPECT_EQ(rig.raised, 0u);
}

TEST(Usart, FullRingCountsOverrunsAndKeepsTheOldestBytes) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  for (size_t i = 0; i < SercomUsart::kRxCapacity + 3; ++i) rig.receive(static_cast<uint8_t>(i));
  EXPECT_EQ(rig.uart.ring_overruns(), 3u);
  EXPECT_EQ(rig.uart.rx_overruns(), 3u);
  std::vector<uint8_t> out(SercomUsart::kRxCapacity + 8);
  ASSERT_EQ(rig.uart.read(out.data(), out.size()), SercomUsart::kRxCapacity);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[SercomUsart::kRxCapacity - 1], static_cast<uint8_t>(SercomUsart::kRxCapacity - 1));
}

TEST(Usart, HardwareOverflowIsCountedAndCleared) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  rig.r().DATA = 'A';
  rig.r().STATUS = usart::kStatusBufovf;
  rig.r().INTFLAG = usart::kIntRxc | usart::kIntError;
  rig.uart.on_rx_interrupt();
  EXPECT_EQ(rig.r().STATUS, usart::kStatusBufovf);  // the write-1-to-clear value
  EXPECT_EQ(rig.r().INTFLAG, usart::kIntError);  // only ERROR is written (RAM keeps the write)
  EXPECT_EQ(rig.uart.hw_overruns(), 1u);
  EXPECT_EQ(rig.uart.rx_overruns(), 1u);
  uint8_t out = 0;
  ASSERT_EQ(rig.uart.read(&out, 1), 1u);  // the byte that did arrive is kept
  EXPECT_EQ(out, 'A');
}

TEST(Usart, FramingErrorDropsTheCharacter) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  rig.receive('B', usart::kStatusFerr);
  rig.receive('C');
  EXPECT_EQ(rig.uart.rx_errors(), 1u);
  uint8_t out[4] = {};
  ASSERT_EQ(rig.uart.read(out, sizeof out), 1u);
  EXPECT_EQ(out[0], 'C');
}

TEST(Usart, WritesQueueAndTheDreHandlerDrainsThem) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  rig.r().INTENSET = 0;
  const std::string msg("\xA0\xA1\x00\x02\x09\x01", 6);  // SkyTraq frame start
  ASSERT_EQ(rig.uart.write(reinterpret_cast<const uint8_t*>(msg.data()), msg.size()), hal::Status::ok);
  EXPECT_EQ(rig.r().INTENSET, usart::kIntDre);  // transmission is interrupt driven
  EXPECT_EQ(rig.drain(), msg);
  EXPECT_EQ(rig.r().INTENCLR, usart::kIntDre);  // and stops itself when empty

  // DRE not set (a spurious entry): nothing is written.
  rig.r().INTFLAG = 0;
  rig.r().DATA = 0x1234;
  rig.uart.on_tx_interrupt();
  EXPECT_EQ(rig.r().DATA, 0x1234u);
}

TEST(Usart, WriteBeyondTheRingIsOverflowAndCounted) {
  Rig rig;
  ASSERT_EQ(rig.uart.init(9600, true), hal::Status::ok);
  std::vector<uint8_t> big(SercomUsart::kTxCapacity + 44, 'x');
  EXPECT_EQ(rig.uart.write(big.data(), big.size()), hal::Status::overflow);
  EXPECT_EQ(rig.uart.tx_dropped(), 44u);
  EXPECT_EQ(rig.drain().size(), SercomUsart::kTxCapacity);
  EXPECT_EQ(rig.uart.write(nullptr, 1), hal::Status::invalid_argument);
  EXPECT_EQ(rig.uart.write(nullptr, 0), hal::Status::ok);
}

}  // namespace
}  // namespace swarmsat::bsp
