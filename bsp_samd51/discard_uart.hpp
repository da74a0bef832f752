// The console on the flight board: accepts every write, counts it and drops
// the bytes; never receives. PyCubed has no debug UART: its one wired USART
// (SERCOM5, PB02/PB03) belongs to the GPS. A real console needs a port
// chosen for it (v05's UART2 on SERCOM3, PA16/PA17, is a candidate; the
// SercomUsart driver is ready for it).
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/uart.hpp"

namespace swarmsat::bsp {

class DiscardUart final : public hal::Uart {
 public:
  explicit DiscardUart(hal::EventMask rx_event) : rx_event_(rx_event) {}

  hal::Status write(const uint8_t* data, size_t len) override {
    if (data == nullptr && len != 0) return hal::Status::invalid_argument;
    ++writes_;
    bytes_ += len;
    return hal::Status::ok;
  }
  size_t read(uint8_t*, size_t) override { return 0; }
  uint32_t rx_overruns() const override { return 0; }
  hal::EventMask rx_event() const override { return rx_event_; }

  uint32_t writes() const { return writes_; }
  uint64_t bytes_discarded() const { return bytes_; }

 private:
  hal::EventMask rx_event_;
  uint32_t writes_ = 0;
  uint64_t bytes_ = 0;
};

}  // namespace swarmsat::bsp
