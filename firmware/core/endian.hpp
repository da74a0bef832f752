// Little-endian load and store of 32-bit fields in byte records (boot record,
// sequence store): one definition, no alignment or host-order assumptions.
#pragma once
#include <cstdint>

namespace swarmsat {

constexpr void store_le32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

constexpr uint32_t load_le32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

}  // namespace swarmsat
