// The real SPI NOR driver (firmware/drivers/spi_nor) against the simulator's
// W25Q128JV model (port_host/sim/devices/spi_nor_model) through a test-only
// bridge: an hal::SpiDevice that calls the model's transfer() at the fake
// clock's time and whose poll() advances the clock by its interval, as the
// simulator does. Every poll is logged with its bound, so the tests show
// that no driver wait is unbounded and that BUSY is waited for in simulated
// time, never spun on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "port_host/sim/devices/spi_nor_model.hpp"
#include "support/fake_hal.hpp"
#include "support/spi_nor_bench.hpp"

namespace {

using hal::Status;
using swarmsat::drivers::SpiNor;
using swarmsat::drivers::SpiNorConfig;
using swarmsat::sim::SpiNorModel;
using swarmsat::sim::SpiNorModelConfig;
using swarmsat::test::FakeClock;
using Bytes = std::vector<uint8_t>;

using ModelSpi = swarmsat::test::NorModelSpi;

// MISO with nothing on it: every byte reads `level`.
class NoChip final : public hal::SpiDevice {
 public:
  NoChip(uint8_t level, FakeClock& c) : level_(level), clock_(c) {}
  Status transfer(const uint8_t*, uint8_t* rx, size_t len) override {
    if (rx) std::fill(rx, rx + len, level_);
    return Status::ok;
  }
  Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask, uint8_t value,
              uint32_t, uint32_t timeout_us) override {
    transfer(tx, rx, len);
    if ((rx[index] & mask) == value) return Status::ok;
    clock_.advance(timeout_us);
    return Status::timeout;
  }

 private:
  uint8_t level_;
  FakeClock& clock_;
};

struct Bench {
  explicit Bench(SpiNorModelConfig mc = {}, SpiNorConfig dc = {}) : model(mc), spi(model, clock), nor(spi, dc) {}
  FakeClock clock;
  SpiNorModel model;
  ModelSpi spi;
  SpiNor nor;
};

Bytes pattern(size_t n, uint8_t seed) {
  Bytes v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(seed + i * 31);
  return v;
}

TEST(SpiNor, InitIdentifiesTheChipAndItsGeometry) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  EXPECT_TRUE(b.nor.ready());
  EXPECT_EQ(b.nor.id().packed(), 0xEF4018u);
  const hal::StorageGeometry g = b.nor.geometry();
  EXPECT_EQ(g.size, 16u << 20);
  EXPECT_EQ(g.page_size, 256u);
  EXPECT_EQ(g.erase_size, 4096u);
  SpiNorModelConfig mc;
  mc.size = 64 * 1024;
  Bench s(mc);
  ASSERT_EQ(s.nor.init(), Status::ok);
  EXPECT_EQ(s.nor.geometry().size, 65536u);
}

TEST(SpiNor, CallsBeforeInitAreRefusedAndCounted) {
  Bench b;
  uint8_t buf[4];
  EXPECT_EQ(b.nor.geometry().size, 0u);
  EXPECT_EQ(b.nor.read(0, buf, 4), Status::no_device);
  EXPECT_EQ(b.nor.program(0, buf, 4), Status::no_device);
  EXPECT_EQ(b.nor.erase(0), Status::no_device);
  EXPECT_EQ(b.nor.counters().not_ready, 3u);
  EXPECT_EQ(b.spi.transactions, 0u);
}

TEST(SpiNor, InitRejectsAnotherChip) {
  SpiNorConfig dc;
  dc.expected_id = 0xEF4017;  // a W25Q64JV
  Bench b({}, dc);
  EXPECT_EQ(b.nor.init(), Status::no_device);
  EXPECT_EQ(b.nor.counters().id_mismatches, 1u);
  EXPECT_FALSE(b.nor.ready());
  dc.expected_id = 0xEF4018;
  Bench ok({}, dc);
  EXPECT_EQ(ok.nor.init(), Status::ok);
}

TEST(SpiNor, InitFindsNoChipQuicklyOnAFloatingOrGroundedBus) {
  for (uint8_t level : {uint8_t{0xFF}, uint8_t{0x00}}) {
    FakeClock clock;
    NoChip bus(level, clock);
    SpiNor nor(bus);
    EXPECT_EQ(nor.init(), Status::no_device) << int(level);
    // Declared absent after the short wake bound, not the 3 s erase bound.
    EXPECT_LE(clock.now_us(), SpiNorConfig{}.limits.wake_timeout_us);
  }
}

