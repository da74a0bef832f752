// The UHF radio (an SX1276-family RFM9x, PyCubed "radio 1") as the three hal
// objects app::UhfRadioPins hands to the firmware's SX1276 driver: its SPI
// device on the shared SERCOM bus, its NRESET line and its DIO0 line.
//
// DIO0 is a PORT pin whose edges come from its EIC line: when the driver
// configures it (input, rising edge) the pin goes to the EIC (mux A) and the
// line raises `dio0_event` through the Eic's EventSink, the bit the App's
// radio task waits on (as WireGpioPin's edge event does on the host). The
// board enables the line's NVIC entry (EIC_n) and routes it to the Eic.
//
// init() only prepares what the driver does not: the radios' power switch
// (if wired) with its power-up wait, and the chip select (high, then driven).
// NRESET and DIO0 are configured by the driver (Sx1276::init): reset pulse,
// then DIO0 as a rising-edge input.
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "hal/gpio.hpp"
#include "hal/spi.hpp"

namespace swarmsat::bsp {

struct UhfRadioWiring {
  PinId cs;
  PinId reset;
  PinId dio0;
  uint8_t dio0_extint;     // the EIC line of the dio0 pin
  SpiConfig spi;           // mode and the fastest clock the radio allows
  PinId power_enable = kNoPin;  // a load switch for the radio's supply, if any
  bool power_on_level = true;   // the level that powers it
  uint32_t power_up_us = 0;     // wait after switching it on
};

class UhfRadio {
 public:
  // `delay` paces the pins' wait_level, the device's poll and the power-up
  // wait: a real microsecond delay on the board.
  UhfRadio(SercomSpiBus& bus, regs::Port& port, Eic& eic, const UhfRadioWiring& wiring,
           hal::EventMask dio0_event, DelayUs delay)
      : wiring_(wiring),
        port_(port),
        delay_(delay),
        cs_(port, wiring.cs, delay),
        reset_(port, wiring.reset, delay),
        dio0_(port, wiring.dio0, delay, EdgeLine{&eic, wiring.dio0_extint, dio0_event, false}),
        device_(bus, cs_, wiring.spi, delay) {}
  UhfRadio(const UhfRadio&) = delete;
  UhfRadio& operator=(const UhfRadio&) = delete;

  // Power switch on (then power_up_us), chip select high and driven. The bus
  // itself is started by its owner. invalid_argument for a pin the chip does
  // not have (nothing is driven for it), or a dio0 without an EIC line.
  hal::Status init();

  hal::SpiDevice& spi() { return device_; }
  hal::GpioPin& reset() { return reset_; }
  hal::GpioPin& dio0() { return dio0_; }

 private:
  UhfRadioWiring wiring_;
  regs::Port& port_;
  DelayUs delay_;
  PortGpio cs_;
  PortGpio reset_;
  PortGpio dio0_;
  SercomSpiDevice device_;
};

}  // namespace swarmsat::bsp
