// NOR flash memory array: what programming and erasing physically do.
// Bits only go 1 -> 0 when programmed; an erase sets a whole sector to 0xFF.
// A power cut can be armed to strike after a given number of bytes of the
// following program/erase work, leaving the interrupted byte half-written
// (some of its bits) and the rest of the operation undone, as on real parts.
// Shared by the internal-NVM storage model and (later) the SPI NOR model.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace swarmsat::sim {

struct NorGeometry {
  uint32_t size = 16384;
  uint32_t page_size = 512;
  uint32_t erase_size = 8192;
};

enum class NorResult { ok, out_of_range, misaligned, crosses_page, power_lost };

class NorFlashArray {
 public:
  explicit NorFlashArray(const NorGeometry& g, uint64_t seed = 1);

  const NorGeometry& geometry() const { return geo_; }
  NorResult read(uint32_t addr, uint8_t* out, size_t len) const;
  // Programs bytes: new = old & data. A program over 0 bits cannot set them,
  // exactly as NOR cells behave (the caller decides whether that is an error).
  NorResult program(uint32_t addr, const uint8_t* data, size_t len);
  NorResult erase_sector(uint32_t addr);

  // The power cut strikes after `bytes` more bytes of program or erase work
  // (an erase counts as erase_size bytes, processed from the sector start).
  void arm_power_cut(uint64_t bytes) {
    cut_armed_ = true;
    cut_after_ = bytes;
  }
  bool power_lost() const { return power_lost_; }
  void restore_power() {
    power_lost_ = false;
    cut_armed_ = false;
  }
  // Program/erase bytes processed since construction (to size cut sweeps).
  uint64_t work_bytes() const { return work_; }
  uint64_t programs() const { return programs_; }
  uint64_t erases() const { return erases_; }
  // Erase count per sector, for wear statistics.
  const std::vector<uint32_t>& sector_erases() const { return sector_erases_; }
  const std::vector<uint8_t>& contents() const { return mem_; }

 private:
  // One unit of work on one byte; false once the power is gone.
  bool step(uint8_t& cell, uint8_t target_bits, bool erase);
  uint8_t random_byte();

  NorGeometry geo_;
  std::vector<uint8_t> mem_;
  std::vector<uint32_t> sector_erases_;
  bool cut_armed_ = false;
  uint64_t cut_after_ = 0;
  bool power_lost_ = false;
  uint64_t work_ = 0, programs_ = 0, erases_ = 0;
  uint64_t rng_;
};

}  // namespace swarmsat::sim
