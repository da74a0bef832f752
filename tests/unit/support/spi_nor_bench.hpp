// The SPI NOR model (port_host/sim/devices/spi_nor_model) on a test bench:
// an hal::SpiDevice that calls the model at the fake clock's time; poll()
// advances the clock by its interval (as the simulator's spi_poll does) and
// is logged with its bound. A model that lost power answers io_error.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "hal/spi.hpp"
#include "port_host/sim/devices/spi_nor_model.hpp"
#include "support/fake_hal.hpp"

namespace swarmsat::test {

class NorModelSpi final : public hal::SpiDevice {
 public:
  struct Poll {
    uint32_t interval_us;
    uint32_t timeout_us;
    hal::Status result;
  };
  NorModelSpi(sim::SpiNorModel& m, FakeClock& c) : model_(m), clock_(c) {}

  hal::Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) override {
    ++transactions;
    if (fail) return hal::Status::io_error;
    if (fail_after >= 0 && transactions > static_cast<uint64_t>(fail_after)) return hal::Status::io_error;
    if (model_.power_lost(clock_.now_us())) return hal::Status::io_error;
    out_.assign(len, 0);
    in_.assign(len, 0);
    if (tx) std::copy(tx, tx + len, out_.begin());
    if (drop_write_enable && len == 1 && out_[0] == 0x06) return hal::Status::ok;  // a protected part
    model_.transfer(clock_.now_us(), out_.data(), in_.data(), len);
    if (rx) std::copy(in_.begin(), in_.end(), rx);
    return hal::Status::ok;
  }
  hal::Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask, uint8_t value,
                   uint32_t interval_us, uint32_t timeout_us) override {
    const uint64_t until = clock_.now_us() + timeout_us;
    hal::Status result = hal::Status::timeout;
    for (;;) {  // bounded: the clock advances by >= 1 us per round up to `until`
      const hal::Status s = transfer(tx, rx, len);
      if (s != hal::Status::ok) {
        result = s;
        break;
      }
      if ((rx[index] & mask) == value) {
        result = hal::Status::ok;
        break;
      }
      if (clock_.now_us() >= until) break;
      clock_.advance(std::min<uint64_t>(std::max<uint32_t>(interval_us, 1), until - clock_.now_us()));
    }
    polls.push_back(Poll{interval_us, timeout_us, result});
    return result;
  }
  uint32_t max_poll_timeout() const {
    uint32_t m = 0;
    for (const Poll& p : polls) m = std::max(m, p.timeout_us);
    return m;
  }

  uint64_t transactions = 0;
  bool fail = false;
  int64_t fail_after = -1;  // >= 0: every transfer after that many fails
  bool drop_write_enable = false;
  std::vector<Poll> polls;

 private:
  sim::SpiNorModel& model_;
  FakeClock& clock_;
  std::vector<uint8_t> out_, in_;
};

}  // namespace swarmsat::test
