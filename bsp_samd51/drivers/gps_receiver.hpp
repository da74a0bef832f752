// The GPS receiver (SkyTraq S1216, hardware-facts §4) as the PyCubed board
// composes it: its UART on a SERCOM and its power switch EN_GPS, the two
// hal objects app::Board::gps_uart and gps_enable hand to the firmware (as
// WireUart and WireGpioPin do on the host board).
//
// GpsUart::start(), in this order: the SERCOM's bus clock (MCLK APBxMASK)
// and core clock (GCLK PCHCTRL from the generator given), the USART (8N1 at
// the wiring's baud, TX and RX pads to their mux, RXC and ERROR interrupts
// enabled), then its NVIC lines at one priority with stale pending state
// cleared: SERCOMx_0 (DRE) for transmit, SERCOMx_2 (RXC) and SERCOMx_3
// (ERROR) for receive. SERCOMx_1 (TXC) stays disabled: TXC is never enabled
// in the SERCOM, so that vector is never taken (if it were, startup.cpp's
// default handler records it and resets). Received bytes go from the
// interrupt into SercomUsart's bounded ring and raise rx_event through the
// EventSink; nothing here waits on a byte.
//
// Standby: the SERCOM's core clock stops in standby (its generator is not
// kept running there), so a byte arriving then would be lost. GpsPowerSwitch
// therefore holds the board's RtcSleep out of standby from just before EN_GPS
// goes high until just after it goes low: while the receiver is powered the
// core sleeps in IDLE, where the SERCOM keeps its clock and each byte's
// interrupt ends the WFI. The USART is started without RUNSTDBY for the same
// reason (it would need its generator and the DFLL running in standby).
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/drivers/rtc_sleep.hpp"
#include "bsp_samd51/drivers/sercom_usart.hpp"
#include "bsp_samd51/regs/gclk.hpp"
#include "bsp_samd51/regs/mclk.hpp"
#include "bsp_samd51/regs/nvic.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "bsp_samd51/regs/sercom.hpp"
#include "hal/gpio.hpp"
#include "hal/status.hpp"
#include "hal/uart.hpp"

namespace swarmsat::bsp {

struct GpsUartWiring {
  regs::SercomInstance sercom;  // base, GCLK core channel, first IRQ, APB bus and bit
  UsartPins pins;
  uint32_t baud;  // the receiver's rate at power-on
};

// Where the SERCOM's clocks and interrupts come from.
struct GpsUartClocking {
  regs::Mclk& mclk;
  regs::Gclk& gclk;
  uint32_t generator;  // GCLK generator of the core clock; its rate is the constructor's gclk_hz
  regs::Nvic& nvic;
  uint32_t priority;  // 0 (highest) .. 7
};

class GpsUart {
 public:
  GpsUart(regs::Sercom& sercom, regs::Port& port, const GpsUartWiring& wiring, uint32_t gclk_hz, EventSink sink,
          hal::EventMask rx_event, PollHook hook = {})
      : wiring_(wiring), hook_(hook), usart_(sercom, port, wiring.pins, gclk_hz, sink, rx_event, hook) {}
  GpsUart(const GpsUart&) = delete;
  GpsUart& operator=(const GpsUart&) = delete;

  // Clocks, USART, NVIC (above). The first failure is returned and nothing
  // after it is done: no NVIC line is enabled for a USART that did not start.
  hal::Status start(const GpsUartClocking& c);

  hal::Uart& uart() { return usart_; }
  const SercomUsart& usart() const { return usart_; }

  // Vector bodies: SERCOMx_0 -> on_dre_interrupt, SERCOMx_2 and _3 -> on_rx_interrupt.
  void on_dre_interrupt() { usart_.on_tx_interrupt(); }
  void on_rx_interrupt() { usart_.on_rx_interrupt(); }

 private:
  GpsUartWiring wiring_;
  PollHook hook_;
  SercomUsart usart_;
};

// EN_GPS as a hal::GpioPin: the PORT pin, and standby held off while it is
// driven high (above). Everything else is the pin's.
class GpsPowerSwitch final : public hal::GpioPin {
 public:
  GpsPowerSwitch(regs::Port& port, PinId pin, DelayUs delay, RtcSleep& sleep) : pin_(port, pin, delay), sleep_(sleep) {}

  hal::Status configure(hal::PinMode mode, hal::Edge edge) override { return pin_.configure(mode, edge); }
  void write(bool on) override;
  bool read() override { return pin_.read(); }
  hal::Status wait_level(bool level, uint32_t timeout_us) override { return pin_.wait_level(level, timeout_us); }
  hal::EventMask edge_event() const override { return pin_.edge_event(); }

 private:
  PortGpio pin_;
  RtcSleep& sleep_;
};

}  // namespace swarmsat::bsp
