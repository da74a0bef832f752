// Line-oriented console on a UART. Lines are the node's voice to whoever
// listens (a terminal on the bench, the simulator's event log).
#pragma once
#include "firmware/core/line_writer.hpp"
#include "hal/uart.hpp"

namespace swarmsat::app {

class Console {
 public:
  explicit Console(hal::Uart& uart) : uart_(uart) {}
  void line(LineBuffer& w) {
    w.ch('\n');
    if (uart_.write(w.data(), w.size()) != hal::Status::ok) ++dropped_;
  }
  uint32_t dropped() const { return dropped_; }

 private:
  hal::Uart& uart_;
  uint32_t dropped_ = 0;
};

}  // namespace swarmsat::app
