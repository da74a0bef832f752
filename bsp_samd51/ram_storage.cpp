#include "bsp_samd51/ram_storage.hpp"

#include "firmware/core/invariant.hpp"

namespace swarmsat::bsp {

RamStorage::RamStorage(uint8_t* mem, uint32_t size, bool erase_first) : mem_(mem), size_(size) {
  SWARMSAT_INVARIANT(mem != nullptr && size != 0 && size % kEraseSize == 0);
  if (erase_first)
    for (uint32_t i = 0; i < size_; ++i) mem_[i] = 0xFF;
}

hal::Status RamStorage::read(uint32_t addr, uint8_t* out, size_t len) {
  if ((out == nullptr && len != 0) || !in_range(addr, len)) return hal::Status::invalid_argument;
  for (size_t i = 0; i < len; ++i) out[i] = mem_[addr + i];
  return hal::Status::ok;
}

hal::Status RamStorage::program(uint32_t addr, const uint8_t* data, size_t len) {
  if ((data == nullptr && len != 0) || !in_range(addr, len)) return hal::Status::invalid_argument;
  if (len == 0) return hal::Status::ok;
  if (addr / kPageSize != (addr + len - 1) / kPageSize) return hal::Status::invalid_argument;
  // All or nothing: refuse before changing a byte if any 0 bit would become 1.
  for (size_t i = 0; i < len; ++i)
    if ((mem_[addr + i] & data[i]) != data[i]) return hal::Status::not_erased;
  for (size_t i = 0; i < len; ++i) mem_[addr + i] = static_cast<uint8_t>(mem_[addr + i] & data[i]);
  return hal::Status::ok;
}

hal::Status RamStorage::erase(uint32_t addr) {
  if (addr % kEraseSize != 0 || !in_range(addr, kEraseSize)) return hal::Status::invalid_argument;
  for (uint32_t i = 0; i < kEraseSize; ++i) mem_[addr + i] = 0xFF;
  return hal::Status::ok;
}

}  // namespace swarmsat::bsp
