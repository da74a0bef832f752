#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/gpio.hpp"
#include "hal/status.hpp"

namespace hal {

// One device on an SPI bus: the bus plus its chip select. Each call is one
// transaction with chip select held low for its whole length.
// Buffers belong to the caller and are only used during the call.
class SpiDevice {
 public:
  // Full duplex: clocks out `tx` (or 0x00 when tx is null) and stores what
  // comes back in `rx` (discarded when rx is null). len may be 0.
  virtual Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) = 0;

  // Repeats the transaction `tx` every `interval_us` until
  // (rx[index] & mask) == value or `timeout_us` has passed. rx holds the last
  // answer. Returns ok or timeout. This is how a driver waits for a status
  // flag (flash WIP, radio mode) without spinning: on the simulator bus the
  // whole loop is one request; on the board it is a bounded poll.
  virtual Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask,
                      uint8_t value, uint32_t interval_us, uint32_t timeout_us) = 0;

  // The handshake of a part with a ready line (the SX1280's BUSY must be low
  // before every command): waits, bounded by timeout_us and sleeping rather
  // than spinning, until `ready` is at `level`, then does one transaction as
  // transfer() does. Returns timeout, having transferred nothing, when the
  // line did not get there in time (any other error of the wait likewise);
  // otherwise the transfer's result. The default is exactly
  // ready.wait_level() then transfer(); on the simulator bus the pair is one
  // request, and a board may do it from the line's interrupt.
  virtual Status transfer_when(GpioPin& ready, bool level, uint32_t timeout_us, const uint8_t* tx, uint8_t* rx,
                               size_t len) {
    const Status s = ready.wait_level(level, timeout_us);
    if (s != Status::ok) return s;
    return transfer(tx, rx, len);
  }

 protected:
  ~SpiDevice() = default;
};

}  // namespace hal
