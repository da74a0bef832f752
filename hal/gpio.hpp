#pragma once
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

enum class PinMode : uint8_t { input = 0, input_pullup, input_pulldown, output };
enum class Edge : uint8_t { none = 0, rising, falling, both };

// One pin. Edge events are latched by the backend and raise `edge_event()`;
// a driver waiting for an IRQ line returns to the scheduler and is woken by
// that bit. `wait_level` is for short hardware handshakes (radio BUSY): it
// returns within timeout_us, sleeping rather than spinning.
class GpioPin {
 public:
  virtual Status configure(PinMode mode, Edge edge) = 0;
  virtual void write(bool level) = 0;
  virtual bool read() = 0;
  virtual Status wait_level(bool level, uint32_t timeout_us) = 0;
  virtual EventMask edge_event() const = 0;

 protected:
  ~GpioPin() = default;
};

}  // namespace hal
