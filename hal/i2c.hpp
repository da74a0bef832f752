#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/status.hpp"

namespace hal {

// An I2C master bus. A transaction writes `wlen` bytes then, after a
// repeated start, reads `rlen` bytes from 7-bit address `addr`. Either length
// may be 0. Every call returns within the bus timeout; a stuck bus is reported
// as bus_error after the backend's recovery attempt, a missing device as nack.
class I2cBus {
 public:
  virtual Status transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                          size_t rlen) = 0;

 protected:
  ~I2cBus() = default;
};

}  // namespace hal
