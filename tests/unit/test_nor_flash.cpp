// port_host/sim/devices/nor_flash.hpp: what programming and erasing NOR cells
// physically do, including an interrupted operation.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "port_host/sim/devices/nor_flash.hpp"

namespace {

using swarmsat::sim::NorFlashArray;
using swarmsat::sim::NorGeometry;
using swarmsat::sim::NorResult;

const NorGeometry kGeo{4096, 256, 1024};  // 4 sectors of 4 pages

std::vector<uint8_t> read(const NorFlashArray& a, uint32_t addr, size_t len) {
  std::vector<uint8_t> v(len);
  EXPECT_EQ(a.read(addr, v.data(), len), NorResult::ok);
  return v;
}

// Every bit of `got` is either its old value or its new value.
bool is_mix(uint8_t got, uint8_t old_v, uint8_t new_v) {
  return ((got ^ old_v) & ~(old_v ^ new_v) & 0xFF) == 0;
}

TEST(NorFlash, StartsErased) {
  NorFlashArray a(kGeo);
  EXPECT_EQ(a.contents().size(), kGeo.size);
  for (uint8_t b : a.contents()) ASSERT_EQ(b, 0xFF);
  EXPECT_EQ(a.work_bytes(), 0u);
  EXPECT_FALSE(a.power_lost());
}

TEST(NorFlash, ProgramOnlyClearsBits) {
  NorFlashArray a(kGeo);
  const uint8_t first[] = {0x0F, 0xF0, 0x00, 0xAA};
  ASSERT_EQ(a.program(10, first, 4), NorResult::ok);
  EXPECT_EQ(read(a, 10, 4), (std::vector<uint8_t>{0x0F, 0xF0, 0x00, 0xAA}));
  // A second program ANDs: it cannot bring a 0 back to 1.
  const uint8_t second[] = {0xFF, 0x3C, 0xFF, 0x55};
  ASSERT_EQ(a.program(10, second, 4), NorResult::ok);
  EXPECT_EQ(read(a, 10, 4), (std::vector<uint8_t>{0x0F, 0x30, 0x00, 0x00}));
  // Neighbours untouched.
  EXPECT_EQ(read(a, 9, 1)[0], 0xFF);
  EXPECT_EQ(read(a, 14, 1)[0], 0xFF);
}

TEST(NorFlash, EraseSetsTheWholeSectorAndOnlyIt) {
  NorFlashArray a(kGeo);
  std::vector<uint8_t> zeros(kGeo.page_size, 0x00);
  for (uint32_t p = 0; p < kGeo.size; p += kGeo.page_size)
    ASSERT_EQ(a.program(p, zeros.data(), zeros.size()), NorResult::ok);
  ASSERT_EQ(a.erase_sector(1024), NorResult::ok);
  for (uint32_t i = 0; i < kGeo.size; ++i) {
    const bool in_sector = i >= 1024 && i < 2048;
    ASSERT_EQ(a.contents()[i], in_sector ? 0xFF : 0x00) << "byte " << i;
  }
}

TEST(NorFlash, ProgramCrossingAPageIsRefusedAndChangesNothing) {
  NorFlashArray a(kGeo);
  const uint8_t data[4] = {0, 0, 0, 0};
  EXPECT_EQ(a.program(254, data, 4), NorResult::crosses_page);
  for (uint8_t b : a.contents()) ASSERT_EQ(b, 0xFF);
  EXPECT_EQ(a.programs(), 0u);
  EXPECT_EQ(a.program(252, data, 4), NorResult::ok);  // up to the page end is fine
  EXPECT_EQ(a.program(256, data, 4), NorResult::ok);  // from the next page start too
  std::vector<uint8_t> page(kGeo.page_size, 0);
  EXPECT_EQ(a.program(512, page.data(), page.size()), NorResult::ok);
  EXPECT_EQ(a.program(513, page.data(), page.size()), NorResult::crosses_page);
}

TEST(NorFlash, OutOfRangeIsRefused) {
  NorFlashArray a(kGeo);
  uint8_t buf[8] = {};
  EXPECT_EQ(a.read(kGeo.size - 4, buf, 8), NorResult::out_of_range);
  EXPECT_EQ(a.read(kGeo.size + 1, buf, 0), NorResult::out_of_range);
  EXPECT_EQ(a.read(kGeo.size - 8, buf, 8), NorResult::ok);
  EXPECT_EQ(a.program(kGeo.size - 2, buf, 4), NorResult::out_of_range);
  EXPECT_EQ(a.program(0xFFFFFFFFu, buf, 2), NorResult::out_of_range);
  EXPECT_EQ(a.erase_sector(kGeo.size), NorResult::out_of_range);
}

TEST(NorFlash, MisalignedEraseIsRefusedAndChangesNothing) {
  NorFlashArray a(kGeo);
  const uint8_t zero = 0;
  ASSERT_EQ(a.program(1500, &zero, 1), NorResult::ok);
  EXPECT_EQ(a.erase_sector(1025), NorResult::misaligned);
  EXPECT_EQ(a.erase_sector(512), NorResult::misaligned);  // page-aligned is not enough
  EXPECT_EQ(read(a, 1500, 1)[0], 0x00);
  EXPECT_EQ(a.erases(), 0u);
}

// Old contents with ones and zeros, new data with both too, so that an
// interrupted byte can show a real mix.
struct CutProgram {
  std::vector<uint8_t> old_v, new_v, got;
  bool lost = false;
  NorResult result = NorResult::ok;
  uint64_t work = 0;
};

CutProgram cut_program(uint64_t seed, uint64_t cut_after, size_t len = 32) {
  NorFlashArray a(kGeo, seed);
  CutProgram c;
  c.old_v.resize(len);
  c.new_v.resize(len);
  for (size_t i = 0; i < len; ++i) {
    c.old_v[i] = static_cast<uint8_t>(0xF0 | (i * 7));  // what a first program left
    c.new_v[i] = static_cast<uint8_t>(0x0F ^ (i * 13));
  }
  EXPECT_EQ(a.program(256, c.old_v.data(), len), NorResult::ok);
  for (size_t i = 0; i < len; ++i) c.old_v[i] = read(a, 256 + static_cast<uint32_t>(i), 1)[0];
  const uint64_t before = a.work_bytes();
  a.arm_power_cut(cut_after);
  c.result = a.program(256, c.new_v.data(), len);
  c.lost = a.power_lost();
  c.work = a.work_bytes() - before;
  c.got = read(a, 256, len);
  for (size_t i = 0; i < len; ++i) c.new_v[i] &= c.old_v[i];  // what a full program gives
  return c;
}

TEST(NorFlash, PowerCutDuringProgramLeavesOneMixedByteAndTheRestUntouched) {
  for (uint64_t k = 0; k < 32; ++k) {
    SCOPED_TRACE(testing::Message() << "cut after " << k);
    const CutProgram c = cut_program(5 + k, k);
    EXPECT_EQ(c.result, NorResult::power_lost);
    EXPECT_TRUE(c.lost);
    EXPECT_EQ(c.work, k);  // only the finished bytes count
    for (size_t i = 0; i < k; ++i) EXPECT_EQ(c.got[i], c.new_v[i]) << "done byte " << i;
    EXPECT_TRUE(is_mix(c.got[k], c.old_v[k], c.new_v[k])) << "interrupted byte";
    for (size_t i = k + 1; i < c.got.size(); ++i) EXPECT_EQ(c.got[i], c.old_v[i]) << "byte " << i;
  }
}

TEST(NorFlash, InterruptedByteIsSometimesNeitherOldNorNew) {
  int mixed = 0;
  for (uint64_t seed = 1; seed <= 64; ++seed) {
    const CutProgram c = cut_program(seed, 3);
    ASSERT_TRUE(is_mix(c.got[3], c.old_v[3], c.new_v[3]));
    if (c.got[3] != c.old_v[3] && c.got[3] != c.new_v[3]) ++mixed;
  }
  EXPECT_GT(mixed, 0);
}

TEST(NorFlash, SameSeedSameDamage) {
  const CutProgram a = cut_program(42, 9), b = cut_program(42, 9);
  EXPECT_EQ(a.got, b.got);
}

TEST(NorFlash, PowerCutDuringEraseLeavesASupersetOfTheOldBits) {
  for (uint64_t k : {0ull, 1ull, 100ull, 511ull, 1023ull}) {
    SCOPED_TRACE(testing::Message() << "cut after " << k);
    NorFlashArray a(kGeo, 17 + k);
    std::vector<uint8_t> pattern(kGeo.page_size);
    for (size_t i = 0; i < pattern.size(); ++i) pattern[i] = static_cast<uint8_t>(i * 37);
    for (uint32_t p = 0; p < kGeo.size; p += kGeo.page_size)
      ASSERT_EQ(a.program(p, pattern.data(), pattern.size()), NorResult::ok);
    const std::vector<uint8_t> old = a.contents();
    a.arm_power_cut(k);
    EXPECT_EQ(a.erase_sector(2048), NorResult::power_lost);
    const std::vector<uint8_t>& now = a.contents();
    for (uint32_t i = 0; i < kGeo.size; ++i) {
      if (i >= 2048 && i < 2048 + k) {
        ASSERT_EQ(now[i], 0xFF) << "erased byte " << i;
      } else if (i == 2048 + k) {
        ASSERT_EQ(now[i] & old[i], old[i]) << "interrupted byte only gains ones";
      } else {
        ASSERT_EQ(now[i], old[i]) << "byte " << i;
      }
    }
  }
}

TEST(NorFlash, AfterPowerLossNothingWorksUntilItIsRestored) {
  NorFlashArray a(kGeo);
  const uint8_t zero[2] = {0, 0};
  a.arm_power_cut(0);
  EXPECT_EQ(a.program(0, zero, 2), NorResult::power_lost);
  const std::vector<uint8_t> after_cut = a.contents();
  EXPECT_EQ(a.program(100, zero, 2), NorResult::power_lost);
  EXPECT_EQ(a.erase_sector(0), NorResult::power_lost);
  EXPECT_EQ(a.contents(), after_cut);
  a.restore_power();
  EXPECT_FALSE(a.power_lost());
  EXPECT_EQ(a.program(100, zero, 2), NorResult::ok);
  EXPECT_EQ(read(a, 100, 2), (std::vector<uint8_t>{0, 0}));
  // Restoring also disarms: a long erase now runs to the end.
  EXPECT_EQ(a.erase_sector(0), NorResult::ok);
}

TEST(NorFlash, CutCountdownSpansOperations) {
  NorFlashArray a(kGeo, 3);
  std::vector<uint8_t> zeros(64, 0);
  a.arm_power_cut(100);
  ASSERT_EQ(a.program(0, zeros.data(), 64), NorResult::ok);  // 64 of 100
  ASSERT_EQ(a.program(256, zeros.data(), 64), NorResult::power_lost);  // dies at byte 36
  EXPECT_EQ(a.work_bytes(), 100u);
  for (uint32_t i = 256; i < 256 + 36; ++i) ASSERT_EQ(a.contents()[i], 0x00);
  for (uint32_t i = 256 + 37; i < 256 + 64; ++i) ASSERT_EQ(a.contents()[i], 0xFF);
}

TEST(NorFlash, ACutArmedPastTheOperationDoesNotStrike) {
  NorFlashArray a(kGeo);
  a.arm_power_cut(kGeo.erase_size);
  EXPECT_EQ(a.erase_sector(0), NorResult::ok);  // exactly erase_size bytes of work
  EXPECT_FALSE(a.power_lost());
  const uint8_t zero = 0;
  EXPECT_EQ(a.program(0, &zero, 1), NorResult::power_lost);  // the next byte
}

TEST(NorFlash, WearCounters) {
  NorFlashArray a(kGeo);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(a.erase_sector(1024), NorResult::ok);
  ASSERT_EQ(a.erase_sector(0), NorResult::ok);
  const uint8_t data[10] = {};
  ASSERT_EQ(a.program(0, data, 10), NorResult::ok);
  ASSERT_EQ(a.program(300, data, 5), NorResult::ok);
  EXPECT_EQ(a.sector_erases(), (std::vector<uint32_t>{1, 3, 0, 0}));
  EXPECT_EQ(a.erases(), 4u);
  EXPECT_EQ(a.programs(), 2u);
  EXPECT_EQ(a.work_bytes(), 4u * kGeo.erase_size + 15u);
  // Refused operations wear nothing.
  EXPECT_EQ(a.erase_sector(1), NorResult::misaligned);
  EXPECT_EQ(a.program(255, data, 2), NorResult::crosses_page);
  EXPECT_EQ(a.erases(), 4u);
  EXPECT_EQ(a.programs(), 2u);
}

}  // namespace
