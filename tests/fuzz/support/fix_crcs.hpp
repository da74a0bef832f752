// Structure-aware help for the fuzzer: a CRC is a comparison libFuzzer
// rarely solves, so a target may, when its input asks for it, rewrite the
// CRC of every frame-shaped run of bytes in a stream (sync, type, len, then
// len + 2 bytes that fit). The decoder then sees frames whose lengths and
// payloads are whatever the fuzzer made, past the CRC check. Lengths a little
// over kMaxPayload are fixed too, so a decoder that accepted them would be
// caught returning them.
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/crc.hpp"
#include "hal/wire/codec.hpp"

namespace fuzz {

inline void fix_crcs(uint8_t* s, size_t len) {
  using namespace hal::wire;
  size_t pos = 0;
  while (pos + kHeaderSize <= len) {
    if (s[pos] != kSync) {
      ++pos;
      continue;
    }
    const size_t plen = size_t(s[pos + 2]) | (size_t(s[pos + 3]) << 8);
    const size_t total = kHeaderSize + plen + kTrailerSize;
    if (plen > kMaxPayload + 16 || total > len - pos) {
      ++pos;
      continue;
    }
    const uint16_t crc = hal::crc16_ccitt(s + pos + 1, kHeaderSize - 1 + plen);
    s[pos + kHeaderSize + plen] = static_cast<uint8_t>(crc);
    s[pos + kHeaderSize + plen + 1] = static_cast<uint8_t>(crc >> 8);
    pos += total;
  }
}

}  // namespace fuzz
