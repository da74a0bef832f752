// Small, deterministic fakes of the hal/ interfaces for the unit tests.
// Time is a plain counter that only moves when a fake says so: the power fake
// advances it while "sleeping", a task may advance it to model its run time.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hal/adc.hpp"
#include "hal/clock.hpp"
#include "hal/power.hpp"
#include "hal/reset_info.hpp"
#include "hal/storage.hpp"
#include "hal/uart.hpp"
#include "hal/watchdog.hpp"

namespace swarmsat::test {

inline constexpr uint64_t kForever = ~uint64_t{0};

class FakeClock final : public hal::Clock {
 public:
  uint64_t now_us() override { return now_; }
  // Moves time forward only (a clock never goes back).
  void advance_to(uint64_t t) { now_ = std::max(now_, t); }
  void advance(uint64_t dt) { now_ += dt; }

 private:
  uint64_t now_ = 0;
};

// sleep_until records each call, then moves the clock to the deadline or to
// the first scripted event before it, whichever comes first, and returns the
// pending events of the mask (kEventShutdown is always in it). Events outside
// the mask stay pending, as on a board. With nothing to wait for (no deadline,
// no event) it returns kEventShutdown so a test loop cannot hang.
class FakePower final : public hal::Power {
 public:
  struct Call {
    uint64_t at_us;        // clock when the scheduler went to sleep
    uint64_t deadline_us;  // what it asked for
    hal::EventMask mask;   // what it asked for (without the implicit shutdown)
  };
  explicit FakePower(FakeClock& clock) : clock_(clock) {}

  void schedule(uint64_t t_us, hal::EventMask bits) {
    const auto pos = std::upper_bound(events_.begin(), events_.end(), t_us,
                                      [](uint64_t t, const Event& e) { return t < e.t_us; });
    events_.insert(pos, Event{t_us, bits});
  }

  hal::EventMask sleep_until(uint64_t deadline_us, hal::EventMask wake_mask) override {
    calls.push_back(Call{clock_.now_us(), deadline_us, wake_mask});
    const hal::EventMask mask = wake_mask | hal::kEventShutdown;
    for (;;) {
      if (pending_ & mask) {
        const hal::EventMask fired = pending_ & mask;
        pending_ &= ~fired;
        return fired;
      }
      if (clock_.now_us() >= deadline_us) return 0;
      if (!events_.empty() && events_.front().t_us <= deadline_us) {
        const Event e = events_.front();
        events_.erase(events_.begin());
        clock_.advance_to(e.t_us);
        pending_ |= e.bits;
        continue;
      }
      if (deadline_us == kForever) {
        ++idle_forever;
        return hal::kEventShutdown;
      }
      clock_.advance_to(deadline_us);
      return 0;
    }
  }

  std::vector<Call> calls;
  uint32_t idle_forever = 0;  // sleeps with nothing that could ever wake them

 private:
  struct Event {
    uint64_t t_us;
    hal::EventMask bits;
  };
  FakeClock& clock_;
  std::vector<Event> events_;
  hal::EventMask pending_ = 0;
};

// Captures what is written; serves `rx` to readers.
class FakeUart final : public hal::Uart {
 public:
  hal::Status write(const uint8_t* data, size_t len) override {
    ++writes;
    if (fail_writes) return hal::Status::overflow;
    text.append(reinterpret_cast<const char*>(data), len);
    return hal::Status::ok;
  }
  size_t read(uint8_t* out, size_t cap) override {
    const size_t n = std::min(cap, rx.size());
    std::copy_n(rx.begin(), n, out);
    rx.erase(0, n);
    return n;
  }
  uint32_t rx_overruns() const override { return 0; }
  hal::EventMask rx_event() const override { return 1u << 0; }

  // Complete lines written so far (without their '\n').
  std::vector<std::string> lines() const {
    std::vector<std::string> out;
    size_t start = 0;
    for (size_t nl = text.find('\n'); nl != std::string::npos; nl = text.find('\n', start)) {
      out.push_back(text.substr(start, nl - start));
      start = nl + 1;
    }
    return out;
  }
  // Complete lines that start with `prefix` followed by a space.
  std::vector<std::string> lines_starting(const std::string& prefix) const {
    std::vector<std::string> out;
    for (const std::string& l : lines())
      if (l.rfind(prefix + " ", 0) == 0) out.push_back(l);
    return out;
  }

