#include "port_host/sim/devices/spi_nor_model.hpp"

#include <algorithm>
#include <cstring>

namespace swarmsat::sim {

namespace {

// Sizes are powers of two from 64 KiB (capacity code 0x10) to 16 MiB (0x18,
// the most 3-byte addresses reach); anything else is rounded up into range.
uint8_t capacity_code_for(uint32_t size) {
  uint8_t code = 16;
  while (code < 24 && (uint32_t{1} << code) < size) ++code;
  return code;
}

uint32_t address_of(const uint8_t* tx) {
  return (uint32_t{tx[1]} << 16) | (uint32_t{tx[2]} << 8) | tx[3];
}

}  // namespace

SpiNorModel::SpiNorModel(const SpiNorModelConfig& cfg)
    : cfg_(cfg), capacity_code_(capacity_code_for(cfg.size)),
      rng_(cfg.seed * 0x9E3779B97F4A7C15ull + 0x5A17) {
  cfg_.size = uint32_t{1} << capacity_code_;
  cells_.assign(cfg_.size, 0xFF);
  wear_.assign(cfg_.size / kSectorSize, 0);
}

uint64_t SpiNorModel::random64() {
  // xorshift64*: deterministic per seed, as in nor_flash.cpp.
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  return rng_ * 0x2545F4914F6CDD1Dull;
}

uint8_t SpiNorModel::random_mask(double p) {
  uint8_t m = 0;
  for (int b = 0; b < 8; ++b)
    if (static_cast<double>(random64() >> 11) * 0x1.0p-53 < p) m = static_cast<uint8_t>(m | (1u << b));
  return m;
}

uint8_t SpiNorModel::status(uint64_t now_us) const {
  // WEL stays set while the operation that needed it runs, and is clear
  // once it has ended (§7.1.2).
  if (busy(now_us)) return kStatusBusy | kStatusWel;
  return wel_ ? kStatusWel : 0;
}

void SpiNorModel::arm_power_cut(uint64_t work_bytes, SpiNorCutMode mode) {
  cut_armed_ = true;
  cut_after_ = work_bytes;
  cut_mode_ = mode;
}

void SpiNorModel::cut_power_at(uint64_t at_us, SpiNorCutMode mode) {
  lost_at_us_ = std::min(lost_at_us_, at_us);
  timed_mode_ = mode;
}

void SpiNorModel::power_on(uint64_t /*now_us*/) {
  lost_at_us_ = kNever;
  cut_armed_ = false;
  busy_until_us_ = 0;
  asleep_until_us_ = 0;
  wel_ = false;
  powered_down_ = false;
}

bool SpiNorModel::restore(const SpiNorImage& img) {
  if (img.cells.size() != cells_.size() || img.sector_erases.size() != wear_.size()) return false;
  cells_ = img.cells;
  wear_ = img.sector_erases;
  return true;
}

bool SpiNorModel::apply(Op op, uint32_t addr, const uint8_t* data, uint32_t len, uint64_t now_us,
                        uint32_t duration_us) {
  uint64_t done = len;
  bool cut = false;
  SpiNorCutMode mode = SpiNorCutMode::prefix;
  if (cut_armed_) {
    if (cut_after_ < len) {
      done = cut_after_;
      cut = true;
      mode = cut_mode_;
      cut_armed_ = false;
    } else {
      cut_after_ -= len;
    }
  }
  // A timed cut that falls while this operation runs (lost_at >= now here,
  // or the transfer would have been ignored).
  if (!cut && lost_at_us_ != kNever && duration_us > 0 && lost_at_us_ < now_us + duration_us) {
    done = uint64_t{len} * (lost_at_us_ - now_us) / duration_us;
    cut = true;
    mode = timed_mode_;
  }
  uint8_t* cell = cells_.data() + addr;
  const bool erase = op == Op::erase;
  if (!cut) {
    for (uint32_t i = 0; i < len; ++i) cell[i] = erase ? 0xFF : static_cast<uint8_t>(cell[i] & data[i]);
    work_ += len;
    return true;
  }
  ++counters_.interrupted;
  const uint64_t at = duration_us == 0 ? now_us : now_us + uint64_t{duration_us} * done / len;
  lost_at_us_ = std::min(lost_at_us_, at);
  if (mode == SpiNorCutMode::prefix) {
    for (uint64_t i = 0; i < done; ++i) cell[i] = erase ? 0xFF : static_cast<uint8_t>(cell[i] & data[i]);
    if (done < len) {
      // The interrupted byte: only some of its bits reached their new state.
      const auto made_it = static_cast<uint8_t>(random64() >> 56);
      uint8_t& c = cell[done];
      c = erase ? static_cast<uint8_t>(c | made_it)
                : static_cast<uint8_t>(c & (data[done] | static_cast<uint8_t>(~made_it)));
    }
  } else {
    const double p = static_cast<double>(done) / len;
    for (uint32_t i = 0; i < len; ++i) {
      const uint8_t made_it = random_mask(p);
      cell[i] = erase ? static_cast<uint8_t>(cell[i] | made_it)
                      : static_cast<uint8_t>(cell[i] & (data[i] | static_cast<uint8_t>(~made_it)));
    }
  }
  work_ += done;
  return false;
}

void SpiNorModel::program_page(uint64_t now_us, uint32_t addr, const uint8_t* data, size_t n) {
  // The page buffer: bytes past the page end wrap to its start and
  // overwrite what was clocked in before them (§8.2.13).
  uint8_t buf[kPageSize];
  bool sent[kPageSize] = {};
  std::memset(buf, 0xFF, sizeof buf);
  const uint32_t page = addr & ~(kPageSize - 1);
  const uint32_t off = addr & (kPageSize - 1);
  for (size_t i = 0; i < n; ++i) {
    buf[(off + i) & (kPageSize - 1)] = data[i];
    sent[(off + i) & (kPageSize - 1)] = true;
  }
  for (uint32_t i = 0; i < kPageSize; ++i)
    if (sent[i] && cells_[page + i] != 0xFF) {
      ++counters_.programs_over_unerased;
      break;
    }
  wel_ = false;
  busy_until_us_ = now_us + cfg_.timing.page_program_us;
  ++counters_.page_programs;
  if (off + n <= kPageSize)
    apply(Op::program, page + off, buf + off, static_cast<uint32_t>(n), now_us, cfg_.timing.page_program_us);
  else
    apply(Op::program, page, buf, kPageSize, now_us, cfg_.timing.page_program_us);
}

void SpiNorModel::erase_unit(uint64_t now_us, uint32_t addr, uint32_t unit, uint32_t duration_us) {
  const uint32_t start = addr & ~(unit - 1);
  for (uint32_t s = start / kSectorSize; s < (start + unit) / kSectorSize; ++s) ++wear_[s];
  wel_ = false;
  busy_until_us_ = now_us + duration_us;
  apply(Op::erase, start, nullptr, unit, now_us, duration_us);
}

void SpiNorModel::transfer(uint64_t now_us, const uint8_t* tx, uint8_t* rx, size_t len) {
  ++counters_.transactions;
  if (power_lost(now_us)) {
    ++counters_.ignored_unpowered;
    if (rx) std::memset(rx, 0x00, len);
    return;
  }
  if (rx) std::memset(rx, 0xFF, len);  // MISO is high impedance unless the chip drives it
  if (len == 0 || tx == nullptr) return;
  const uint8_t cmd = tx[0];
  const uint32_t mask = cfg_.size - 1;  // upper address bits of a smaller part are ignored

  if (now_us < asleep_until_us_) {
    ++counters_.ignored_asleep;
    return;
  }
  if (powered_down_) {
    if (cmd == kCmdReleasePowerDown) {
      powered_down_ = false;
      asleep_until_us_ = now_us + cfg_.timing.release_us;
      for (size_t i = 4; rx && i < len; ++i) rx[i] = static_cast<uint8_t>(capacity_code_ - 1);
    } else {
      ++counters_.ignored_asleep;
    }
    return;
  }
  if (busy(now_us) && cmd != kCmdReadStatus1) {
    ++counters_.ignored_busy;
    return;
  }

  switch (cmd) {
    case kCmdJedecId: {
      const uint8_t id[3] = {cfg_.manufacturer, cfg_.memory_type, capacity_code_};
      for (size_t i = 1; rx && i < len && i <= 3; ++i) rx[i] = id[i - 1];
      break;
    }
    case kCmdReadStatus1:
      ++counters_.status_reads;
      for (size_t i = 1; rx && i < len; ++i) rx[i] = status(now_us);
      break;
    case kCmdWriteEnable:
      if (len != 1) {
        ++counters_.malformed;
        break;
      }
      wel_ = true;
      break;
    case kCmdWriteDisable:
      if (len != 1) {
        ++counters_.malformed;
        break;
      }
      wel_ = false;
      break;
    case kCmdRead: {
      if (len < 4) {
        ++counters_.malformed;
        break;
      }
      ++counters_.reads;
      counters_.bytes_read += len - 4;
      const uint32_t a = address_of(tx) & mask;
      for (size_t i = 4; rx && i < len; ++i) rx[i] = cells_[(a + (i - 4)) & mask];
      break;
    }
    case kCmdPageProgram:
      if (!wel_) {
        ++counters_.ignored_no_wel;
        break;
      }
      if (len < 5) {  // no data byte: not executed (§8.2.13)
        ++counters_.malformed;
        break;
      }
      program_page(now_us, address_of(tx) & mask, tx + 4, len - 4);
      break;
    case kCmdSectorErase:
    case kCmdBlockErase64: {
      if (!wel_) {
        ++counters_.ignored_no_wel;
        break;
      }
      if (len != 4) {  // /CS must rise right after the last address bit
        ++counters_.malformed;
        break;
      }
      const bool sector = cmd == kCmdSectorErase;
      if (sector)
        ++counters_.sector_erases;
      else
        ++counters_.block_erases;
      erase_unit(now_us, address_of(tx) & mask, sector ? kSectorSize : std::min(kBlockSize, cfg_.size),
                 sector ? cfg_.timing.sector_erase_us : cfg_.timing.block_erase_us);
      break;
    }
    case kCmdPowerDown:
      if (len != 1) {
        ++counters_.malformed;
        break;
      }
      powered_down_ = true;
      asleep_until_us_ = now_us + cfg_.timing.power_down_us;
      break;
    case kCmdReleasePowerDown:  // not powered down: only the device ID read
      for (size_t i = 4; rx && i < len; ++i) rx[i] = static_cast<uint8_t>(capacity_code_ - 1);
      break;
    default:
      ++counters_.unknown;
      break;
  }
}

}  // namespace swarmsat::sim
