// port_host/sim/devices/spi_nor_model: the W25Q128JV-class SPI NOR model at
// the command level: identification, the status register (BUSY / WEL),
// NOR program/erase semantics, page wrap, timing in simulated time,
// power-down, interrupted operations and persistence.
#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <vector>

#include "port_host/sim/devices/spi_nor_model.hpp"

namespace {

using swarmsat::sim::SpiNorCutMode;
using swarmsat::sim::SpiNorImage;
using swarmsat::sim::SpiNorModel;
using swarmsat::sim::SpiNorModelConfig;
using Bytes = std::vector<uint8_t>;

constexpr uint8_t kBusy = SpiNorModel::kStatusBusy;
constexpr uint8_t kWel = SpiNorModel::kStatusWel;

SpiNorModelConfig small(uint64_t seed = 1) {
  SpiNorModelConfig c;
  c.size = 64 * 1024;
  c.seed = seed;
  return c;
}

// One transaction; returns what came back on MISO.
Bytes xfer(SpiNorModel& m, uint64_t t, const Bytes& tx) {
  Bytes rx(tx.size(), 0xEE);
  m.transfer(t, tx.data(), rx.data(), tx.size());
  return rx;
}

Bytes addr_cmd(uint8_t cmd, uint32_t addr, const Bytes& data = {}) {
  Bytes b(4 + data.size());
  b[0] = cmd;
  b[1] = uint8_t(addr >> 16);
  b[2] = uint8_t(addr >> 8);
  b[3] = uint8_t(addr);
  for (size_t i = 0; i < data.size(); ++i) b[4 + i] = data[i];
  return b;
}

uint8_t status(SpiNorModel& m, uint64_t t) { return xfer(m, t, {0x05, 0x00})[1]; }

Bytes read(SpiNorModel& m, uint64_t t, uint32_t addr, size_t n) {
  Bytes rx = xfer(m, t, addr_cmd(0x03, addr, Bytes(n, 0)));
  return Bytes(rx.begin() + 4, rx.end());
}

// WREN + page program; returns the time BUSY clears.
uint64_t program(SpiNorModel& m, uint64_t t, uint32_t addr, const Bytes& data) {
  xfer(m, t, {0x06});
  xfer(m, t, addr_cmd(0x02, addr, data));
  return m.busy_until_us();
}

uint64_t erase(SpiNorModel& m, uint64_t t, uint32_t addr, uint8_t cmd = 0x20) {
  xfer(m, t, {0x06});
  xfer(m, t, addr_cmd(cmd, addr));
  return m.busy_until_us();
}

// Every bit of `got` is its old or its new value.
bool is_mix(uint8_t got, uint8_t old_v, uint8_t new_v) { return ((got ^ old_v) & ~(old_v ^ new_v) & 0xFF) == 0; }

TEST(SpiNorModel, JedecIdGivesManufacturerTypeAndCapacity) {
  SpiNorModel big;  // the default: a 16 MiB W25Q128JV-IQ
  EXPECT_EQ(xfer(big, 0, {0x9F, 0, 0, 0}), (Bytes{0xFF, 0xEF, 0x40, 0x18}));
  EXPECT_EQ(big.size(), 16u << 20);
  EXPECT_EQ(big.sector_count(), 4096u);
  SpiNorModel m(small());
  EXPECT_EQ(xfer(m, 0, {0x9F, 0, 0, 0}), (Bytes{0xFF, 0xEF, 0x40, 0x10}));
  EXPECT_EQ(m.sector_count(), 16u);
  // Release power-down with three dummies answers the device ID (0x17 for the 128 Mbit part).
  EXPECT_EQ(xfer(big, 0, {0xAB, 0, 0, 0, 0})[4], 0x17);
}

TEST(SpiNorModel, StartsErasedWithEverythingClear) {
  SpiNorModel m(small());
  EXPECT_EQ(status(m, 0), 0);
  for (uint8_t b : m.cells()) ASSERT_EQ(b, 0xFF);
  for (uint32_t w : m.sector_erases()) EXPECT_EQ(w, 0u);
}

TEST(SpiNorModel, WriteEnableLatchSetsAndClears) {
  SpiNorModel m(small());
  xfer(m, 0, {0x06});
  EXPECT_EQ(status(m, 0), kWel);
  xfer(m, 0, {0x04});
  EXPECT_EQ(status(m, 0), 0);
  // A program clears it when it ends; during it BUSY and WEL both read 1.
  const uint64_t done = program(m, 100, 0, {0x00});
  EXPECT_EQ(status(m, 100), kBusy | kWel);
  EXPECT_EQ(status(m, done - 1), kBusy | kWel);
  EXPECT_EQ(status(m, done), 0);
}

TEST(SpiNorModel, ProgramAndEraseNeedWriteEnable) {
  SpiNorModel m(small());
  xfer(m, 0, addr_cmd(0x02, 0, {0x00}));
  xfer(m, 0, addr_cmd(0x20, 0));
  EXPECT_EQ(m.counters().ignored_no_wel, 2u);
  EXPECT_EQ(read(m, 0, 0, 1), Bytes{0xFF});
  EXPECT_EQ(m.sector_erases()[0], 0u);
  EXPECT_FALSE(m.busy(0));
}

TEST(SpiNorModel, ProgramOnlyClearsBits) {
  SpiNorModel m(small());
  uint64_t t = program(m, 0, 10, {0x0F, 0xF0, 0x00, 0xAA});
  EXPECT_EQ(read(m, t, 10, 4), (Bytes{0x0F, 0xF0, 0x00, 0xAA}));
  t = program(m, t, 10, {0xFF, 0x3C, 0xFF, 0x55});
  EXPECT_EQ(read(m, t, 9, 6), (Bytes{0xFF, 0x0F, 0x30, 0x00, 0x00, 0xFF}));
  EXPECT_EQ(m.counters().programs_over_unerased, 1u);
}

TEST(SpiNorModel, PageProgramWrapsInsideItsPage) {
  SpiNorModel m(small());
  // 10 bytes from offset 250 of page 1: 6 to its end, then 4 at its start.
  Bytes data;
  for (int i = 0; i < 10; ++i) data.push_back(static_cast<uint8_t>(i));
  uint64_t t = program(m, 0, 256 + 250, data);
  EXPECT_EQ(read(m, t, 256 + 250, 6), (Bytes{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(read(m, t, 256, 4), (Bytes{6, 7, 8, 9}));
  EXPECT_EQ(read(m, t, 256 + 4, 1), Bytes{0xFF});
  EXPECT_EQ(read(m, t, 512, 4), (Bytes{0xFF, 0xFF, 0xFF, 0xFF}));  // the next page is untouched
  // More than a page: the last 256 bytes clocked in are the ones programmed.
  Bytes many(300);
  for (size_t i = 0; i < many.size(); ++i) many[i] = static_cast<uint8_t>(i * 7);
  t = program(m, t, 1024, many);
  const Bytes got = read(m, t, 1024, 256);
  for (size_t j = 0; j < 256; ++j) ASSERT_EQ(got[j], j < 44 ? many[j + 256] : many[j]) << j;
}

TEST(SpiNorModel, ReadStreamsAndWrapsAtTheTop) {
  SpiNorModel m(small());
  uint64_t t = program(m, 0, 0, {0x11, 0x22});
  t = program(m, t, 0xFFFE, {0x33, 0x44});
  EXPECT_EQ(read(m, t, 0xFFFE, 4), (Bytes{0x33, 0x44, 0x11, 0x22}));
  // Address bits above the part's size are ignored.
  EXPECT_EQ(read(m, t, 0x10000, 2), (Bytes{0x11, 0x22}));
  EXPECT_EQ(m.counters().reads, 2u);
  EXPECT_EQ(m.counters().bytes_read, 6u);
}

TEST(SpiNorModel, SectorEraseSetsItsSectorOnlyAndCountsWear) {
  SpiNorModel m(small());
  uint64_t t = 0;
  for (uint32_t a = 0; a < m.size(); a += 256) t = program(m, t, a, Bytes(256, 0x00));
  t = erase(m, t, 4096 + 123);  // any address inside the sector
  for (uint32_t i = 0; i < m.size(); ++i) ASSERT_EQ(m.cells()[i], (i >= 4096 && i < 8192) ? 0xFF : 0x00) << i;
  EXPECT_EQ(m.sector_erases()[1], 1u);
  EXPECT_EQ(m.sector_erases()[0], 0u);
  // A 64 KiB block erase: every sector of the block, one wear count each.
  erase(m, t, 0, 0xD8);
  for (uint8_t b : m.cells()) ASSERT_EQ(b, 0xFF);
  EXPECT_EQ(m.sector_erases()[1], 2u);
  EXPECT_EQ(m.sector_erases()[15], 1u);
  EXPECT_EQ(m.counters().sector_erases, 1u);
  EXPECT_EQ(m.counters().block_erases, 1u);
}

TEST(SpiNorModel, BusyLastsTheDatasheetTimesInSimulatedTime) {
  SpiNorModel m(small());
  const swarmsat::sim::SpiNorTiming tm;
  EXPECT_EQ(tm.page_program_us, 400u);   // W25Q128JV tPP typ
  EXPECT_EQ(tm.sector_erase_us, 45000u); // tSE typ
  EXPECT_EQ(tm.block_erase_us, 150000u); // tBE2 typ
  EXPECT_EQ(program(m, 1000, 0, {0x00}), 1000u + tm.page_program_us);
  EXPECT_EQ(erase(m, 5000, 4096), 5000u + tm.sector_erase_us);
  EXPECT_TRUE(m.busy(5000 + tm.sector_erase_us - 1));
  EXPECT_FALSE(m.busy(5000 + tm.sector_erase_us));
  EXPECT_EQ(erase(m, 100000, 0, 0xD8), 100000u + tm.block_erase_us);
}

TEST(SpiNorModel, WhileBusyOnlyStatusIsObeyed) {
  SpiNorModel m(small());
  uint64_t t = program(m, 0, 0, {0x5A});
  const uint64_t busy_until = erase(m, t, 4096);
  // Reads, ID and new commands are ignored; MISO floats high.
  EXPECT_EQ(read(m, t + 10, 0, 2), (Bytes{0xFF, 0xFF}));
  EXPECT_EQ(xfer(m, t + 10, {0x9F, 0, 0, 0}), (Bytes{0xFF, 0xFF, 0xFF, 0xFF}));
  xfer(m, t + 10, {0x06});
  xfer(m, t + 10, addr_cmd(0x20, 0));
  EXPECT_EQ(m.counters().ignored_busy, 4u);
  EXPECT_EQ(status(m, t + 10), kBusy | kWel);
  EXPECT_EQ(read(m, busy_until, 0, 1), Bytes{0x5A});  // sector 0 was not erased
  EXPECT_EQ(m.sector_erases()[0], 0u);
}

TEST(SpiNorModel, WrongLengthsAreNotExecuted) {
  SpiNorModel m(small());
  xfer(m, 0, {0x06, 0x00});  // WREN must be 8 bits
  EXPECT_EQ(status(m, 0), 0);
  xfer(m, 0, {0x06});
  xfer(m, 0, addr_cmd(0x20, 0, {0x00}));  // /CS rose late
  xfer(m, 0, addr_cmd(0x02, 0));          // no data byte
  EXPECT_EQ(m.counters().malformed, 3u);
  EXPECT_EQ(status(m, 0), kWel);  // still enabled: nothing ran
  xfer(m, 0, {0x42});
  EXPECT_EQ(m.counters().unknown, 1u);
}

TEST(SpiNorModel, PowerDownIgnoresAllButRelease) {
  SpiNorModel m(small());
  uint64_t t = program(m, 0, 0, {0x12});
  xfer(m, t, {0xB9});
  EXPECT_TRUE(m.powered_down());
  EXPECT_EQ(read(m, t + 10, 0, 1), Bytes{0xFF});
  EXPECT_EQ(status(m, t + 10), 0xFF);
  xfer(m, t + 20, {0xAB});
  EXPECT_FALSE(m.powered_down());
  EXPECT_EQ(status(m, t + 21), 0xFF);  // within tRES1 (3 us)
  EXPECT_EQ(read(m, t + 23, 0, 1), Bytes{0x12});
  EXPECT_EQ(m.counters().ignored_asleep, 3u);
}

TEST(SpiNorModel, PowerCutInAProgramLeavesAPrefixAndAHalfByte) {
  for (uint64_t k = 0; k < 8; ++k) {
    SpiNorModel m(small(k + 3));
    const Bytes data = {0x00, 0x0F, 0xF0, 0x55, 0xAA, 0x00, 0x00, 0x00};
    m.arm_power_cut(k);
    program(m, 50, 100, data);
    EXPECT_TRUE(m.power_lost(50 + 400));
    EXPECT_EQ(m.counters().interrupted, 1u);
    for (uint64_t i = 0; i < data.size(); ++i) {
      const uint8_t got = m.cells()[100 + i];
      if (i < k)
        EXPECT_EQ(got, data[i]);
      else if (i == k)
        EXPECT_TRUE(is_mix(got, 0xFF, data[i])) << int(got);
      else
        EXPECT_EQ(got, 0xFF);
    }
    EXPECT_EQ(m.work_bytes(), k);
    // Unpowered, the chip answers nothing; after power_on it is all there.
    EXPECT_EQ(xfer(m, 10000, {0x9F, 0, 0, 0}), (Bytes{0, 0, 0, 0}));
    const Bytes before(m.cells().begin() + 100, m.cells().begin() + 108);
    m.power_on(20000);
    EXPECT_EQ(status(m, 20000), 0);
    EXPECT_EQ(read(m, 20000, 100, 8), before);
  }
}

TEST(SpiNorModel, PowerCutInAnEraseLeavesThePrefixErased) {
  SpiNorModel m(small());
  uint64_t t = 0;
  for (uint32_t a = 4096; a < 8192; a += 256) t = program(m, t, a, Bytes(256, 0x00));
  const uint64_t k = 1000;
  m.arm_power_cut(k);
  erase(m, t, 4096);
  for (uint32_t i = 0; i < 4096; ++i) {
    const uint8_t got = m.cells()[4096 + i];
    if (i < k) {
      ASSERT_EQ(got, 0xFF) << i;
    } else if (i > k) {
      ASSERT_EQ(got, 0x00) << i;
    }
  }
  EXPECT_EQ(m.sector_erases()[1], 1u);  // an interrupted erase still wears the sector
  // The cut fell at k/4096 of tSE.
  EXPECT_EQ(m.power_lost_at_us(), t + 45000 * k / 4096);
}

TEST(SpiNorModel, ScatterCutSpreadsUndefinedBitsDeterministicallyBySeed) {
  const auto run = [](uint64_t seed) {
    SpiNorModel m(small(seed));
    uint64_t t = 0;
    for (uint32_t a = 0; a < 4096; a += 256) t = program(m, t, a, Bytes(256, 0x00));
    m.arm_power_cut(2048, SpiNorCutMode::scatter);  // half way
    erase(m, t, 0);
    return Bytes(m.cells().begin(), m.cells().begin() + 4096);
  };
  const Bytes a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // About half of the bits came back to 1, spread over the whole sector.
  size_t ones = 0, touched_bytes = 0;
  for (uint8_t v : a) {
    ones += static_cast<size_t>(__builtin_popcount(v));
    touched_bytes += v != 0;
  }
  EXPECT_GT(ones, 4096u * 8 * 4 / 10);
  EXPECT_LT(ones, 4096u * 8 * 6 / 10);
  EXPECT_GT(touched_bytes, 4000u);
}

TEST(SpiNorModel, ScatterCutInAProgramOnlyClearsBitsItWasClearing) {
  SpiNorModel m(small(5));
  Bytes data(64);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(0x3C ^ i);
  m.arm_power_cut(32, SpiNorCutMode::scatter);
  program(m, 0, 0, data);
  bool some_partial = false;
  for (size_t i = 0; i < data.size(); ++i) {
    const uint8_t got = m.cells()[i];
    ASSERT_TRUE(is_mix(got, 0xFF, data[i])) << i;
    some_partial = some_partial || (got != data[i] && got != 0xFF);
  }
  EXPECT_TRUE(some_partial);
}

TEST(SpiNorModel, TimedCutStrikesTheOperationInFlight) {
  SpiNorModel m(small());
  uint64_t t = 0;
  for (uint32_t a = 0; a < 4096; a += 256) t = program(m, t, a, Bytes(256, 0x00));
  m.cut_power_at(t + 22500);  // half of tSE after the erase starts
  erase(m, t, 0);
  size_t erased = 0;
  for (uint32_t i = 0; i < 4096; ++i) erased += m.cells()[i] == 0xFF;
  EXPECT_NEAR(static_cast<double>(erased), 2048.0, 2.0);
  EXPECT_FALSE(m.power_lost(t + 22499));
  EXPECT_TRUE(m.power_lost(t + 22500));
  EXPECT_EQ(read(m, t + 50000, 0, 1), Bytes{0x00});  // unpowered: MISO low
  EXPECT_GT(m.counters().ignored_unpowered, 0u);
}

TEST(SpiNorModel, ImageCarriesCellsAndWearToANewModel) {
  SpiNorModel a(small());
  uint64_t t = erase(a, 0, 8192);
  t = program(a, t, 8192 + 5, {0x01, 0x02});
  const SpiNorImage img = a.image();
  SpiNorModel b(small(99));
  ASSERT_TRUE(b.restore(img));
  EXPECT_EQ(b.cells(), a.cells());
  EXPECT_EQ(b.sector_erases()[2], 1u);
  EXPECT_EQ(read(b, 0, 8192 + 5, 2), (Bytes{0x01, 0x02}));
  SpiNorModel big;
  EXPECT_FALSE(big.restore(img));
}

}  // namespace
