// A Winbond W25Q128JV-class serial NOR flash at the SPI command level
// (issue 5 item 4), so the real firmware driver (firmware/drivers/spi_nor)
// runs against it. Reference: Winbond W25Q128JV datasheet, rev. F
// (2018-03-27): §8.1.2 instruction set, §7.1 status register 1, §9.6 AC
// characteristics.
//
// Commands (one SPI transaction each, chip select low for its whole length):
//   9Fh JEDEC ID            -> manufacturer, memory type, capacity (log2 bytes)
//   05h read status reg. 1  -> BUSY (bit 0, "WIP") and WEL (bit 1), repeated
//   06h / 04h write enable / disable
//   03h read data           24-bit address, then any number of bytes; the
//                           address wraps from the top of the array to 0
//   02h page program        24-bit address + 1..n data bytes; the address
//                           wraps inside the 256-byte page, so of more than
//                           256 bytes only the last 256 count (§8.2.13)
//   20h sector erase (4 KiB), D8h block erase (64 KiB): exactly 4 bytes
//   B9h power down, ABh release power-down (+ 3 dummies -> device ID)
// NOR semantics: a program only clears bits (cell &= data), an erase sets its
// unit to 0xFF. Program and erase need WEL (set by 06h, cleared when the
// operation ends) and are otherwise ignored. While BUSY only 05h is obeyed;
// everything else is ignored and MISO reads 0xFF (high impedance, pulled up),
// which is how a driver that does not wait is caught.
//
// Timing is the node's simulated time (`now_us` of each transfer): BUSY stays
// set for tPP after a page program and tSE / tBE after an erase, typical
// datasheet values by default (SpiNorTiming). The array changes at once, but
// nothing can read it before BUSY clears, so that is not observable.
//
// Power loss: a cut armed by work bytes (as port_host/sim/devices/nor_flash)
// or at a simulated time strikes inside the program/erase it falls in,
// leaving that operation partly done, deterministic per seed:
//   prefix  - bytes before the cut point reach their new value, the byte at
//             the cut point gets a random subset of its changing bits, the
//             rest is untouched (the order is page/sector order);
//   scatter - every changing bit of the operation reached its new value with
//             probability (cut point / operation size): the "undefined"
//             state of the datasheet, spread over the whole page or sector.
// After the cut every transfer is ignored (MISO reads 0x00) until
// power_on(). The array and the wear counters survive; image()/restore()
// carry them across a model's re-creation (a node restart that builds its
// devices again).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "port_host/sim/devices/device_model.hpp"

namespace swarmsat::sim {

// W25Q128JV rev. F §9.6, typical values (maxima in brackets).
struct SpiNorTiming {
  uint32_t page_program_us = 400;    // tPP 0.4 ms [3 ms]
  uint32_t sector_erase_us = 45000;  // tSE 45 ms [400 ms]
  uint32_t block_erase_us = 150000;  // tBE2 150 ms [2000 ms]
  uint32_t power_down_us = 3;        // tDP: /CS high to power-down
  uint32_t release_us = 3;           // tRES1: /CS high to standby
};

struct SpiNorModelConfig {
  uint32_t size = 16u << 20;    // a power of two, 64 KiB .. 16 MiB (3-byte addresses)
  uint8_t manufacturer = 0xEF;  // Winbond
  uint8_t memory_type = 0x40;   // W25Q..JV-IQ/JQ (0x70 for -IM)
  SpiNorTiming timing{};
  uint64_t seed = 1;  // the bits an interrupted operation leaves
};

enum class SpiNorCutMode : uint8_t { prefix, scatter };

// What survives the model: the cells and the erase count of every sector.
struct SpiNorImage {
  std::vector<uint8_t> cells;
  std::vector<uint32_t> sector_erases;
};

struct SpiNorModelCounters {
  uint64_t transactions = 0;
  uint64_t reads = 0;           // 03h commands
  uint64_t bytes_read = 0;      // data bytes clocked out by 03h
  uint64_t page_programs = 0;   // 02h commands executed
  uint64_t sector_erases = 0;   // 20h commands executed
  uint64_t block_erases = 0;    // D8h commands executed
  uint64_t status_reads = 0;    // 05h commands
  uint64_t ignored_busy = 0;    // commands other than 05h while BUSY
  uint64_t ignored_no_wel = 0;  // program / erase without write enable
  uint64_t ignored_asleep = 0;  // commands in power-down or during tDP / tRES1
  uint64_t ignored_unpowered = 0;  // transfers after a power cut
  uint64_t malformed = 0;       // wrong length for the command (not executed)
  uint64_t unknown = 0;         // instructions not modelled
  uint64_t interrupted = 0;     // program / erase operations cut by power loss
  // Page programs whose range held a byte other than 0xFF before: legal for
  // the chip, but a log that only appends into erased flash never does it.
  uint64_t programs_over_unerased = 0;
};

class SpiNorModel final : public SpiModel {
 public:
  static constexpr uint32_t kPageSize = 256;
  static constexpr uint32_t kSectorSize = 4096;
  static constexpr uint32_t kBlockSize = 65536;
  static constexpr uint64_t kNever = ~uint64_t{0};

