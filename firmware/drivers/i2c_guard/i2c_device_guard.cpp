#include "firmware/drivers/i2c_guard/i2c_device_guard.hpp"

namespace swarmsat::drivers {
namespace {

bool retryable(Status s) { return s == Status::bus_error || s == Status::timeout; }

}  // namespace

uint32_t I2cDeviceGuard::backoff_for(uint32_t k) const {
  if (k == 0) return 0;
  const uint32_t shift = k - 1 < 16 ? k - 1 : 16;
  const uint32_t b = 1u << shift;
  return b < cfg_.backoff_cap ? b : cfg_.backoff_cap;
}

bool I2cDeviceGuard::admit() {
  if (state_ != I2cGuardState::healthy && holdoff_ > 0) {
    --holdoff_;
    ++stats_.skipped;
    open_ = false;
    return false;
  }
  if (state_ == I2cGuardState::isolated) ++stats_.probes;
  ++stats_.admitted;
  open_ = true;
  return true;
}

void I2cDeviceGuard::count(Status s) {
  ++stats_.attempts;
  switch (s) {
    case Status::ok: ++stats_.ok; return;
    case Status::nack:
    case Status::no_device: ++stats_.nacks; break;
    case Status::bus_error: ++stats_.bus_errors; break;
    case Status::timeout: ++stats_.timeouts; break;
    default: ++stats_.other_errors; break;
  }
  stats_.last_failure = static_cast<uint8_t>(s);
}

void I2cDeviceGuard::on_success() {
  if (state_ == I2cGuardState::isolated) ++stats_.restorations;
  state_ = I2cGuardState::healthy;
  holdoff_ = 0;
  stats_.consecutive_failures = 0;
  stats_.state = static_cast<uint8_t>(state_);
}

void I2cDeviceGuard::on_failure() {
  ++stats_.failures;
  if (stats_.consecutive_failures < 0xFFFFFFFFu) ++stats_.consecutive_failures;
  const uint32_t k = stats_.consecutive_failures;
  const uint32_t isolate_after = cfg_.isolate_after ? cfg_.isolate_after : 1;
  if (k >= isolate_after) {
    if (state_ != I2cGuardState::isolated) ++stats_.isolations;
    state_ = I2cGuardState::isolated;
    holdoff_ = cfg_.probe_every > 1 ? cfg_.probe_every - 1u : 0u;
  } else {
    state_ = I2cGuardState::backing_off;
    holdoff_ = backoff_for(k);
  }
  stats_.state = static_cast<uint8_t>(state_);
  open_ = false;  // the rest of this opportunity stays off the bus
}

Status I2cDeviceGuard::transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                                size_t rlen) {
  ++stats_.calls;
  if (addr != address_) return Status::invalid_argument;
  if (!open_) {
    ++stats_.refused;
    return Status::busy;
  }
  // A probe of an isolated device is one transaction; otherwise a bounded
  // number of immediate retries of a line fault.
  const uint8_t cap = cfg_.retries < kMaxRetries ? cfg_.retries : kMaxRetries;
  const uint8_t retries = state_ == I2cGuardState::isolated ? 0 : cap;
  Status s = Status::ok;
  for (uint8_t attempt = 0; attempt <= retries; ++attempt) {
    if (attempt > 0) ++stats_.retries;
    s = bus_.transfer(addr, wdata, wlen, rdata, rlen);
    count(s);
    if (s == Status::ok) {
      on_success();
      return s;
    }
    if (!retryable(s)) break;
  }
  if (s == Status::invalid_argument) return s;  // the caller's mistake, not the device's
  on_failure();
  return s;
}

}  // namespace swarmsat::drivers
