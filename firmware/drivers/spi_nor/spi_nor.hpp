// Serial NOR flash (Winbond W25Q-class, 3-byte addresses, up to 16 MiB) over
// hal::SpiDevice, as an hal::Storage: the external flight-log flash of
// issue 5. Commands from the W25Q128JV datasheet rev. F §8.1.2; the same
// subset (9Fh, 05h, 06h, 03h, 02h, 20h, D8h, B9h, ABh) is common to the
// W25Q, MX25L, IS25LP and AT25SF families.
//
// Every wait is bounded and none spins: after a program or erase the driver
// asks the SPI device to poll status register 1 until BUSY clears
// (hal::SpiDevice::poll, one request on the simulator bus, a bounded poll on
// the board), with the part's maximum time plus margin as the bound. A wait
// that runs out returns timeout; the chip may still be busy, so the next call
// first waits for it (bounded again) before it sends anything.
//
// hal::Storage semantics: read anywhere; erase one 4 KiB sector; program
// only clears bits. With check_erased (the default) a program that would need
// a 0 bit to become 1 is refused with not_erased before anything is written
// (the driver reads the range first; the chip itself would silently AND).
// program() also accepts ranges that cross pages and splits them (a superset
// of the one-page contract). A W25Q has no program/erase failure flag: the
// caller verifies by reading back (firmware/log does).
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "hal/spi.hpp"
#include "hal/storage.hpp"

namespace swarmsat::drivers {

namespace spi_nor_cmd {
inline constexpr uint8_t kJedecId = 0x9F;
inline constexpr uint8_t kReadStatus1 = 0x05;
inline constexpr uint8_t kWriteEnable = 0x06;
inline constexpr uint8_t kWriteDisable = 0x04;
inline constexpr uint8_t kRead = 0x03;
inline constexpr uint8_t kPageProgram = 0x02;
inline constexpr uint8_t kSectorErase = 0x20;
inline constexpr uint8_t kBlockErase64 = 0xD8;
inline constexpr uint8_t kPowerDown = 0xB9;
inline constexpr uint8_t kReleasePowerDown = 0xAB;
inline constexpr uint8_t kStatusBusy = 0x01;  // status register 1 bit 0 (WIP)
inline constexpr uint8_t kStatusWel = 0x02;   // bit 1, write enable latch
}  // namespace spi_nor_cmd

struct SpiNorId {
  uint8_t manufacturer = 0;  // 0xEF Winbond
  uint8_t memory_type = 0;   // 0x40 W25Q..JV-IQ
  uint8_t capacity = 0;      // log2 of the size in bytes: 0x18 = 16 MiB
  constexpr uint32_t packed() const {
    return (uint32_t{manufacturer} << 16) | (uint32_t{memory_type} << 8) | capacity;
  }
};

// The bounds of the driver's waits: the part's maxima (W25Q128JV rev. F §9.6)
// with margin, and how often BUSY is polled.
struct SpiNorLimits {
  uint32_t program_timeout_us = 5000;         // tPP max 3 ms
  uint32_t sector_erase_timeout_us = 600000;  // tSE max 400 ms
  uint32_t block_erase_timeout_us = 3000000;  // tBE2 max 2 s
  uint32_t program_poll_us = 50;              // tPP typ 0.4 ms: ~8 polls
  uint32_t erase_poll_us = 1000;              // tSE typ 45 ms: ~45 polls
  // init(): how long a chip that answers status 0xFF (powered down, or
  // nothing on the bus) may take to answer before it is declared absent.
  uint32_t wake_timeout_us = 10000;           // tRES1 3 us; covers a page program in flight
};

struct SpiNorConfig {
  uint32_t expected_id = 0;  // 0xMMTTCC (e.g. 0xEF4018 for a W25Q128JV-IQ); 0 accepts any
  SpiNorLimits limits{};
  bool check_erased = true;  // refuse 0 -> 1 programs (hal::Storage contract)
};

struct SpiNorCounters {
  uint32_t spi_errors = 0;      // a transfer or poll returned an error
  uint32_t timeouts = 0;        // BUSY did not clear within the bound
  uint32_t wel_failures = 0;    // write enable did not latch (protected or dead part)
  uint32_t not_erased = 0;      // programs refused by check_erased
  uint32_t bad_arguments = 0;   // range, alignment
  uint32_t not_ready = 0;       // a call before a successful init()
  uint32_t id_mismatches = 0;   // init(): unexpected JEDEC ID
  uint32_t reads = 0;           // read commands sent
  uint32_t page_programs = 0;
  uint32_t sector_erases = 0;
  uint32_t block_erases = 0;
  uint64_t bytes_read = 0;
  uint64_t bytes_programmed = 0;
};

class SpiNor final : public hal::Storage {
 public:
  static constexpr uint32_t kPageSize = 256;
  static constexpr uint32_t kSectorSize = 4096;
  static constexpr uint32_t kBlockSize = 65536;
  static constexpr uint8_t kMinCapacity = 0x10;  // 64 KiB
  static constexpr uint8_t kMaxCapacity = 0x18;  // 16 MiB: the reach of 3-byte addresses

