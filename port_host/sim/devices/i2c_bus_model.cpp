#include "port_host/sim/devices/i2c_bus_model.hpp"

#include <utility>

namespace swarmsat::sim {

void I2cBusModel::attach(uint8_t addr, std::unique_ptr<I2cModel> m) {
  devices_[addr] = m.get();
  owned_.push_back(std::move(m));
}

I2cModel* I2cBusModel::device(uint8_t addr) const {
  const auto it = devices_.find(addr);
  return it == devices_.end() ? nullptr : it->second;
}

void I2cBusModel::hold_sda_low(SdaFault kind, uint32_t release_after_pulses) {
  ++stats_.faults;
  fault_ = kind;
  pulses_to_release_ = release_after_pulses > 0 ? release_after_pulses : 1;
}

void I2cBusModel::clear_sda_fault() {
  fault_ = SdaFault::none;
  pulses_to_release_ = 0;
}

bool I2cBusModel::recover() {
  ++stats_.recovery_attempts;
  for (uint32_t i = 0; i < kRecoveryPulses && sda_low(); ++i) {
    ++stats_.recovery_pulses;
    if (fault_ == SdaFault::releasable && --pulses_to_release_ == 0) fault_ = SdaFault::none;
  }
  // The STOP: with SDA free every slave's interface resets; with SDA held
  // the STOP cannot be made.
  if (sda_low()) return false;
  ++stats_.recoveries;
  return true;
}

hal::Status I2cBusModel::transfer(uint64_t now_us, uint8_t addr, const uint8_t* wdata, size_t wlen,
                                  uint8_t* rdata, size_t rlen) {
  ++stats_.transactions;
  if (sda_low()) {
    ++stats_.stuck;
    (void)recover();
    return hal::Status::bus_error;
  }
  I2cModel* m = device(addr);
  if (!m) {
    ++stats_.nacks;
    return hal::Status::nack;
  }
  return m->transfer(now_us, wdata, wlen, rdata, rlen);
}

}  // namespace swarmsat::sim
