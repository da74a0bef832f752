// A node's internal non-volatile memory (the SAMD51's NVM blocks that hold the
// boot record) on the bus: the NOR array plus the time each operation takes.
#pragma once
#include <cstdint>

#include "hal/status.hpp"
#include "port_host/sim/devices/nor_flash.hpp"

namespace swarmsat::sim {

struct StorageTiming {
  uint32_t program_us = 2500;  // per page-program command
  uint32_t erase_us = 50000;   // per erase unit
};

class StorageDevice {
 public:
  StorageDevice(const NorGeometry& g, const StorageTiming& t, uint64_t seed)
      : array_(g, seed), timing_(t) {}

  hal::Status read(uint32_t addr, uint8_t* out, size_t len) const;
  // Refuses (not_erased) a program that would need a 0 bit to become 1.
  hal::Status program(uint32_t addr, const uint8_t* data, size_t len);
  hal::Status erase(uint32_t addr);

  NorFlashArray& array() { return array_; }
  const StorageTiming& timing() const { return timing_; }

 private:
  static hal::Status map(NorResult r);
  NorFlashArray array_;
  StorageTiming timing_;
};

}  // namespace swarmsat::sim
