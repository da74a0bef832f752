// One I2C bus of a node at the bus level (docs/i2c-fault-isolation.md): the
// devices on it by 7-bit address, the state of its SDA line, and the
// backend's bus recovery, as the node's I2C master would do it.
//
// A device that holds SDA low stalls the whole bus, as on a real one: while
// SDA is low no START can be made, so every transaction, to any address,
// fails. The backend notices (the SERCOM's BUSERR/ARBLOST, a START that
// never completes), attempts the standard recovery — SCL clocked up to nine
// times until SDA reads high, then a STOP — and reports the transaction as
// bus_error (hal::I2cBus's contract); a recovery that freed the line makes
// the next transaction work again. Two kinds of fault:
//   releasable  a slave stopped mid-byte (a master reset, a glitch on SCL)
//               that drives a 0 bit; each SCL pulse shifts one of its bits
//               out, and after `release_after_pulses` (1..9 for a byte and
//               its ACK) it lets go. One recovery frees it (pulses beyond 9
//               carry over to the next recovery).
//   latched     a slave whose interface is latched up (a single-event
//               upset): it holds SDA whatever the clock, until its power is
//               cycled, clear_sda_fault() here. Every recovery fails.
// Nothing takes simulated time: the bus timeout and the recovery's ~100 µs
// of bit-banging are below the simulator's resolution of interest.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "hal/status.hpp"

namespace swarmsat::sim {

class I2cModel {
 public:
  virtual ~I2cModel() = default;
  // Write wlen bytes then read rlen; ok, nack or bus_error.
  virtual hal::Status transfer(uint64_t now_us, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                               size_t rlen) = 0;
};

enum class SdaFault : uint8_t { none, releasable, latched };

struct I2cBusModelStats {
  uint64_t transactions = 0;       // transactions addressed on this bus
  uint64_t nacks = 0;              // no device at the address
  uint64_t stuck = 0;              // transactions that found SDA held low (bus_error)
  uint64_t recovery_attempts = 0;  // the backend's SCL clocking + STOP
  uint64_t recoveries = 0;         // ... that left SDA high
  uint64_t recovery_pulses = 0;    // SCL pulses clocked by the recoveries
  uint64_t faults = 0;             // hold_sda_low() calls
};

class I2cBusModel {
 public:
  static constexpr uint32_t kRecoveryPulses = 9;

  // A device at an address: owned by the bus, or owned by the caller.
  void attach(uint8_t addr, std::unique_ptr<I2cModel> m);
  void attach(uint8_t addr, I2cModel& m) { devices_[addr] = &m; }
  I2cModel* device(uint8_t addr) const;

  // Faults. A releasable fault lets go after release_after_pulses SCL
  // pulses in total (at least 1); a latched one never does.
  void hold_sda_low(SdaFault kind, uint32_t release_after_pulses = 1);
  // SDA let go without a recovery (the culprit's power cycled).
  void clear_sda_fault();
  bool sda_low() const { return fault_ != SdaFault::none; }
  SdaFault sda_fault() const { return fault_; }

  // One transaction as the node's backend makes it: SDA held low ->
  // recovery attempt -> bus_error; otherwise the device at addr answers,
  // nack when there is none.
  hal::Status transfer(uint64_t now_us, uint8_t addr, const uint8_t* wdata, size_t wlen,
                       uint8_t* rdata, size_t rlen);

  // The backend's recovery: SCL pulsed while SDA reads low, at most nine
  // times, then a STOP. true when SDA ends high.
  bool recover();

  const I2cBusModelStats& stats() const { return stats_; }

 private:
  std::map<uint8_t, I2cModel*> devices_;
  std::vector<std::unique_ptr<I2cModel>> owned_;
  SdaFault fault_ = SdaFault::none;
  uint32_t pulses_to_release_ = 0;
  I2cBusModelStats stats_;
};

}  // namespace swarmsat::sim