TEST(SpiNor, InitWaitsForAnEraseLeftRunningByAnMcuReset) {
  Bench b;
  // The chip is mid-erase (the MCU reset, the flash kept its power).
  const uint8_t wren = 0x06, erase[4] = {0x20, 0, 0x10, 0};
  b.model.transfer(0, &wren, nullptr, 1);
  b.model.transfer(0, erase, nullptr, 4);
  ASSERT_TRUE(b.model.busy(0));
  ASSERT_EQ(b.nor.init(), Status::ok);
  EXPECT_GE(b.clock.now_us(), 45000u);
  EXPECT_EQ(b.model.counters().ignored_busy, 1u);  // the release-power-down sent at once
}

TEST(SpiNor, ProgramSplitsAtPagesAndReadsBack) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  const Bytes data = pattern(600, 3);
  ASSERT_EQ(b.nor.program(200, data.data(), data.size()), Status::ok);
  EXPECT_EQ(b.nor.counters().page_programs, 4u);  // 56 + 256 + 256 + 32
  EXPECT_EQ(b.model.counters().page_programs, 4u);
  Bytes back(600);
  ASSERT_EQ(b.nor.read(200, back.data(), back.size()), Status::ok);
  EXPECT_EQ(back, data);
  EXPECT_EQ(b.model.cells()[199], 0xFF);
  EXPECT_EQ(b.model.cells()[800], 0xFF);
  EXPECT_EQ(b.model.counters().ignored_busy, 0u);  // the driver always waited
}

TEST(SpiNor, ProgramOverZeroBitsIsRefusedBeforeAnythingIsWritten) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  const Bytes first = {0x0F, 0x0F, 0x0F};
  ASSERT_EQ(b.nor.program(1000, first.data(), first.size()), Status::ok);
  const uint64_t programs = b.model.counters().page_programs;
  const Bytes clearing = {0x00, 0x0F, 0x03};  // only clears bits: fine
  EXPECT_EQ(b.nor.program(1000, clearing.data(), clearing.size()), Status::ok);
  const Bytes setting = {0x00, 0xF0, 0x03};  // byte 1 would need 0 -> 1
  EXPECT_EQ(b.nor.program(1000, setting.data(), setting.size()), Status::not_erased);
  EXPECT_EQ(b.nor.counters().not_erased, 1u);
  EXPECT_EQ(b.model.counters().page_programs, programs + 1);
  Bytes back(3);
  ASSERT_EQ(b.nor.read(1000, back.data(), 3), Status::ok);
  EXPECT_EQ(back, clearing);
}

TEST(SpiNor, EraseSetsTheSectorAndChecksAlignment) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  const Bytes data = pattern(300, 9);
  ASSERT_EQ(b.nor.program(8192 - 100, data.data(), data.size()), Status::ok);
  EXPECT_EQ(b.nor.erase(8192 + 1), Status::invalid_argument);
  EXPECT_EQ(b.nor.erase(16u << 20), Status::invalid_argument);
  ASSERT_EQ(b.nor.erase(8192), Status::ok);
  for (uint32_t i = 8192; i < 8192 + 4096; ++i) ASSERT_EQ(b.model.cells()[i], 0xFF);
  EXPECT_EQ(b.model.cells()[8191], data[99]);  // the sector before is untouched
  EXPECT_EQ(b.model.sector_erases()[2], 1u);
  EXPECT_EQ(b.nor.counters().bad_arguments, 2u);
  ASSERT_EQ(b.nor.erase_block(0), Status::ok);
  EXPECT_EQ(b.model.cells()[8191], 0xFF);
  EXPECT_EQ(b.nor.erase_block(4096), Status::invalid_argument);
}

TEST(SpiNor, OutOfRangeReadsAndProgramsAreRefused) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  uint8_t buf[8] = {};
  const uint32_t end = 16u << 20;
  EXPECT_EQ(b.nor.read(end - 4, buf, 8), Status::invalid_argument);
  EXPECT_EQ(b.nor.program(end - 4, buf, 8), Status::invalid_argument);
  EXPECT_EQ(b.nor.read(end - 8, buf, 8), Status::ok);
}

