// Fault isolation for one device on a shared I2C bus (docs/i2c-fault-isolation.md).
//
// An I2cDeviceGuard stands between a driver and the bus for one 7-bit
// address: the driver is built on the guard (it is a hal::I2cBus) and every
// one of its transfers goes through it. The guard
//   - counts every transaction it puts on the bus, failures by kind (nack,
//     bus_error, timeout, other);
//   - retries a transfer that failed with bus_error or timeout at most
//     `retries` times at once (the backend has already tried to recover the
//     bus; one more go tells a cleared glitch from a stuck device), never a
//     nack (an absent chip stays absent for microseconds);
//   - after a transfer that still fails, closes: the device's user gets
//     Status::busy for every further transfer, with no bus traffic, until
//     its next opportunity is admitted;
//   - backs off exponentially, in opportunities: the user calls admit() once
//     per use of the device (a dosimeter reading, a poll); after the k-th
//     consecutive failed transfer the next min(2^(k-1), backoff_cap)
//     opportunities are refused (1, 2, 4, 8 with the defaults);
//   - isolates the device after `isolate_after` consecutive failed transfers
//     (5): from then on only one opportunity in `probe_every` (16) is
//     admitted, as a probe whose transfers are never retried;
//   - restores the device on its first successful transfer: the failure run
//     ends, the back-off is forgotten, an isolation is counted as restored.
//
// Worst case, a device that fails everything costs the bus (1 + retries)
// transactions per admitted opportunity, each bounded by the backend's
// timeout and its recovery, and one transaction per probe once isolated; the
// other devices on the bus and the scheduler never wait for it. Nothing here
// loops beyond the retries, waits or allocates.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "hal/i2c.hpp"

namespace swarmsat::drivers {

struct I2cGuardConfig {
  uint8_t retries = 1;        // immediate retries after bus_error / timeout (at most kMaxRetries)
  uint8_t backoff_cap = 8;    // the longest back-off, in refused opportunities
  uint8_t isolate_after = 5;  // consecutive failed transfers that isolate the device
  uint16_t probe_every = 16;  // isolated: one admitted opportunity (a probe) in this many
};

enum class I2cGuardState : uint8_t {
  healthy = 0,      // every opportunity admitted, transfers go through
  backing_off = 1,  // failed lately: opportunities refused until the back-off ends
  isolated = 2,     // failed isolate_after times in a row: probed at the slow rate only
};

constexpr const char* to_string(I2cGuardState s) {
  switch (s) {
    case I2cGuardState::healthy: return "healthy";
    case I2cGuardState::backing_off: return "backing_off";
    case I2cGuardState::isolated: return "isolated";
  }
  return "unknown";
}

struct I2cGuardStats {
  uint32_t calls = 0;                 // transfer() calls by the device's driver
  uint32_t attempts = 0;              // transactions put on the bus (first tries and retries)
  uint32_t ok = 0;                    // transactions that succeeded
  uint32_t nacks = 0;                 // failed transactions by kind: nack or no_device
  uint32_t bus_errors = 0;            //   stuck line, arbitration loss, protocol fault
  uint32_t timeouts = 0;              //   a bus flag that never came
  uint32_t other_errors = 0;          //   anything else (io_error on the host's link, ...)
  uint32_t retries = 0;               // transactions that were immediate retries
  uint32_t failures = 0;              // calls that failed after their retries (these back off)
  uint32_t refused = 0;               // calls answered busy without bus traffic (closed)
  uint32_t admitted = 0;              // opportunities admitted (probes included)
  uint32_t skipped = 0;               // opportunities refused (backing off or isolated)
  uint32_t probes = 0;                // opportunities admitted as probes of an isolated device
  uint32_t isolations = 0;            // times the device was isolated
  uint32_t restorations = 0;          // times an isolated device answered again
  uint32_t consecutive_failures = 0;  // the current failure run (0: healthy)
  uint8_t state = 0;                  // I2cGuardState
  uint8_t last_failure = 0;           // hal::Status of the latest failed transaction
};

class I2cDeviceGuard final : public hal::I2cBus {
 public:
  static constexpr uint8_t kMaxRetries = 3;

  I2cDeviceGuard(hal::I2cBus& bus, uint8_t address, const I2cGuardConfig& cfg = {})
      : bus_(bus), address_(address), cfg_(cfg) {}
  I2cDeviceGuard(const I2cDeviceGuard&) = delete;
  I2cDeviceGuard& operator=(const I2cDeviceGuard&) = delete;

  // One opportunity to use the device. true: go ahead, transfers go to the
  // bus (a probe when isolated); false: the device is held back, do not use
  // it this time (its transfers would be refused anyway).
  bool admit();

  // The device's transfer. invalid_argument for another address (a guard
  // is one device); busy, without bus traffic, while closed; else the bus's
  // status after at most `retries` immediate retries.
  Status transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                  size_t rlen) override;

  I2cGuardState state() const { return state_; }
  // Whether a transfer now would reach the bus.
  bool open() const { return open_; }
  // Opportunities still to be refused before the next admitted one.
  uint32_t holdoff() const { return holdoff_; }
  uint8_t address() const { return address_; }
  const I2cGuardConfig& config() const { return cfg_; }
  const I2cGuardStats& stats() const { return stats_; }

  // The back-off after the k-th consecutive failure (k >= 1), in refused
  // opportunities, before isolation: min(2^(k-1), backoff_cap).
  uint32_t backoff_for(uint32_t k) const;

 private:
  void count(Status s);
  void on_success();
  void on_failure();

  hal::I2cBus& bus_;
  uint8_t address_;
  I2cGuardConfig cfg_;
  I2cGuardState state_ = I2cGuardState::healthy;
  bool open_ = true;
  uint32_t holdoff_ = 0;
  I2cGuardStats stats_;
};

}  // namespace swarmsat::drivers
