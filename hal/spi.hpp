#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/gpio.hpp"
#include "hal/status.hpp"

namespace hal {

// One transaction of a sequence (SpiDevice::transfer_each_when): tx or rx
// may be null as for transfer(), and may be the same buffer.
struct SpiTransaction {
  const uint8_t* tx;
  uint8_t* rx;
  size_t len;
};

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

  // A fixed sequence of handshaked transactions: for each of t[0..n) in
  // order, exactly what transfer_when(ready, level, timeout_us, ...) does (the
  // bound applies to each wait on its own). Stops at the first transaction
  // that fails and returns its status; `done` is how many completed (n on
  // ok), and nothing after the failed one is transferred. The default is that
  // loop; on the simulator bus the whole sequence is one request, each
  // transfer happening at the simulated time it would as its own request.
  virtual Status transfer_each_when(GpioPin& ready, bool level, uint32_t timeout_us, const SpiTransaction* t,
                                    size_t n, size_t& done) {
    done = 0;
    for (; done < n; ++done) {
      const Status s = transfer_when(ready, level, timeout_us, t[done].tx, t[done].rx, t[done].len);
      if (s != Status::ok) return s;
    }
    return Status::ok;
  }

 protected:
  ~SpiDevice() = default;
};

}  // namespace hal
