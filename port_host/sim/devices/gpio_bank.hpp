// A node's GPIO pins as the outside world sees them. The node drives its
// outputs; models drive inputs (drive_input) and edges on pins configured for
// them raise the node's event bits.
#pragma once
#include <cstdint>
#include <functional>
#include <map>

namespace swarmsat::sim {

class GpioBank {
 public:
  struct Pin {
    uint8_t mode = 0;  // hal::PinMode
    uint8_t edge = 0;  // hal::Edge
    uint32_t event = 0;
    bool level = false;
    bool is_output = false;
    uint32_t writes = 0;
  };
  void configure(uint16_t pin, uint8_t mode, uint8_t edge, uint32_t event) {
    Pin& p = pins_[pin];
    p.mode = mode;
    p.edge = edge;
    p.event = event;
    p.is_output = mode == 3;
    if (mode == 1) p.level = true;  // pull-up idles high
  }
  void node_write(uint16_t pin, bool level) {
    Pin& p = pins_[pin];
    p.level = level;
    ++p.writes;
    auto hook = write_hooks_.find(pin);
    if (hook != write_hooks_.end()) hook->second(level);
  }
  // A model that listens to one of the node's outputs (a chip's reset line).
  void on_write(uint16_t pin, std::function<void(bool)> fn) { write_hooks_[pin] = std::move(fn); }
  bool read(uint16_t pin) const {
    auto it = pins_.find(pin);
    return it != pins_.end() && it->second.level;
  }
  // A model changes an input; returns the event bits the edge raises.
  uint32_t drive_input(uint16_t pin, bool level) {
    Pin& p = pins_[pin];
    if (p.level == level) return 0;
    p.level = level;
    const bool rising = level;
    const bool hit = p.edge == 3 || (p.edge == 1 && rising) || (p.edge == 2 && !rising);
    return hit ? p.event : 0;
  }
  // An input a model changes on its own between the node's requests (a
  // radio's BUSY): a bounded wait on it follows the model's events.
  void mark_model_driven(uint16_t pin) { model_driven_[pin] = true; }
  bool model_driven(uint16_t pin) const { return model_driven_.count(pin) != 0; }
  const Pin* find(uint16_t pin) const {
    auto it = pins_.find(pin);
    return it == pins_.end() ? nullptr : &it->second;
  }

 private:
  std::map<uint16_t, Pin> pins_;
  std::map<uint16_t, std::function<void(bool)>> write_hooks_;
  std::map<uint16_t, bool> model_driven_;
};

}  // namespace swarmsat::sim
