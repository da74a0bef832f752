// hal/crc.hpp: CRC-16/CCITT-FALSE and CRC-32 (IEEE 802.3).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include "firmware/core/crc.hpp"
#include "hal/crc.hpp"

namespace {

constexpr std::array<uint8_t, 9> kCheck = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};

// The catalogue check values, proven at compile time (the header promises
// constexpr use for golden vectors).
static_assert(hal::crc16_ccitt(kCheck.data(), kCheck.size()) == 0x29B1);
static_assert(hal::crc32(kCheck.data(), kCheck.size()) == 0xCBF43926u);

std::vector<uint8_t> bytes_of(const char* s) {
  return std::vector<uint8_t>(reinterpret_cast<const uint8_t*>(s),
                              reinterpret_cast<const uint8_t*>(s) + std::strlen(s));
}

std::vector<uint8_t> pseudo_random(size_t n, uint32_t seed) {
  std::vector<uint8_t> v(n);
  for (auto& b : v) {
    seed = seed * 1664525u + 1013904223u;
    b = static_cast<uint8_t>(seed >> 24);
  }
  return v;
}

TEST(Crc16, CheckValue) { EXPECT_EQ(hal::crc16_ccitt(kCheck.data(), kCheck.size()), 0x29B1); }

TEST(Crc16, OtherKnownVectors) {
  const auto a = bytes_of("A");
  EXPECT_EQ(hal::crc16_ccitt(a.data(), a.size()), 0xB915);
  const auto fox = bytes_of("The quick brown fox jumps over the lazy dog");
  EXPECT_EQ(hal::crc16_ccitt(fox.data(), fox.size()), 0x8FDD);
}

TEST(Crc16, EmptyInputIsTheInitialValue) {
  EXPECT_EQ(hal::crc16_ccitt(nullptr, 0), 0xFFFF);
  EXPECT_EQ(hal::crc16_ccitt_update(0x1234, nullptr, 0), 0x1234);
}

TEST(Crc16, IncrementalEqualsOneShotAtEverySplit) {
  const uint16_t whole = hal::crc16_ccitt(kCheck.data(), kCheck.size());
  for (size_t split = 0; split <= kCheck.size(); ++split) {
    uint16_t c = hal::crc16_ccitt_update(0xFFFF, kCheck.data(), split);
    c = hal::crc16_ccitt_update(c, kCheck.data() + split, kCheck.size() - split);
    EXPECT_EQ(c, whole) << "split at " << split;
  }
}

TEST(Crc16, IncrementalOverManyChunks) {
  const auto data = pseudo_random(1000, 7);
  const uint16_t whole = hal::crc16_ccitt(data.data(), data.size());
  uint16_t c = 0xFFFF;
  size_t off = 0;
  for (size_t chunk = 1; off < data.size(); chunk = chunk % 13 + 1) {
    const size_t n = std::min(chunk, data.size() - off);
    c = hal::crc16_ccitt_update(c, data.data() + off, n);
    off += n;
  }
  EXPECT_EQ(c, whole);
}

TEST(Crc16, DetectsEverySingleBitFlip) {
  auto data = pseudo_random(64, 3);
  const uint16_t good = hal::crc16_ccitt(data.data(), data.size());
  for (size_t i = 0; i < data.size() * 8; ++i) {
    data[i / 8] ^= static_cast<uint8_t>(1u << (i % 8));
    EXPECT_NE(hal::crc16_ccitt(data.data(), data.size()), good) << "bit " << i;
    data[i / 8] ^= static_cast<uint8_t>(1u << (i % 8));
  }
}

TEST(Crc32, CheckValue) { EXPECT_EQ(hal::crc32(kCheck.data(), kCheck.size()), 0xCBF43926u); }

TEST(Crc32, OtherKnownVectors) {
  const auto fox = bytes_of("The quick brown fox jumps over the lazy dog");
  EXPECT_EQ(hal::crc32(fox.data(), fox.size()), 0x414FA339u);
  const uint8_t zero = 0;
  EXPECT_EQ(hal::crc32(&zero, 1), 0xD202EF8Du);
}

TEST(Crc32, EmptyInput) {
  EXPECT_EQ(hal::crc32(nullptr, 0), 0u);
  EXPECT_EQ(hal::crc32_update(hal::crc32_init(), nullptr, 0), 0xFFFFFFFFu);
}

TEST(Crc32, IncrementalEqualsOneShotAtEverySplit) {
  const uint32_t whole = hal::crc32(kCheck.data(), kCheck.size());
  for (size_t split = 0; split <= kCheck.size(); ++split) {
    uint32_t c = hal::crc32_init();
    c = hal::crc32_update(c, kCheck.data(), split);
    c = hal::crc32_update(c, kCheck.data() + split, kCheck.size() - split);
    EXPECT_EQ(hal::crc32_final(c), whole) << "split at " << split;
  }
}

TEST(Crc32, IncrementalOverManyChunks) {
  const auto data = pseudo_random(1000, 11);
  const uint32_t whole = hal::crc32(data.data(), data.size());
  uint32_t c = hal::crc32_init();
  size_t off = 0;
  for (size_t chunk = 1; off < data.size(); chunk = chunk % 17 + 1) {
    const size_t n = std::min(chunk, data.size() - off);
    c = hal::crc32_update(c, data.data() + off, n);
    off += n;
  }
  EXPECT_EQ(hal::crc32_final(c), whole);
}

TEST(Crc, FirmwareAliasesAreTheHalFunctions) {
  EXPECT_EQ(swarmsat::crc16_ccitt(kCheck.data(), kCheck.size()), 0x29B1);
  EXPECT_EQ(swarmsat::crc32(kCheck.data(), kCheck.size()), 0xCBF43926u);
}

}  // namespace
