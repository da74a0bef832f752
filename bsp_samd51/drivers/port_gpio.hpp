// PORT pins: the pin-mux helpers the SERCOM drivers use to hand pins to a
// peripheral, and hal::GpioPin for one plain pin (chip selects, resets,
// BUSY and DIO lines, enables). Edge events come from the EIC line the
// pin is wired to (function A of the pin mux).
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "hal/gpio.hpp"

namespace swarmsat::bsp {

// group 0 = PA, 1 = PB.
struct PinId {
  uint8_t group;
  uint8_t pin;
};
constexpr bool operator==(PinId a, PinId b) { return a.group == b.group && a.pin == b.pin; }
constexpr bool pin_valid(PinId p) { return p.group < regs::kPortGroups && p.pin < 32; }
constexpr PinId pa(uint8_t pin) { return PinId{0, pin}; }
constexpr PinId pb(uint8_t pin) { return PinId{1, pin}; }
// A pin that is not wired: pin_valid() is false for it.
inline constexpr PinId kNoPin{0xFF, 0xFF};

// Peripheral function letters of the pin mux (hardware-facts §6.3).
enum class PortFunction : uint8_t { a = 0, b, c, d, e, f, g, h, i, j, k, l, m, n };
inline constexpr PortFunction kFunctionEic = PortFunction::a;
inline constexpr PortFunction kFunctionAnalog = PortFunction::b;  // ADC/AC/DAC inputs

// A pin given to a peripheral: PMUX nibble, then PINCFG.PMUXEN (and INEN for
// inputs). Returns false for a pin the chip does not have.
bool port_set_function(regs::Port& port, PinId pin, PortFunction function, bool input);
// Back to plain PORT control (PMUXEN = 0); direction and OUT are untouched.
bool port_clear_function(regs::Port& port, PinId pin);

// The EIC line behind a pin, if its edges are wanted.
struct EdgeLine {
  Eic* eic = nullptr;
  uint8_t line = 0;  // EXTINT number of the pin
  hal::EventMask event = 0;
  bool filter = false;
};

class PortGpio final : public hal::GpioPin {
 public:
  // wait_level looks at the pin this often.
  static constexpr uint32_t kLevelPollUs = 5;

  PortGpio(regs::Port& port, PinId pin, DelayUs delay, EdgeLine edge = {})
      : port_(port), pin_(pin), delay_(delay), edge_(edge) {}

  // input/pull-up/pull-down/output. Outputs keep their OUT level, so call
  // write() first to choose the level the pin starts driving. An edge needs
  // an input pin with an EdgeLine (not_supported without one).
  hal::Status configure(hal::PinMode mode, hal::Edge edge) override;
  void write(bool level) override;
  bool read() override;
  hal::Status wait_level(bool level, uint32_t timeout_us) override;
  hal::EventMask edge_event() const override { return edge_.eic != nullptr ? edge_.event : 0; }

  PinId pin() const { return pin_; }

 private:
  uint32_t mask() const { return 1u << pin_.pin; }

  regs::Port& port_;
  PinId pin_;
  DelayUs delay_;
  EdgeLine edge_;
};

// A load switch (a radio's supply): `pin` driven to `on_level` (the level
// first, then the output: no glitch to the other one), then up_us of wait.
// Nothing for kNoPin.
hal::Status switch_on(regs::Port& port, PinId pin, bool on_level, uint32_t up_us, DelayUs delay);

}  // namespace swarmsat::bsp