  explicit SpiNor(hal::SpiDevice& spi, const SpiNorConfig& cfg = {}) : spi_(spi), cfg_(cfg) {}

  // Release from power-down, wait (bounded) for an operation still running
  // from before a reset, read and check the JEDEC ID; the size comes from its
  // capacity byte. no_device when nothing answers or the ID is not the
  // expected one, not_supported for a size outside 64 KiB..16 MiB, timeout
  // when the chip stays busy.
  Status init();
  bool ready() const { return ready_; }
  SpiNorId id() const { return id_; }

  // hal::Storage: {size, 256, 4096} once init() succeeded, else all zero.
  hal::StorageGeometry geometry() const override;
  Status read(uint32_t addr, uint8_t* out, size_t len) override;
  Status program(uint32_t addr, const uint8_t* data, size_t len) override;
  Status erase(uint32_t addr) override;  // the 4 KiB sector at addr (aligned)

  // The 64 KiB block at addr (aligned): one command instead of sixteen.
  Status erase_block(uint32_t addr);
  // Deep power-down (B9h) and release (ABh): in power-down the chip ignores
  // everything but the release. wake() waits (bounded) until it answers.
  Status power_down();
  Status wake();

  Result<SpiNorId> read_id();
  Result<uint8_t> read_status();
  // Polls status register 1 every interval_us until BUSY clears, at most
  // timeout_us: ok or timeout (or the SPI device's error).
  Status wait_idle(uint32_t timeout_us, uint32_t interval_us);

  const SpiNorCounters& counters() const { return counters_; }
  const SpiNorConfig& config() const { return cfg_; }

 private:
  Status command(uint8_t cmd);
  Status address_command(uint8_t cmd, uint32_t addr, const uint8_t* data, size_t len);
  Status write_enable();
  Status settle_if_busy();
  Status program_page(uint32_t addr, const uint8_t* data, size_t len);
  Status erase_unit(uint8_t cmd, uint32_t addr, uint32_t unit, uint32_t timeout_us);
  bool in_range(uint32_t addr, size_t len) const { return addr <= size_ && len <= size_ - addr; }
  Status count_spi(Status s);

  hal::SpiDevice& spi_;
  SpiNorConfig cfg_;
  SpiNorCounters counters_{};
  SpiNorId id_{};
  uint32_t size_ = 0;
  bool ready_ = false;
  bool asleep_ = false;
  bool maybe_busy_ = false;  // a wait ran out: the chip may still be working
  uint8_t buf_[4 + kPageSize] = {};  // instruction + 3 address bytes + one page
};

}  // namespace swarmsat::drivers
