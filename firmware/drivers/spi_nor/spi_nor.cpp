#include "firmware/drivers/spi_nor/spi_nor.hpp"

namespace swarmsat::drivers {

namespace cmd = spi_nor_cmd;

Status SpiNor::count_spi(Status s) {
  if (s != Status::ok) ++counters_.spi_errors;
  return s;
}

Status SpiNor::command(uint8_t c) { return count_spi(spi_.transfer(&c, nullptr, 1)); }

Status SpiNor::address_command(uint8_t c, uint32_t addr, const uint8_t* data, size_t len) {
  if (len > kPageSize) return Status::invalid_argument;
  buf_[0] = c;
  buf_[1] = static_cast<uint8_t>(addr >> 16);
  buf_[2] = static_cast<uint8_t>(addr >> 8);
  buf_[3] = static_cast<uint8_t>(addr);
  for (size_t i = 0; i < len; ++i) buf_[4 + i] = data[i];
  return count_spi(spi_.transfer(buf_, nullptr, 4 + len));
}

Result<uint8_t> SpiNor::read_status() {
  const uint8_t tx[2] = {cmd::kReadStatus1, 0};
  uint8_t rx[2] = {0, 0};
  const Status s = count_spi(spi_.transfer(tx, rx, 2));
  if (s != Status::ok) return s;
  return rx[1];
}

Result<SpiNorId> SpiNor::read_id() {
  const uint8_t tx[4] = {cmd::kJedecId, 0, 0, 0};
  uint8_t rx[4] = {0, 0, 0, 0};
  const Status s = count_spi(spi_.transfer(tx, rx, 4));
  if (s != Status::ok) return s;
  return SpiNorId{rx[1], rx[2], rx[3]};
}

Status SpiNor::wait_idle(uint32_t timeout_us, uint32_t interval_us) {
  const uint8_t tx[2] = {cmd::kReadStatus1, 0};
  uint8_t rx[2] = {0xFF, 0xFF};
  const Status s =
      spi_.poll(tx, rx, 2, 1, cmd::kStatusBusy, 0, interval_us == 0 ? 1 : interval_us, timeout_us);
  if (s == Status::ok) {
    maybe_busy_ = false;
    return s;
  }
  maybe_busy_ = true;
  if (s == Status::timeout)
    ++counters_.timeouts;
  else
    ++counters_.spi_errors;
  return s;
}

// A wait that ran out leaves the chip possibly busy: wait again, bounded by
// the longest operation, before sending anything it would ignore.
Status SpiNor::settle_if_busy() {
  if (asleep_) {
    const Status s = wake();
    if (s != Status::ok) return s;
  }
  if (!maybe_busy_) return Status::ok;
  return wait_idle(cfg_.limits.block_erase_timeout_us, cfg_.limits.erase_poll_us);
}

Status SpiNor::write_enable() {
  Status s = command(cmd::kWriteEnable);
  if (s != Status::ok) return s;
  const Result<uint8_t> st = read_status();
  if (!st.ok()) return st.status();
  if ((st.value() & (cmd::kStatusWel | cmd::kStatusBusy)) != cmd::kStatusWel) {
    ++counters_.wel_failures;
    return Status::io_error;
  }
  return Status::ok;
}

Status SpiNor::init() {
  ready_ = false;
  size_ = 0;
  id_ = SpiNorId{};
  asleep_ = false;
  maybe_busy_ = false;
  // Release from deep power-down (harmless when not in it; ignored while an
  // operation runs, which the status wait below then covers).
  Status s = command(cmd::kReleasePowerDown);
  if (s != Status::ok) return s;
  const uint8_t tx[2] = {cmd::kReadStatus1, 0};
  uint8_t rx[2] = {0xFF, 0xFF};
  s = spi_.poll(tx, rx, 2, 1, cmd::kStatusBusy, 0, cfg_.limits.program_poll_us,
                cfg_.limits.wake_timeout_us);
  if (s == Status::timeout) {
    // Status 0xFF is MISO nobody drives: no chip (or one that never woke).
    // Anything else with BUSY is a chip still erasing from before a reset of
    // the MCU alone: give it the longest operation's time.
    if (rx[1] == 0xFF) return Status::no_device;
    s = wait_idle(cfg_.limits.block_erase_timeout_us, cfg_.limits.erase_poll_us);
    if (s != Status::ok) return s;
  } else if (s != Status::ok) {
    return count_spi(s);
  }
  const Result<SpiNorId> id = read_id();
  if (!id.ok()) return id.status();
  const uint32_t packed = id.value().packed();
  if (packed == 0 || packed == 0xFFFFFF) return Status::no_device;
  if (cfg_.expected_id != 0 && packed != cfg_.expected_id) {
    ++counters_.id_mismatches;
    return Status::no_device;
  }
  const uint8_t cap = id.value().capacity;
  if (cap < kMinCapacity || cap > kMaxCapacity) return Status::not_supported;
  id_ = id.value();
  size_ = uint32_t{1} << cap;
  ready_ = true;
  return Status::ok;
}

hal::StorageGeometry SpiNor::geometry() const {
  if (!ready_) return {0, 0, 0};
  return {size_, kPageSize, kSectorSize};
}

Status SpiNor::read(uint32_t addr, uint8_t* out, size_t len) {
  if (!ready_) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if ((out == nullptr && len != 0) || !in_range(addr, len)) {
    ++counters_.bad_arguments;
    return Status::invalid_argument;
  }
  if (len == 0) return Status::ok;
  Status s = settle_if_busy();
  if (s != Status::ok) return s;
  size_t done = 0;
  while (done < len) {
    const size_t n = len - done < kPageSize ? len - done : kPageSize;
    const uint32_t a = addr + static_cast<uint32_t>(done);
    buf_[0] = cmd::kRead;
    buf_[1] = static_cast<uint8_t>(a >> 16);
    buf_[2] = static_cast<uint8_t>(a >> 8);
    buf_[3] = static_cast<uint8_t>(a);
    for (size_t i = 0; i < n; ++i) buf_[4 + i] = 0;
    s = count_spi(spi_.transfer(buf_, buf_, 4 + n));
    if (s != Status::ok) return s;
    for (size_t i = 0; i < n; ++i) out[done + i] = buf_[4 + i];
    ++counters_.reads;
    counters_.bytes_read += n;
    done += n;
  }
  return Status::ok;
}

Status SpiNor::program_page(uint32_t addr, const uint8_t* data, size_t len) {
  Status s = write_enable();
  if (s != Status::ok) return s;
  s = address_command(cmd::kPageProgram, addr, data, len);
  if (s != Status::ok) return s;
  ++counters_.page_programs;
  counters_.bytes_programmed += len;
  return wait_idle(cfg_.limits.program_timeout_us, cfg_.limits.program_poll_us);
}

Status SpiNor::program(uint32_t addr, const uint8_t* data, size_t len) {
  if (!ready_) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if ((data == nullptr && len != 0) || !in_range(addr, len)) {
    ++counters_.bad_arguments;
    return Status::invalid_argument;
  }
  if (len == 0) return Status::ok;
  Status s = settle_if_busy();
  if (s != Status::ok) return s;
  if (cfg_.check_erased) {
    // Nothing is programmed unless every bit that must become 0 can.
    uint8_t old[kPageSize];
    for (size_t done = 0; done < len;) {
      const size_t n = len - done < kPageSize ? len - done : kPageSize;
      s = read(addr + static_cast<uint32_t>(done), old, n);
      if (s != Status::ok) return s;
      for (size_t i = 0; i < n; ++i)
        if ((old[i] & data[done + i]) != data[done + i]) {
          ++counters_.not_erased;
          return Status::not_erased;
        }
      done += n;
    }
  }
  for (size_t done = 0; done < len;) {
    const uint32_t a = addr + static_cast<uint32_t>(done);
    const size_t room = kPageSize - (a % kPageSize);
    const size_t n = len - done < room ? len - done : room;
    s = program_page(a, data + done, n);
    if (s != Status::ok) return s;
    done += n;
  }
  return Status::ok;
}

Status SpiNor::erase_unit(uint8_t c, uint32_t addr, uint32_t unit, uint32_t timeout_us) {
  if (!ready_) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if (addr >= size_ || addr % unit != 0) {
    ++counters_.bad_arguments;
    return Status::invalid_argument;
  }
  Status s = settle_if_busy();
  if (s == Status::ok) s = write_enable();
  if (s == Status::ok) s = address_command(c, addr, nullptr, 0);
  if (s != Status::ok) return s;
  if (c == cmd::kSectorErase)
    ++counters_.sector_erases;
  else
    ++counters_.block_erases;
  return wait_idle(timeout_us, cfg_.limits.erase_poll_us);
}

Status SpiNor::erase(uint32_t addr) {
  return erase_unit(cmd::kSectorErase, addr, kSectorSize, cfg_.limits.sector_erase_timeout_us);
}

Status SpiNor::erase_block(uint32_t addr) {
  return erase_unit(cmd::kBlockErase64, addr, kBlockSize, cfg_.limits.block_erase_timeout_us);
}

Status SpiNor::power_down() {
  if (!ready_) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if (asleep_) return Status::ok;
  Status s = settle_if_busy();  // B9h is ignored while an operation runs
  if (s == Status::ok) s = command(cmd::kPowerDown);
  if (s == Status::ok) asleep_ = true;
  return s;
}

Status SpiNor::wake() {
  Status s = command(cmd::kReleasePowerDown);
  if (s != Status::ok) return s;
  // Asleep (and for tRES1 after the release) the chip does not drive MISO:
  // status reads 0xFF, BUSY set, until it answers.
  s = wait_idle(cfg_.limits.wake_timeout_us, cfg_.limits.program_poll_us);
  if (s == Status::ok) asleep_ = false;
  return s;
}

}  // namespace swarmsat::drivers
