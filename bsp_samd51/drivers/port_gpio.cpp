#include "bsp_samd51/drivers/port_gpio.hpp"

namespace swarmsat::bsp {

bool port_set_function(regs::Port& port, PinId pin, PortFunction function, bool input) {
  if (!pin_valid(pin)) return false;
  regs::PortGroup& g = port.GROUP[pin.group];
  const auto fn = static_cast<uint8_t>(function);
  volatile uint8_t& pmux = g.PMUX[pin.pin / 2];
  if (pin.pin % 2 == 0) {
    pmux = static_cast<uint8_t>((pmux & ~regs::port::kPmuxEvenMask) | fn);
  } else {
    pmux = static_cast<uint8_t>((pmux & regs::port::kPmuxEvenMask) | (fn << regs::port::kPmuxOddShift));
  }
  // The mux nibble is set before PMUXEN, so the pin never passes through
  // another function.
  g.PINCFG[pin.pin] =
      static_cast<uint8_t>(regs::port::kPincfgPmuxen | (input ? regs::port::kPincfgInen : 0));
  return true;
}

bool port_clear_function(regs::Port& port, PinId pin) {
  if (!pin_valid(pin)) return false;
  volatile uint8_t& cfg = port.GROUP[pin.group].PINCFG[pin.pin];
  cfg = static_cast<uint8_t>(cfg & ~regs::port::kPincfgPmuxen);
  return true;
}

hal::Status PortGpio::configure(hal::PinMode mode, hal::Edge edge) {
  if (!pin_valid(pin_)) return hal::Status::invalid_argument;
  const bool wants_edge = edge != hal::Edge::none;
  if (wants_edge && mode == hal::PinMode::output) return hal::Status::invalid_argument;
  if (wants_edge && edge_.eic == nullptr) return hal::Status::not_supported;

  regs::PortGroup& g = port_.GROUP[pin_.group];
  // INEN on in every mode: read() of an output returns the real pin level.
  uint8_t cfg = regs::port::kPincfgInen;
  switch (mode) {
    case hal::PinMode::input:
      g.DIRCLR = mask();
      break;
    case hal::PinMode::input_pullup:
      g.DIRCLR = mask();
      g.OUTSET = mask();  // with PULLEN, OUT picks the pull direction
      cfg |= regs::port::kPincfgPullen;
      break;
    case hal::PinMode::input_pulldown:
      g.DIRCLR = mask();
      g.OUTCLR = mask();
      cfg |= regs::port::kPincfgPullen;
      break;
    case hal::PinMode::output:
      break;
  }
  if (wants_edge) {
    port_set_function(port_, pin_, kFunctionEic, true);
    cfg |= regs::port::kPincfgPmuxen;
  }
  g.PINCFG[pin_.pin] = cfg;
  if (mode == hal::PinMode::output) g.DIRSET = mask();

  if (edge_.eic == nullptr) return hal::Status::ok;
  return edge_.eic->configure_line(edge_.line, edge, edge_.filter, edge_.event);
}

void PortGpio::write(bool level) {
  if (!pin_valid(pin_)) return;
  regs::PortGroup& g = port_.GROUP[pin_.group];
  if (level) {
    g.OUTSET = mask();
  } else {
    g.OUTCLR = mask();
  }
}

bool PortGpio::read() {
  if (!pin_valid(pin_)) return false;
  return (port_.GROUP[pin_.group].IN & mask()) != 0;
}

hal::Status PortGpio::wait_level(bool level, uint32_t timeout_us) {
  // At most timeout_us / kLevelPollUs + 2 looks; the delays add up to exactly
  // timeout_us when the level never comes.
  uint32_t waited = 0;
  for (;;) {
    if (read() == level) return hal::Status::ok;
    if (waited >= timeout_us) return hal::Status::timeout;
    const uint32_t step = timeout_us - waited < kLevelPollUs ? timeout_us - waited : kLevelPollUs;
    delay_(step);
    waited += step;
  }
}

hal::Status switch_on(regs::Port& port, PinId pin, bool on_level, uint32_t up_us, DelayUs delay) {
  if (!pin_valid(pin)) return hal::Status::ok;
  PortGpio power(port, pin, delay);
  power.write(on_level);
  if (const hal::Status s = power.configure(hal::PinMode::output, hal::Edge::none); s != hal::Status::ok) return s;
  if (up_us > 0) delay(up_us);
  return hal::Status::ok;
}

}  // namespace swarmsat::bsp