  // Instructions and status bits (W25Q128JV §8.1.2, §7.1).
  static constexpr uint8_t kCmdJedecId = 0x9F, kCmdReadStatus1 = 0x05, kCmdWriteEnable = 0x06,
                           kCmdWriteDisable = 0x04, kCmdRead = 0x03, kCmdPageProgram = 0x02,
                           kCmdSectorErase = 0x20, kCmdBlockErase64 = 0xD8, kCmdPowerDown = 0xB9,
                           kCmdReleasePowerDown = 0xAB;
  static constexpr uint8_t kStatusBusy = 0x01, kStatusWel = 0x02;

  explicit SpiNorModel(const SpiNorModelConfig& cfg = {});

  void transfer(uint64_t now_us, const uint8_t* tx, uint8_t* rx, size_t len) override;

  // --- state ------------------------------------------------------------------
  const SpiNorModelConfig& config() const { return cfg_; }
  uint32_t size() const { return cfg_.size; }
  uint32_t sector_count() const { return cfg_.size / kSectorSize; }
  uint8_t capacity_code() const { return capacity_code_; }  // log2(size), 0x18 = 16 MiB
  // Status register 1 as 05h would return it at now_us.
  uint8_t status(uint64_t now_us) const;
  bool busy(uint64_t now_us) const { return now_us < busy_until_us_; }
  uint64_t busy_until_us() const { return busy_until_us_; }
  bool write_enabled() const { return wel_; }
  bool powered_down() const { return powered_down_; }

  // --- power ------------------------------------------------------------------
  // The cut strikes after `work_bytes` more bytes of program/erase work (an
  // erase is its unit's size in bytes, a program the bytes of its page range).
  void arm_power_cut(uint64_t work_bytes, SpiNorCutMode mode = SpiNorCutMode::prefix);
  // The supply drops at `at_us`: an operation in flight then is left partly
  // done in proportion to its elapsed time.
  void cut_power_at(uint64_t at_us, SpiNorCutMode mode = SpiNorCutMode::prefix);
  bool power_lost(uint64_t now_us) const { return now_us >= lost_at_us_; }
  uint64_t power_lost_at_us() const { return lost_at_us_; }
  // Power back (a reboot): not busy, WEL clear, not powered down, no cut
  // armed. The cells and wear counters are kept.
  void power_on(uint64_t now_us);

  // --- persistence and inspection ---------------------------------------------
  SpiNorImage image() const { return SpiNorImage{cells_, wear_}; }
  // False (and nothing changes) when the image is of another size.
  bool restore(const SpiNorImage& img);
  const std::vector<uint8_t>& cells() const { return cells_; }
  std::vector<uint8_t>& cells() { return cells_; }  // for tests that damage the array
  const std::vector<uint32_t>& sector_erases() const { return wear_; }
  uint64_t work_bytes() const { return work_; }
  const SpiNorModelCounters& counters() const { return counters_; }

 private:
  enum class Op : uint8_t { program, erase };
  // Applies program/erase work to cells_[addr .. addr+len) (erase: `data`
  // null), honouring an armed or timed cut; returns false if power was lost.
  bool apply(Op op, uint32_t addr, const uint8_t* data, uint32_t len, uint64_t now_us,
             uint32_t duration_us);
  void program_page(uint64_t now_us, uint32_t addr, const uint8_t* data, size_t n);
  void erase_unit(uint64_t now_us, uint32_t addr, uint32_t unit, uint32_t duration_us);
  uint64_t random64();
  uint8_t random_mask(double p);

  SpiNorModelConfig cfg_;
  uint8_t capacity_code_ = 0x18;
  std::vector<uint8_t> cells_;
  std::vector<uint32_t> wear_;
  uint64_t busy_until_us_ = 0;
  uint64_t asleep_until_us_ = 0;  // tDP / tRES1 windows
  bool wel_ = false;  // outside an operation (during one, 05h shows WEL set)
  bool powered_down_ = false;
  // Cuts.
  bool cut_armed_ = false;
  uint64_t cut_after_ = 0;
  SpiNorCutMode cut_mode_ = SpiNorCutMode::prefix;
  uint64_t lost_at_us_ = kNever;
  SpiNorCutMode timed_mode_ = SpiNorCutMode::prefix;
  uint64_t work_ = 0;
  uint64_t rng_;
  SpiNorModelCounters counters_{};
};

}  // namespace swarmsat::sim