TEST(SpiNor, WaitsAreBoundedAndTakeSimulatedTime) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  const Bytes data = pattern(256, 1);
  uint64_t t0 = b.clock.now_us();
  ASSERT_EQ(b.nor.program(0, data.data(), data.size()), Status::ok);
  EXPECT_GE(b.clock.now_us() - t0, 400u);        // tPP
  EXPECT_LT(b.clock.now_us() - t0, 400u + 100u);  // polled every 50 us
  t0 = b.clock.now_us();
  ASSERT_EQ(b.nor.erase(0), Status::ok);
  EXPECT_GE(b.clock.now_us() - t0, 45000u);  // tSE
  EXPECT_LT(b.clock.now_us() - t0, 45000u + 2000u);
  t0 = b.clock.now_us();
  ASSERT_EQ(b.nor.erase_block(0), Status::ok);
  EXPECT_GE(b.clock.now_us() - t0, 150000u);  // tBE2
  // Every wait carried its bound, none above the longest operation's maximum.
  ASSERT_FALSE(b.spi.polls.empty());
  EXPECT_LE(b.spi.max_poll_timeout(), SpiNorConfig{}.limits.block_erase_timeout_us);
  for (const ModelSpi::Poll& p : b.spi.polls) {
    EXPECT_GT(p.timeout_us, 0u);
    EXPECT_GT(p.interval_us, 0u);
    EXPECT_EQ(p.result, Status::ok);
  }
  EXPECT_EQ(b.model.counters().ignored_busy, 0u);
}

TEST(SpiNor, AStuckEraseTimesOutAndTheNextCallWaitsAgainBeforeSending) {
  SpiNorModelConfig mc;
  mc.timing.sector_erase_us = 1000000;  // a failing part: 1 s (the bound is 600 ms)
  Bench b(mc);
  ASSERT_EQ(b.nor.init(), Status::ok);
  const uint64_t t0 = b.clock.now_us();
  EXPECT_EQ(b.nor.erase(0), Status::timeout);
  EXPECT_EQ(b.nor.counters().timeouts, 1u);
  EXPECT_GE(b.clock.now_us() - t0, 600000u);
  EXPECT_LT(b.clock.now_us() - t0, 602000u);
  // The next call first waits (bounded) for the chip, so nothing is ignored.
  uint8_t buf[4];
  ASSERT_EQ(b.nor.read(0, buf, 4), Status::ok);
  EXPECT_GE(b.clock.now_us() - t0, 1000000u);
  EXPECT_EQ(b.model.counters().ignored_busy, 0u);
  EXPECT_EQ(buf[0], 0xFF);
}

TEST(SpiNor, AWriteEnableThatDoesNotLatchIsAnError) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  b.spi.drop_write_enable = true;
  const Bytes data = {0x00};
  EXPECT_EQ(b.nor.program(0, data.data(), 1), Status::io_error);
  EXPECT_EQ(b.nor.erase(0), Status::io_error);
  EXPECT_EQ(b.nor.counters().wel_failures, 2u);
  EXPECT_EQ(b.model.counters().page_programs, 0u);
  EXPECT_EQ(b.model.counters().ignored_no_wel, 0u);  // nothing was even sent
}

TEST(SpiNor, PowerDownAndWakeOnTheNextAccess) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  const Bytes data = pattern(16, 4);
  ASSERT_EQ(b.nor.program(64, data.data(), data.size()), Status::ok);
  ASSERT_EQ(b.nor.power_down(), Status::ok);
  EXPECT_TRUE(b.model.powered_down());
  b.clock.advance(1000);
  Bytes back(16);
  ASSERT_EQ(b.nor.read(64, back.data(), back.size()), Status::ok);  // wakes first
  EXPECT_FALSE(b.model.powered_down());
  EXPECT_EQ(back, data);
  EXPECT_EQ(b.model.counters().ignored_asleep, 1u);  // the first status poll inside tRES1
}

TEST(SpiNor, SpiErrorsAreReturnedAndCounted) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  b.spi.fail = true;
  uint8_t buf[4] = {};
  EXPECT_EQ(b.nor.read(0, buf, 4), Status::io_error);
  EXPECT_EQ(b.nor.program(0, buf, 4), Status::io_error);
  EXPECT_EQ(b.nor.erase(0), Status::io_error);
  EXPECT_GE(b.nor.counters().spi_errors, 3u);
  b.spi.fail = false;
  EXPECT_EQ(b.nor.read(0, buf, 4), Status::ok);
}

TEST(SpiNor, InitAfterAPowerCutMidProgramSeesTheArrayAsLeft) {
  Bench b;
  ASSERT_EQ(b.nor.init(), Status::ok);
  const Bytes data = pattern(100, 2);
  b.model.arm_power_cut(40);
  EXPECT_EQ(b.nor.program(0, data.data(), data.size()), Status::io_error);
  b.model.power_on(b.clock.now_us());
  SpiNor again(b.spi);
  ASSERT_EQ(again.init(), Status::ok);
  Bytes back(100);
  ASSERT_EQ(again.read(0, back.data(), back.size()), Status::ok);
  EXPECT_TRUE(std::equal(data.begin(), data.begin() + 40, back.begin()));
  EXPECT_EQ(back[99], 0xFF);
}

}  // namespace
