#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

// A serial port. Writes are queued and never block: what does not fit the
// transmit queue is dropped, counted, and reported as overflow. Received bytes
// land in a receive ring filled by the backend (interrupt on the board, WAKE
// frames on the simulator bus); `rx_event()` is raised when data is waiting.
class Uart {
 public:
  virtual Status write(const uint8_t* data, size_t len) = 0;
  // Copies up to `cap` waiting bytes into `out`; returns how many. Never blocks.
  virtual size_t read(uint8_t* out, size_t cap) = 0;
  // Bytes lost because the receive ring was full, since boot.
  virtual uint32_t rx_overruns() const = 0;
  // The wake-up bit raised when received bytes are waiting.
  virtual EventMask rx_event() const = 0;

 protected:
  ~Uart() = default;
};

}  // namespace hal
