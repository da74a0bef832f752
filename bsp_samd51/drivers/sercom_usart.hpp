// SERCOM USART (hal::Uart), 8N1, interrupt driven both ways, for the GPS at
// 9600 baud. The board routes the SERCOM's IRQ lines here:
//   SERCOMx_0 (DRE)            -> on_tx_interrupt()
//   SERCOMx_2 (RXC), _3 (ERROR) -> on_rx_interrupt()
// Each handler moves at most one byte per entry: the flags are level
// interrupts, so the NVIC re-enters while more are waiting.
// write() never blocks: it queues into the TX ring and enables DRE; what does
// not fit is dropped, counted and reported as overflow. Received bytes go to
// the RX ring and raise rx_event() through the EventSink; a full ring and the
// hardware's BUFOVF both count as overruns.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/drivers/sercom_byte_ring.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/sercom.hpp"
#include "hal/uart.hpp"

namespace swarmsat::bsp {

// TXPO/RXPO pick the pads (hardware-facts §6.4): TXPO 0 = TX on PAD0,
// RXPO n = RX on PADn.
struct UsartPins {
  PinId tx;
  PinId rx;
  PortFunction function;
  uint8_t txpo;
  uint8_t rxpo;
};

// Arithmetic 16x oversampling: BAUD = 65536 (1 - 16 f_baud / f_ref), rounded
// to nearest. False when f_baud is 0 or above f_ref / 16.
constexpr bool usart_baud_for(uint32_t ref_hz, uint32_t baud_hz, uint16_t& out) {
  if (ref_hz == 0 || baud_hz == 0 || 16ull * baud_hz >= ref_hz) return false;
  const uint64_t scaled = 65536ull * 16ull * baud_hz;
  const uint64_t sub = (scaled + ref_hz / 2) / ref_hz;
  out = static_cast<uint16_t>(65536ull - sub);
  return true;
}

class SercomUsart final : public hal::Uart {
 public:
  // 1 KiB is one second of 9600 baud at full line rate (960 B/s): the GPS's
  // reader (the nav task) drains it once a second, and the receiver's 1 Hz
  // output (100-300 B in binary, a few hundred in NMEA) leaves room for a
  // late run.
  static constexpr size_t kRxCapacity = 1024;
  static constexpr size_t kTxCapacity = 256;  // receiver configuration messages

  SercomUsart(regs::Sercom& regs, regs::Port& port, UsartPins pins, uint32_t ref_hz,
              EventSink sink, hal::EventMask rx_event, PollHook hook = {})
      : regs_(regs.usart), port_(port), pins_(pins), ref_hz_(ref_hz), sink_(sink),
        rx_event_(rx_event), hook_(hook) {}
  SercomUsart(const SercomUsart&) = delete;
  SercomUsart& operator=(const SercomUsart&) = delete;

  // run_in_standby keeps receiving in standby sleep (then the GCLK feeding
  // this SERCOM must run in standby too).
  hal::Status init(uint32_t baud_hz, bool run_in_standby);

  hal::Status write(const uint8_t* data, size_t len) override;
  size_t read(uint8_t* out, size_t cap) override;
  uint32_t rx_overruns() const override { return ring_overruns_ + hw_overruns_; }
  hal::EventMask rx_event() const override { return rx_event_; }

  void on_rx_interrupt();
  void on_tx_interrupt();

  uint32_t hw_overruns() const { return hw_overruns_; }      // STATUS.BUFOVF seen
  uint32_t ring_overruns() const { return ring_overruns_; }  // bytes lost to a full ring
  uint32_t rx_errors() const { return rx_errors_; }          // framing/parity, byte dropped
  uint32_t tx_dropped() const { return tx_dropped_; }

 private:
  regs::SercomUsart& regs_;
  regs::Port& port_;
  UsartPins pins_;
  uint32_t ref_hz_;
  EventSink sink_;
  hal::EventMask rx_event_;
  PollHook hook_;
  bool ready_ = false;
  ByteRing<kRxCapacity> rx_;
  ByteRing<kTxCapacity> tx_;
  volatile uint32_t hw_overruns_ = 0;
  volatile uint32_t ring_overruns_ = 0;
  volatile uint32_t rx_errors_ = 0;
  uint32_t tx_dropped_ = 0;
};

}  // namespace swarmsat::bsp
