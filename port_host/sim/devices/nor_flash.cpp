#include "port_host/sim/devices/nor_flash.hpp"

namespace swarmsat::sim {

NorFlashArray::NorFlashArray(const NorGeometry& g, uint64_t seed)
    : geo_(g), mem_(g.size, 0xFF), sector_erases_(g.erase_size ? g.size / g.erase_size : 0, 0),
      rng_(seed * 0x9E3779B97F4A7C15ull + 1) {}

uint8_t NorFlashArray::random_byte() {
  // xorshift64*: deterministic per seed, good enough for "which bits made it".
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  return static_cast<uint8_t>((rng_ * 0x2545F4914F6CDD1Dull) >> 56);
}

NorResult NorFlashArray::read(uint32_t addr, uint8_t* out, size_t len) const {
  if (addr > geo_.size || len > geo_.size - addr) return NorResult::out_of_range;
  for (size_t i = 0; i < len; ++i) out[i] = mem_[addr + i];
  return NorResult::ok;
}

bool NorFlashArray::step(uint8_t& cell, uint8_t target, bool erase) {
  if (power_lost_) return false;
  if (cut_armed_ && cut_after_ == 0) {
    // The interrupted byte: only some of its bits reached their new state.
    const uint8_t made_it = random_byte();
    if (erase) {
      cell = static_cast<uint8_t>(cell | made_it);
    } else {
      cell = static_cast<uint8_t>(cell & (target | static_cast<uint8_t>(~made_it)));
    }
    power_lost_ = true;
    cut_armed_ = false;
    return false;
  }
  if (cut_armed_) --cut_after_;
  cell = erase ? 0xFF : static_cast<uint8_t>(cell & target);
  ++work_;
  return true;
}

NorResult NorFlashArray::program(uint32_t addr, const uint8_t* data, size_t len) {
  if (power_lost_) return NorResult::power_lost;
  if (addr > geo_.size || len > geo_.size - addr) return NorResult::out_of_range;
  if (len && addr / geo_.page_size != (addr + len - 1) / geo_.page_size)
    return NorResult::crosses_page;
  ++programs_;
  for (size_t i = 0; i < len; ++i)
    if (!step(mem_[addr + i], data[i], false)) return NorResult::power_lost;
  return NorResult::ok;
}

NorResult NorFlashArray::erase_sector(uint32_t addr) {
  if (power_lost_) return NorResult::power_lost;
  if (addr >= geo_.size) return NorResult::out_of_range;
  if (addr % geo_.erase_size) return NorResult::misaligned;
  ++erases_;
  ++sector_erases_[addr / geo_.erase_size];
  for (uint32_t i = 0; i < geo_.erase_size; ++i)
    if (!step(mem_[addr + i], 0xFF, true)) return NorResult::power_lost;
  return NorResult::ok;
}

}  // namespace swarmsat::sim
