// hal::Storage over the simulator's NOR array, for tests that cut the power
// at every byte of a write (boot record, command sequence).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hal/storage.hpp"
#include "port_host/sim/devices/nor_flash.hpp"

namespace swarmsat::test {

using swarmsat::sim::NorFlashArray;
using swarmsat::sim::NorGeometry;
using swarmsat::sim::NorResult;

// hal::Storage over the simulator's NOR array: refuses to program a 0 bit
// back to 1 (not_erased), and once the power is gone every call fails.
class NorStorage final : public hal::Storage {
 public:
  explicit NorStorage(NorFlashArray& a) : a_(a) {}
  hal::StorageGeometry geometry() const override {
    const NorGeometry& g = a_.geometry();
    return {g.size, g.page_size, g.erase_size};
  }
  hal::Status read(uint32_t addr, uint8_t* out, size_t len) override {
    if (a_.power_lost()) return hal::Status::io_error;
    return map(a_.read(addr, out, len));
  }
  hal::Status program(uint32_t addr, const uint8_t* data, size_t len) override {
    if (a_.power_lost()) return hal::Status::io_error;
    std::vector<uint8_t> old(len);
    const hal::Status s = map(a_.read(addr, old.data(), len));
    if (s != hal::Status::ok) return s;
    for (size_t i = 0; i < len; ++i)
      if ((old[i] & data[i]) != data[i]) return hal::Status::not_erased;
    return map(a_.program(addr, data, len));
  }
  hal::Status erase(uint32_t addr) override {
    if (a_.power_lost()) return hal::Status::io_error;
    return map(a_.erase_sector(addr));
  }

 private:
  static hal::Status map(NorResult r) {
    switch (r) {
      case NorResult::ok: return hal::Status::ok;
      case NorResult::power_lost: return hal::Status::io_error;
      default: return hal::Status::invalid_argument;
    }
  }
  NorFlashArray& a_;
};

}  // namespace swarmsat::test
