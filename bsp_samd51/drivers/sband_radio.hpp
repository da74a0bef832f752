// The S-band radio (an SX1280, PyCubed "radio 2") as the four hal objects
// app::SbandRadioPins hands to the firmware's SX1280 driver: its SPI device
// on the shared SERCOM bus, its NRESET line, its BUSY line and its DIO1 line.
//
// DIO1 is a PORT pin whose edges come from its EIC line: when the driver
// configures it (input, rising edge) the pin goes to the EIC (mux A) and the
// line raises `dio1_event` through the Eic's EventSink, the bit the App's
// S-band task waits on (as WireGpioPin's edge event does on the host). The
// board enables the line's NVIC entry (EIC_n) and routes it to the Eic.
//
// BUSY is a plain input without an EIC line: the driver waits for it with
// GpioPin::wait_level, which PortGpio bounds by its timeout (it looks at the
// pin every PortGpio::kLevelPollUs through `delay`, and returns `timeout`
// once the delays have added up to the bound).
//
// init() only prepares what the driver does not: the radios' power switch
// (if wired; on PyCubed the one EN_RF radio 1 also drives) with its power-up
// wait, and the chip select (high, then driven). NRESET, BUSY and DIO1 are
// configured by the driver (Sx1280::init): NRESET an output, BUSY an input,
// DIO1 a rising-edge input, then the reset pulse.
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

struct SbandRadioWiring {
  PinId cs;
  PinId reset;
  PinId busy;
  PinId dio1;
  uint8_t dio1_extint;          // the EIC line of the dio1 pin
  SpiConfig spi;                // mode and clock (at most the radio's limit)
  PinId power_enable = kNoPin;  // a load switch for the radio's supply, if any
  bool power_on_level = true;   // the level that powers it
  uint32_t power_up_us = 0;     // wait after switching it on
};

class SbandRadio {
 public:
  // `delay` paces the pins' wait_level (BUSY, and the driver's NRESET
  // timing), the device's poll and the power-up wait: a real microsecond
  // delay on the board.
  SbandRadio(SercomSpiBus& bus, regs::Port& port, Eic& eic, const SbandRadioWiring& wiring,
             hal::EventMask dio1_event, DelayUs delay)
      : wiring_(wiring),
        port_(port),
        delay_(delay),
        cs_(port, wiring.cs, delay),
        reset_(port, wiring.reset, delay),
        busy_(port, wiring.busy, delay),
        dio1_(port, wiring.dio1, delay, EdgeLine{&eic, wiring.dio1_extint, dio1_event, false}),
        device_(bus, cs_, wiring.spi, delay) {}
  SbandRadio(const SbandRadio&) = delete;
  SbandRadio& operator=(const SbandRadio&) = delete;

  // Power switch on (then power_up_us), chip select high and driven. The bus
  // itself is started by its owner. invalid_argument for a pin the chip does
  // not have or two jobs on one pin (nothing is driven then), or a dio1
  // without an EIC line.
  hal::Status init();

  hal::SpiDevice& spi() { return device_; }
  hal::GpioPin& reset() { return reset_; }
  hal::GpioPin& busy() { return busy_; }
  hal::GpioPin& dio1() { return dio1_; }

 private:
  SbandRadioWiring wiring_;
  regs::Port& port_;
  DelayUs delay_;
  PortGpio cs_;
  PortGpio reset_;
  PortGpio busy_;
  PortGpio dio1_;
  SercomSpiDevice device_;
};

}  // namespace swarmsat::bsp
