// The I2C device guard (firmware/drivers/i2c_guard, docs/i2c-fault-isolation.md)
// against a scripted bus: pass-through and counting, the bounded retry of a
// line fault, no retry of a NACK, the exponential back-off in opportunities,
// isolation with slow probes, restoration on the first good transfer, and the
// bound on bus traffic whatever the configuration.
#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "firmware/drivers/i2c_guard/i2c_device_guard.hpp"

namespace {

using swarmsat::Status;
using swarmsat::drivers::I2cDeviceGuard;
using swarmsat::drivers::I2cGuardConfig;
using swarmsat::drivers::I2cGuardState;

constexpr uint8_t kAddr = 0x40;

// Answers each transaction with the next scripted status, then `otherwise`.
class ScriptedBus final : public hal::I2cBus {
 public:
  Status transfer(uint8_t addr, const uint8_t*, size_t, uint8_t* r, size_t rlen) override {
    addresses.push_back(addr);
    Status s = otherwise;
    if (!script.empty()) {
      s = script.front();
      script.pop_front();
    }
    if (s == Status::ok)
      for (size_t i = 0; i < rlen; ++i) r[i] = 0xA5;
    return s;
  }
  size_t transactions() const { return addresses.size(); }
  std::deque<Status> script;
  Status otherwise = Status::ok;
  std::vector<uint8_t> addresses;
};

// One opportunity: admit, then one transfer when admitted. The transfer's
// status, or busy when the opportunity was refused.
Status use(I2cDeviceGuard& g) {
  if (!g.admit()) return Status::busy;
  const uint8_t cmd = 0x20;
  uint8_t v = 0;
  return g.transfer(kAddr, &cmd, 1, &v, 1);
}

TEST(I2cGuard, AHealthyDevicePassesThroughAndIsCounted) {
  ScriptedBus bus;
  I2cDeviceGuard g(bus, kAddr);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(use(g), Status::ok);
  uint8_t v = 0;
  EXPECT_EQ(g.transfer(kAddr, nullptr, 0, &v, 1), Status::ok);  // no admit needed while healthy
  EXPECT_EQ(v, 0xA5);
  const auto& st = g.stats();
  EXPECT_EQ(st.calls, 4u);
  EXPECT_EQ(st.attempts, 4u);
  EXPECT_EQ(st.ok, 4u);
  EXPECT_EQ(st.admitted, 3u);
  EXPECT_EQ(st.failures + st.skipped + st.refused + st.retries, 0u);
  EXPECT_EQ(g.state(), I2cGuardState::healthy);
}

TEST(I2cGuard, AnotherAddressIsRefusedWithoutBusTraffic) {
  ScriptedBus bus;
  I2cDeviceGuard g(bus, kAddr);
  EXPECT_EQ(g.transfer(0x41, nullptr, 0, nullptr, 0), Status::invalid_argument);
  EXPECT_EQ(bus.transactions(), 0u);
  EXPECT_EQ(g.state(), I2cGuardState::healthy);
}

TEST(I2cGuard, ALineFaultIsRetriedOnceAndAClearedGlitchCostsNothingMore) {
  ScriptedBus bus;
  bus.script = {Status::bus_error, Status::ok, Status::timeout, Status::ok};
  I2cDeviceGuard g(bus, kAddr);
  EXPECT_EQ(use(g), Status::ok);
  EXPECT_EQ(use(g), Status::ok);
  const auto& st = g.stats();
  EXPECT_EQ(st.attempts, 4u);
  EXPECT_EQ(st.retries, 2u);
  EXPECT_EQ(st.bus_errors, 1u);
  EXPECT_EQ(st.timeouts, 1u);
  EXPECT_EQ(st.failures, 0u);  // no back-off: the retry worked
  EXPECT_EQ(g.state(), I2cGuardState::healthy);
  EXPECT_EQ(st.last_failure, static_cast<uint8_t>(Status::timeout));
}

TEST(I2cGuard, ANackIsNotRetriedAndClosesTheOpportunity) {
  ScriptedBus bus;
  bus.script = {Status::nack};
  I2cDeviceGuard g(bus, kAddr);
  EXPECT_EQ(use(g), Status::nack);
  EXPECT_EQ(bus.transactions(), 1u);
  EXPECT_EQ(g.state(), I2cGuardState::backing_off);
  EXPECT_FALSE(g.open());
  // The rest of this opportunity stays off the bus.
  EXPECT_EQ(g.transfer(kAddr, nullptr, 0, nullptr, 0), Status::busy);
  EXPECT_EQ(bus.transactions(), 1u);
  const auto& st = g.stats();
  EXPECT_EQ(st.nacks, 1u);
  EXPECT_EQ(st.retries, 0u);
  EXPECT_EQ(st.failures, 1u);
  EXPECT_EQ(st.refused, 1u);
  EXPECT_EQ(st.consecutive_failures, 1u);
  EXPECT_EQ(g.holdoff(), 1u);
}

TEST(I2cGuard, OtherErrorsCountAsOtherAndAreNotRetried) {
  ScriptedBus bus;
  bus.script = {Status::io_error};
  I2cDeviceGuard g(bus, kAddr);
  EXPECT_EQ(use(g), Status::io_error);
  EXPECT_EQ(g.stats().other_errors, 1u);
  EXPECT_EQ(g.stats().attempts, 1u);
  EXPECT_EQ(g.state(), I2cGuardState::backing_off);
}

TEST(I2cGuard, BackOffSkips1248ThenIsolatesAndProbesEvery16th) {
  ScriptedBus bus;
  bus.otherwise = Status::bus_error;  // SDA held low for good
  I2cDeviceGuard g(bus, kAddr);
  std::vector<int> tried;
  std::vector<size_t> traffic;  // transactions per tried opportunity
  for (int op = 0; op < 70; ++op) {
    const size_t before = bus.transactions();
    const Status s = use(g);
    if (bus.transactions() != before) {
      tried.push_back(op);
      traffic.push_back(bus.transactions() - before);
      EXPECT_EQ(s, Status::bus_error) << op;
    } else {
      EXPECT_EQ(s, Status::busy) << op;
    }
    if (op == 18) {
      EXPECT_EQ(g.state(), I2cGuardState::backing_off);
    }
    if (op == 19) {
      EXPECT_EQ(g.state(), I2cGuardState::isolated);
    }
  }
  // Failures at 0, 2, 5, 10, 19 (skips of 1, 2, 4, 8); the fifth isolates;
  // probes at 35, 51, 67.
  EXPECT_EQ(tried, (std::vector<int>{0, 2, 5, 10, 19, 35, 51, 67}));
  // Two transactions (one retry) while backing off, one per probe.
  EXPECT_EQ(traffic, (std::vector<size_t>{2, 2, 2, 2, 2, 1, 1, 1}));
  const auto& st = g.stats();
  EXPECT_EQ(st.failures, 8u);
  EXPECT_EQ(st.isolations, 1u);
  EXPECT_EQ(st.probes, 3u);
  EXPECT_EQ(st.admitted, 8u);
  EXPECT_EQ(st.skipped, 62u);
  EXPECT_EQ(st.bus_errors, 13u);
  EXPECT_EQ(st.retries, 5u);
  EXPECT_EQ(st.consecutive_failures, 8u);
  EXPECT_EQ(st.state, static_cast<uint8_t>(I2cGuardState::isolated));
  EXPECT_EQ(st.restorations, 0u);
}

TEST(I2cGuard, AProbeThatAnswersRestoresTheDevice) {
  ScriptedBus bus;
  bus.otherwise = Status::nack;  // an unpowered chip
  I2cDeviceGuard g(bus, kAddr);
  int op = 0;
  for (; g.state() != I2cGuardState::isolated; ++op) (void)use(g);
  EXPECT_EQ(op, 20);           // the fifth failure, at opportunity 19
  bus.otherwise = Status::ok;  // powered again
  int refused = 0;
  for (; use(g) != Status::ok; ++op) ++refused;
  EXPECT_EQ(refused, 15);  // the probe at 35
  EXPECT_EQ(g.state(), I2cGuardState::healthy);
  EXPECT_EQ(g.stats().restorations, 1u);
  EXPECT_EQ(g.stats().consecutive_failures, 0u);
  EXPECT_EQ(g.stats().state, static_cast<uint8_t>(I2cGuardState::healthy));
  for (int i = 0; i < 5; ++i) EXPECT_EQ(use(g), Status::ok);  // every opportunity again
}

TEST(I2cGuard, SuccessDuringBackOffForgetsIt) {
  ScriptedBus bus;
  bus.script = {Status::nack, Status::nack};
  I2cDeviceGuard g(bus, kAddr);
  EXPECT_EQ(use(g), Status::nack);  // 0: skip 1
  EXPECT_EQ(use(g), Status::busy);
  EXPECT_EQ(use(g), Status::nack);  // 2: skip 2
  EXPECT_EQ(use(g), Status::busy);
  EXPECT_EQ(use(g), Status::busy);
  EXPECT_EQ(use(g), Status::ok);  // 5: healthy
  EXPECT_EQ(g.state(), I2cGuardState::healthy);
  EXPECT_EQ(g.stats().restorations, 0u);  // it was never isolated
  bus.script = {Status::nack};
  EXPECT_EQ(use(g), Status::nack);  // a new run starts at a skip of 1
  EXPECT_EQ(g.holdoff(), 1u);
}

TEST(I2cGuard, TheBackOffIsCappedAndRetriesAreBounded) {
  ScriptedBus bus;
  bus.otherwise = Status::bus_error;
  I2cGuardConfig cfg;
  cfg.retries = 255;  // asks for too many: kMaxRetries apply
  cfg.backoff_cap = 4;
  cfg.isolate_after = 8;
  cfg.probe_every = 3;
  I2cDeviceGuard g(bus, kAddr, cfg);
  EXPECT_EQ(g.backoff_for(1), 1u);
  EXPECT_EQ(g.backoff_for(3), 4u);
  EXPECT_EQ(g.backoff_for(7), 4u);
  EXPECT_EQ(g.backoff_for(40), 4u);  // no overflow of the shift
  std::vector<int> tried;
  for (int op = 0; op < 45; ++op) {
    const size_t before = bus.transactions();
    (void)use(g);
    const size_t n = bus.transactions() - before;
    EXPECT_LE(n, 1u + I2cDeviceGuard::kMaxRetries);
    if (n) tried.push_back(op);
  }
  // Skips 1, 2, 4, 4, 4, 4, 4, then isolated: every 3rd.
  EXPECT_EQ(tried, (std::vector<int>{0, 2, 5, 10, 15, 20, 25, 30, 33, 36, 39, 42}));
  EXPECT_EQ(g.stats().retries, 8u * I2cDeviceGuard::kMaxRetries);
}

TEST(I2cGuard, ARetryThatKeepsFailingIsOneFailure) {
  ScriptedBus bus;
  bus.script = {Status::bus_error, Status::bus_error};
  I2cDeviceGuard g(bus, kAddr);
  EXPECT_EQ(use(g), Status::bus_error);
  EXPECT_EQ(g.stats().attempts, 2u);
  EXPECT_EQ(g.stats().failures, 1u);
  EXPECT_EQ(g.stats().consecutive_failures, 1u);
}

}  // namespace
