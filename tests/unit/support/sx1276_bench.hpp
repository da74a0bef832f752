// The SX1276 model (port_host/sim/devices/sx1276_model) on a test bench: an
// hal::SpiDevice that calls the model at the fake clock's time, and GPIO
// pins for NRESET (drives the model's reset line) and DIO0 (follows the
// model), whose bounded wait_level() sleeps in fake time to the model's next
// event or to the bound. Every wait may be logged with its bound, so a test
// can show that no driver call waits without one.
#pragma once
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "hal/gpio.hpp"
#include "hal/power.hpp"
#include "hal/spi.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "support/fake_hal.hpp"

namespace swarmsat::test {

struct WaitLog {
  struct Wait {
    uint64_t at_us;
    uint32_t timeout_us;
    hal::Status result;
  };
  std::vector<Wait> waits;
  uint32_t max_timeout() const {
    uint32_t m = 0;
    for (const Wait& w : waits) m = std::max(m, w.timeout_us);
    return m;
  }
};

// A pin's bounded wait in fake time: `world` (advance_to(us), next_event_us())
// is stepped through its events until level() == want or the bound, in at
// most max_rounds steps; logged when `log` is given.
template <class World, class Level>
hal::Status wait_in_fake_time(World& world, FakeClock& clock, bool want, uint32_t timeout_us, int max_rounds,
                              Level level, WaitLog* log) {
  const uint64_t deadline = clock.now_us() + timeout_us;
  hal::Status result = hal::Status::timeout;
  for (int guard = 0; guard < max_rounds; ++guard) {  // each round reaches an event or the bound
    world.advance_to(clock.now_us());
    if (level() == want) {
      result = hal::Status::ok;
      break;
    }
    const uint64_t next = world.next_event_us();
    if (next > deadline) {
      clock.advance_to(deadline);
      world.advance_to(deadline);
      result = level() == want ? hal::Status::ok : hal::Status::timeout;
      break;
    }
    clock.advance_to(next);
  }
  if (log) log->waits.push_back({clock.now_us(), timeout_us, result});
  return result;
}

class ModelSpi final : public hal::SpiDevice {
 public:
  ModelSpi(sim::Sx1276Model& m, FakeClock& c) : model_(m), clock_(c) {}
  hal::Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) override {
    ++transactions;
    if (fail) return hal::Status::io_error;
    model_.advance_to(clock_.now_us());
    std::vector<uint8_t> out(tx ? std::vector<uint8_t>(tx, tx + len) : std::vector<uint8_t>(len, 0));
    std::vector<uint8_t> in(len, 0);
    model_.transfer(clock_.now_us(), out.data(), in.data(), len);
    if (rx) std::copy(in.begin(), in.end(), rx);
    return hal::Status::ok;
  }
  hal::Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask, uint8_t value,
                   uint32_t interval_us, uint32_t timeout_us) override {
    const uint64_t until = clock_.now_us() + timeout_us;
    for (;;) {  // bounded: the clock advances by interval_us (>= 1) every round
      const hal::Status s = transfer(tx, rx, len);
      if (s != hal::Status::ok) return s;
      if ((rx[index] & mask) == value) return hal::Status::ok;
      if (clock_.now_us() >= until) return hal::Status::timeout;
      clock_.advance(std::max<uint32_t>(interval_us, 1));
    }
  }
  uint32_t transactions = 0;
  bool fail = false;

 private:
  sim::Sx1276Model& model_;
  FakeClock& clock_;
};

class ModelPin final : public hal::GpioPin {
 public:
  enum class Role { reset, dio0 };
  // `event` is what a DIO0 edge raises; `log` (optional) records every wait.
  ModelPin(Role r, sim::Sx1276Model& m, FakeClock& c, hal::EventMask event, WaitLog* log = nullptr)
      : role_(r), model_(m), clock_(c), event_(event), log_(log) {}
  hal::Status configure(hal::PinMode m, hal::Edge e) override {
    mode = m;
    edge = e;
    return hal::Status::ok;
  }
  void write(bool level) override {
    writes.emplace_back(clock_.now_us(), level);
    driven = level;
    if (role_ == Role::reset) model_.set_reset_line(clock_.now_us(), level);
  }
  bool read() override {
    model_.advance_to(clock_.now_us());
    return level();
  }
  hal::Status wait_level(bool want, uint32_t timeout_us) override {
    return wait_in_fake_time(model_, clock_, want, timeout_us, 1000, [this] { return level(); }, log_);
  }
  hal::EventMask edge_event() const override { return role_ == Role::dio0 ? event_ : 0; }

  hal::PinMode mode = hal::PinMode::input;
  hal::Edge edge = hal::Edge::none;
  bool driven = true;
  std::vector<std::pair<uint64_t, bool>> writes;

 private:
  bool level() const { return role_ == Role::dio0 ? model_.dio0() : driven; }
  Role role_;
  sim::Sx1276Model& model_;
  FakeClock& clock_;
  hal::EventMask event_;
  WaitLog* log_;
};

// The scheduler's sleep on the bench: fake time moves to the deadline, the
// model's next event (TxDone) or the next scripted uplink, whichever comes
// first; a DIO0 rising edge raises `dio0_event`. Uplinks reach the chip only
// if it is listening then (as on the air).
class ModelPower final : public hal::Power {
 public:
  ModelPower(FakeClock& c, sim::Sx1276Model& m, hal::EventMask dio0_event) : clock_(c), model_(m) {
    model_.set_dio0_listener([this, dio0_event](uint64_t, bool level) {
      if (level) pending_ |= dio0_event;
    });
  }
  void uplink_at(uint64_t t_us, std::vector<uint8_t> bytes, double rssi_dbm = -80) {
    uplinks_.push_back({t_us, std::move(bytes), rssi_dbm});
    std::stable_sort(uplinks_.begin(), uplinks_.end(),
                     [](const Uplink& a, const Uplink& b) { return a.t_us < b.t_us; });
  }
  hal::EventMask sleep_until(uint64_t deadline_us, hal::EventMask mask) override {
    ++sleeps;
    mask |= hal::kEventShutdown;
    for (int guard = 0; guard < 100000; ++guard) {
      if (pending_ & mask) {
        const hal::EventMask fired = pending_ & mask;
        pending_ &= ~fired;
        return fired;
      }
      if (clock_.now_us() >= deadline_us) return 0;
      uint64_t next = std::min(deadline_us, model_.next_event_us());
      if (!uplinks_.empty()) next = std::min(next, uplinks_.front().t_us);
      if (next == kForever) return hal::kEventShutdown;
      clock_.advance_to(next);
      model_.advance_to(clock_.now_us());
      while (!uplinks_.empty() && uplinks_.front().t_us <= clock_.now_us()) {
        const Uplink& u = uplinks_.front();
        delivered += model_.deliver(clock_.now_us(), u.bytes, u.rssi_dbm, 10.0, true) ? 1 : 0;
        uplinks_.erase(uplinks_.begin());
      }
    }
    return hal::kEventShutdown;
  }
  uint32_t delivered = 0;
  uint32_t sleeps = 0;

 private:
  struct Uplink {
    uint64_t t_us;
    std::vector<uint8_t> bytes;
    double rssi_dbm;
  };
  FakeClock& clock_;
  sim::Sx1276Model& model_;
  std::vector<Uplink> uplinks_;
  hal::EventMask pending_ = 0;
};

}  // namespace swarmsat::test
