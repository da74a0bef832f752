// Bus-level device models and the per-node registry that routes a node's bus
// transactions to them. A model sees exactly what the chip would: bytes on
// its chip select or its I2C address, at the node's simulated time.
#pragma once
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "hal/status.hpp"
#include "port_host/sim/devices/i2c_bus_model.hpp"

namespace swarmsat::sim {

class SpiModel {
 public:
  virtual ~SpiModel() = default;
  // One transaction with chip select held low; rx has tx's length.
  virtual void transfer(uint64_t now_us, const uint8_t* tx, uint8_t* rx, size_t len) = 0;
};

// A model with events of its own in simulated time (a radio's TxDone). The
// simulator advances it to each event and never lets its node run past one.
class TimedModel {
 public:
  static constexpr uint64_t kNoEvent = ~uint64_t{0};
  virtual ~TimedModel() = default;
  virtual uint64_t next_event_us() const = 0;
  // Processes every event due at or before now_us, in time order.
  virtual void advance_to(uint64_t now_us) = 0;
};

class DeviceRegistry {
 public:
  // The registry does not own timed models; they are the SPI/I2C models
  // attached here (or owned next to them by the node).
  void add_timed(TimedModel& m) { timed_.push_back(&m); }
  uint64_t next_event_us() const {
    uint64_t t = TimedModel::kNoEvent;
    for (const TimedModel* m : timed_) t = std::min(t, m->next_event_us());
    return t;
  }
  void advance_to(uint64_t now_us) {
    for (TimedModel* m : timed_) m->advance_to(now_us);
  }

  void attach_spi(uint8_t bus, uint8_t cs, std::unique_ptr<SpiModel> m) {
    spi_[{bus, cs}] = std::move(m);
  }
  void attach_i2c(uint8_t bus, uint8_t addr, std::unique_ptr<I2cModel> m) {
    i2c_[bus].attach(addr, std::move(m));
  }
  SpiModel* spi(uint8_t bus, uint8_t cs) const {
    auto it = spi_.find({bus, cs});
    return it == spi_.end() ? nullptr : it->second.get();
  }
  I2cModel* i2c(uint8_t bus, uint8_t addr) const {
    auto it = i2c_.find(bus);
    return it == i2c_.end() ? nullptr : it->second.device(addr);
  }
  // An I2C bus with its SDA state and recovery (i2c_bus_model.hpp);
  // nullptr when nothing is attached to it.
  I2cBusModel* i2c_bus(uint8_t bus) {
    auto it = i2c_.find(bus);
    return it == i2c_.end() ? nullptr : &it->second;
  }
  // Every bus with something on it.
  template <class F>
  void for_each_i2c_bus(F f) {
    for (auto& [bus, model] : i2c_) f(model);
  }
  // A node's I2C transaction: through the bus, nack on a bus with nothing on it.
  hal::Status i2c_transfer(uint8_t bus, uint8_t addr, uint64_t now_us, const uint8_t* wdata,
                           size_t wlen, uint8_t* rdata, size_t rlen) {
    auto it = i2c_.find(bus);
    if (it == i2c_.end()) return hal::Status::nack;
    return it->second.transfer(now_us, addr, wdata, wlen, rdata, rlen);
  }

 private:
  std::map<std::pair<uint8_t, uint8_t>, std::unique_ptr<SpiModel>> spi_;
  std::map<uint8_t, I2cBusModel> i2c_;
  std::vector<TimedModel*> timed_;
};

}  // namespace swarmsat::sim
