// CRC-16/CCITT-FALSE and CRC-32 (IEEE 802.3), bitwise and table-free so the
// code is small on the board and usable in constexpr golden vectors.
// Check values ("123456789"): CRC-16/CCITT-FALSE 0x29B1, CRC-32 0xCBF43926.
#pragma once
#include <cstddef>
#include <cstdint>

namespace hal {

constexpr uint16_t crc16_ccitt_update(uint16_t crc, const uint8_t* data, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(data[i]) << 8));
    for (int b = 0; b < 8; ++b) {
      crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

constexpr uint16_t crc16_ccitt(const uint8_t* data, size_t len) {
  return crc16_ccitt_update(0xFFFFu, data, len);
}

// Running form: start with crc32_init(), feed, finish with crc32_final().
constexpr uint32_t crc32_init() { return 0xFFFFFFFFu; }
constexpr uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return crc;
}
constexpr uint32_t crc32_final(uint32_t crc) { return crc ^ 0xFFFFFFFFu; }

constexpr uint32_t crc32(const uint8_t* data, size_t len) {
  return crc32_final(crc32_update(crc32_init(), data, len));
}

}  // namespace hal
