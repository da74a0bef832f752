#include "port_host/sim/devices/storage_device.hpp"

#include <vector>

namespace swarmsat::sim {

hal::Status StorageDevice::map(NorResult r) {
  switch (r) {
    case NorResult::ok: return hal::Status::ok;
    case NorResult::out_of_range:
    case NorResult::misaligned:
    case NorResult::crosses_page: return hal::Status::invalid_argument;
    case NorResult::power_lost: return hal::Status::io_error;
  }
  return hal::Status::io_error;
}

hal::Status StorageDevice::read(uint32_t addr, uint8_t* out, size_t len) const {
  return map(array_.read(addr, out, len));
}

hal::Status StorageDevice::program(uint32_t addr, const uint8_t* data, size_t len) {
  std::vector<uint8_t> old(len);
  const hal::Status s = map(array_.read(addr, old.data(), len));
  if (s != hal::Status::ok) return s;
  for (size_t i = 0; i < len; ++i)
    if ((old[i] & data[i]) != data[i]) return hal::Status::not_erased;
  return map(array_.program(addr, data, len));
}

hal::Status StorageDevice::erase(uint32_t addr) { return map(array_.erase_sector(addr)); }

}  // namespace swarmsat::sim
