// The SX1280 driver's SPI device and pins over simulator models in a test:
// each call first brings `World` (the test's radio world: advance_to(us),
// next_event_us()) to the fake clock's time; a BUSY or DIO1 wait steps the
// clock through the world's events up to its bound. Shared by the driver's
// tests (two models) and the S-band task's (an in-test channel).
#pragma once
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "hal/gpio.hpp"
#include "hal/spi.hpp"
#include "port_host/sim/devices/sx1280_model.hpp"
#include "support/fake_hal.hpp"
#include "support/sx1276_bench.hpp"  // WaitLog

namespace swarmsat::test {

inline constexpr hal::EventMask kSx1280Dio1Event = 1u << 4;

template <class World>
class Sx1280ModelSpi final : public hal::SpiDevice {
 public:
  Sx1280ModelSpi(World& w, sim::Sx1280Model& m, FakeClock& c) : world_(w), model_(m), clock_(c) {}
  hal::Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) override {
    ++transactions;
    if (fail) return hal::Status::io_error;
    world_.advance_to(clock_.now_us());
    std::vector<uint8_t> out(tx ? std::vector<uint8_t>(tx, tx + len) : std::vector<uint8_t>(len, 0));
    std::vector<uint8_t> in(len, 0);
    model_.transfer(clock_.now_us(), out.data(), in.data(), len);
    if (no_chip) std::fill(in.begin(), in.end(), uint8_t{0xFF});  // MISO pulled up, nothing there
    if (rx) std::copy(in.begin(), in.end(), rx);
    return hal::Status::ok;
  }
  hal::Status poll(const uint8_t*, uint8_t*, size_t, size_t, uint8_t, uint8_t, uint32_t, uint32_t) override {
    return hal::Status::not_supported;  // the SX1280 driver waits on BUSY instead
  }
  // The default loop, counted: how the driver groups its commands.
  hal::Status transfer_each_when(hal::GpioPin& ready, bool level, uint32_t timeout_us, const hal::SpiTransaction* t,
                                 size_t n, size_t& done) override {
    ++sequences;
    sequence_sizes.push_back(n);
    return SpiDevice::transfer_each_when(ready, level, timeout_us, t, n, done);
  }
  uint32_t transactions = 0;
  uint32_t sequences = 0;
  std::vector<size_t> sequence_sizes;
  bool fail = false;
  bool no_chip = false;

 private:
  World& world_;
  sim::Sx1280Model& model_;
  FakeClock& clock_;
};

template <class World>
class Sx1280ModelPin final : public hal::GpioPin {
 public:
  enum class Role { reset, busy, dio1 };
  Sx1280ModelPin(Role r, World& w, sim::Sx1280Model& m, FakeClock& c, WaitLog& log)
      : role_(r), world_(w), model_(m), clock_(c), log_(log) {}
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
    world_.advance_to(clock_.now_us());
    return level();
  }
  hal::Status wait_level(bool want, uint32_t timeout_us) override {
    return wait_in_fake_time(world_, clock_, want, timeout_us, 100000, [this] { return level(); }, &log_);
  }
  hal::EventMask edge_event() const override { return role_ == Role::dio1 ? kSx1280Dio1Event : 0; }
  // The line as the model drives it (BUSY, DIO1) or as last written (NRESET).
  bool level() const {
    switch (role_) {
      case Role::busy:
        return model_.busy();
      case Role::dio1:
        return model_.dio1();
      case Role::reset:
        break;
    }
    return driven;
  }

  hal::PinMode mode = hal::PinMode::input;
  hal::Edge edge = hal::Edge::none;
  bool driven = true;
  std::vector<std::pair<uint64_t, bool>> writes;

 private:
  Role role_;
  World& world_;
  sim::Sx1280Model& model_;
  FakeClock& clock_;
  WaitLog& log_;
};

}  // namespace swarmsat::test