  std::string text;
  std::string rx;
  uint32_t writes = 0;
  bool fail_writes = false;
};

// NOR semantics over a std::vector: program only clears bits inside one page
// (refuses 0 -> 1 with not_erased, changing nothing), erase sets an aligned
// erase unit to 0xFF. `fail_all` makes every call an io_error (a dead part).
class FakeStorage final : public hal::Storage {
 public:
  explicit FakeStorage(hal::StorageGeometry g = {16384, 512, 8192})
      : mem(g.size, 0xFF), geo_(g) {}

  hal::StorageGeometry geometry() const override { return geo_; }
  hal::Status read(uint32_t addr, uint8_t* out, size_t len) override {
    ++reads;
    if (fail_all) return hal::Status::io_error;
    if (!in_range(addr, len)) return hal::Status::invalid_argument;
    std::copy_n(mem.begin() + addr, len, out);
    return hal::Status::ok;
  }
  hal::Status program(uint32_t addr, const uint8_t* data, size_t len) override {
    ++programs;
    if (fail_all) return hal::Status::io_error;
    if (!in_range(addr, len)) return hal::Status::invalid_argument;
    if (len && addr / geo_.page_size != (addr + len - 1) / geo_.page_size)
      return hal::Status::invalid_argument;
    for (size_t i = 0; i < len; ++i)
      if ((mem[addr + i] & data[i]) != data[i]) return hal::Status::not_erased;
    for (size_t i = 0; i < len; ++i) mem[addr + i] &= data[i];
    return hal::Status::ok;
  }
  hal::Status erase(uint32_t addr) override {
    ++erases;
    if (fail_all) return hal::Status::io_error;
    if (addr >= geo_.size || addr % geo_.erase_size) return hal::Status::invalid_argument;
    std::fill_n(mem.begin() + addr, geo_.erase_size, uint8_t{0xFF});
    return hal::Status::ok;
  }

  std::vector<uint8_t> bytes(uint32_t addr, size_t len) const {
    return std::vector<uint8_t>(mem.begin() + addr, mem.begin() + addr + len);
  }

  std::vector<uint8_t> mem;  // the cells, for tests that inspect or damage them
  uint32_t reads = 0, programs = 0, erases = 0;
  bool fail_all = false;

 private:
  bool in_range(uint32_t addr, size_t len) const {
    return addr <= geo_.size && len <= geo_.size - addr;
  }
  hal::StorageGeometry geo_;
};

class FakeWatchdog final : public hal::Watchdog {
 public:
  explicit FakeWatchdog(hal::Clock* clock = nullptr) : clock_(clock) {}
  hal::Status start(uint32_t timeout_ms) override {
    ++starts;
    started = true;
    timeout = timeout_ms;
    return hal::Status::ok;
  }
  void kick() override {
    ++kicks;
    if (!started) ++kicks_before_start;
    if (clock_) kick_times.push_back(clock_->now_us());
  }

  bool started = false;
  uint32_t starts = 0;
  uint32_t timeout = 0;
  uint32_t kicks = 0;
  uint32_t kicks_before_start = 0;
  std::vector<uint64_t> kick_times;

 private:
  hal::Clock* clock_;
};

class FakeResetInfo final : public hal::ResetInfo {
 public:
  explicit FakeResetInfo(hal::ResetCause c = hal::ResetCause::power_on) : cause_(c) {}
  hal::ResetCause cause() override { return cause_; }
  void reset_now() override { ++resets; }
  uint32_t resets = 0;

 private:
  hal::ResetCause cause_;
};

class FakeAdc final : public hal::AdcChannel {
 public:
  explicit FakeAdc(uint32_t mv = 1000) : mv_(mv) {}
  hal::Status read_mv(uint32_t& millivolts) override {
    ++reads;
    if (status != hal::Status::ok) return status;
    millivolts = mv_;
    return hal::Status::ok;
  }
  void set_mv(uint32_t mv) { mv_ = mv; }
  hal::Status status = hal::Status::ok;
  uint32_t reads = 0;

 private:
  uint32_t mv_;
};

}  // namespace swarmsat::test
