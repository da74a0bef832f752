#include "bsp_samd51/drivers/nvm_storage.hpp"

namespace swarmsat::bsp {
namespace {

using regs::nvm::Cmd;

// Polls with the hook first: NVMCTRL flags are cleared by writing ones,
// which a RAM register in a host test cannot do, so the test's model must
// see each command before its flags are read. On the board the hook is empty.
template <typename Pred>
bool poll(const PollHook& hook, uint32_t limit, Pred done) {
  for (uint32_t i = 0; i < limit; ++i) {
    hook();
    if (done()) return true;
  }
  return false;
}

bool all_erased(const uint8_t* p, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i)
    if (p[i] != 0xFF) return false;
  return true;
}

}  // namespace

NvmStorage::NvmStorage(regs::Nvmctrl& nvm, regs::Cmcc* cmcc, const NvmRegion& region, PollHook hook)
    : nvm_(nvm),
      cmcc_(cmcc),
      region_(region),
      hook_(hook),
      valid_(region.flash != nullptr && region.page_buffer != nullptr && region.size != 0 &&
             region.size % kEraseSize == 0 && region.nvm_address % kEraseSize == 0 &&
             // SmartEEPROM, if the fuses enable it, owns the last blocks.
             (nvm.SEESTAT & regs::nvm::kSeestatSblkMask) == 0) {}

hal::Status NvmStorage::status_from_flags(uint16_t intflag) {
  using namespace regs::nvm;
  if (intflag & kIntAddre) return hal::Status::invalid_argument;
  if (intflag & kIntLocke) return hal::Status::not_supported;  // region locked (RUNLOCK/fuses)
  if (intflag & (kIntProge | kIntNvme)) return hal::Status::io_error;
  return hal::Status::ok;
}

hal::Status NvmStorage::command(Cmd cmd, uint32_t offset, uint32_t polls) {
  using namespace regs::nvm;
  // Commands written while NVMCTRL is busy are ignored.
  if (!poll(hook_, kShortPolls, [&] { return (nvm_.STATUS & kStatusReady) != 0; })) {
    ++stats_.timeouts;
    return hal::Status::timeout;
  }
  nvm_.INTFLAG = kIntAll;
  nvm_.ADDR = region_.nvm_address + offset;
  nvm_.CTRLB = ctrlb(cmd);
  ++stats_.commands;
  const bool done = poll(hook_, polls, [&] {
    return (nvm_.INTFLAG & (kIntDone | kIntErrors)) != 0 && (nvm_.STATUS & kStatusReady) != 0;
  });
  if (!done) {
    ++stats_.timeouts;
    return hal::Status::timeout;
  }
  const uint16_t flags = nvm_.INTFLAG;
  nvm_.INTFLAG = flags;
  if (flags & kIntAddre) ++stats_.address_errors;
  if (flags & kIntProge) ++stats_.program_errors;
  if (flags & kIntLocke) ++stats_.lock_errors;
  if (flags & kIntNvme) ++stats_.nvm_errors;
  return status_from_flags(flags);
}

void NvmStorage::begin_write() {
  using namespace regs::nvm;
  // Manual write mode (only WP/WQW program); line caches off while the page
  // buffer is loaded (SAMD51 errata, handled the same way by CircuitPython).
  saved_ctrla_ = nvm_.CTRLA;
  nvm_.CTRLA = static_cast<uint16_t>((saved_ctrla_ & ~kCtrlaWmodeMask) | kCtrlaCacheDis0 | kCtrlaCacheDis1);
}

void NvmStorage::end_write() {
  nvm_.CTRLA = static_cast<uint16_t>(saved_ctrla_ & ~regs::nvm::kCtrlaWmodeMask);
  invalidate_cache();
}

void NvmStorage::invalidate_cache() {
  using namespace regs::cmcc;
  if (cmcc_ == nullptr || (cmcc_->SR & kSrCsts) == 0) return;
  // INVALL only while the cache is off.
  cmcc_->CTRL = 0;
  poll(hook_, kShortPolls, [&] { return (cmcc_->SR & kSrCsts) == 0; });
  cmcc_->MAINT0 = kMaint0InvAll;
  cmcc_->CTRL = kCtrlCen;
}

hal::Status NvmStorage::write_unit(Cmd cmd, uint32_t offset, const uint8_t* bytes, uint32_t len) {
  hal::Status s = command(Cmd::page_buffer_clear, offset, kShortPolls);
  if (s != hal::Status::ok) return s;
  // The page buffer takes 16- or 32-bit writes only; 8-bit ones bus-fault.
  volatile uint32_t* dst = region_.page_buffer + offset / 4;
  for (uint32_t i = 0; i < len; i += 4) {
    dst[i / 4] = uint32_t(bytes[i]) | (uint32_t(bytes[i + 1]) << 8) | (uint32_t(bytes[i + 2]) << 16) |
                 (uint32_t(bytes[i + 3]) << 24);
  }
  return command(cmd, offset, kWritePolls);
}

hal::Status NvmStorage::read(uint32_t addr, uint8_t* out, size_t len) {
  if (!valid() || (out == nullptr && len != 0) || !in_range(addr, len)) return hal::Status::invalid_argument;
  for (size_t i = 0; i < len; ++i) out[i] = region_.flash[addr + i];
  return hal::Status::ok;
}

hal::Status NvmStorage::plan(uint32_t addr, const uint8_t* data, size_t len, PagePlan& p) const {
  p.page = addr - addr % kPageSize;
  for (uint32_t i = 0; i < kPageSize; ++i) p.image[i] = region_.flash[p.page + i];
  p.whole_page_erased = true;
  for (uint32_t q = 0; q < kQuads; ++q) {
    p.change[q] = false;
    p.whole_page_erased = p.whole_page_erased && all_erased(p.quad(q), kQuadWord);
  }
  // All checks before any byte changes: a refused program writes nothing.
  for (size_t i = 0; i < len; ++i) {
    const uint32_t at = addr - p.page + static_cast<uint32_t>(i);
    if ((p.image[at] & data[i]) != data[i]) return hal::Status::not_erased;  // a 0 bit would become 1
    if (p.image[at] == data[i]) continue;
    const uint32_t q = at / kQuadWord;
    if (!p.change[q] && !all_erased(p.quad(q), kQuadWord))
      return hal::Status::not_erased;  // the quad-word was written before: its ECC is set
    p.change[q] = true;
  }
  for (size_t i = 0; i < len; ++i) p.image[addr - p.page + i] = data[i];
  p.changed = 0;
  for (bool c : p.change) p.changed += c ? 1 : 0;
  return hal::Status::ok;
}

hal::Status NvmStorage::write_plan(const PagePlan& p) {
  begin_write();
  hal::Status s = hal::Status::ok;
  if (p.whole_page_erased && p.changed == kQuads) {
    s = write_unit(Cmd::write_page, p.page, p.image, kPageSize);
  } else {
    for (uint32_t q = 0; q < kQuads && s == hal::Status::ok; ++q)
      if (p.change[q]) s = write_unit(Cmd::write_quad_word, p.page + q * kQuadWord, p.quad(q), kQuadWord);
  }
  end_write();
  if (s != hal::Status::ok) return s;
  for (uint32_t i = 0; i < kPageSize; ++i) {
    if (region_.flash[p.page + i] != p.image[i]) {
      ++stats_.verify_failures;
      return hal::Status::io_error;
    }
  }
  return hal::Status::ok;
}

hal::Status NvmStorage::program(uint32_t addr, const uint8_t* data, size_t len) {
  if (!valid() || (data == nullptr && len != 0) || !in_range(addr, len)) return hal::Status::invalid_argument;
  if (len == 0) return hal::Status::ok;
  if (addr / kPageSize != (addr + len - 1) / kPageSize) return hal::Status::invalid_argument;
  PagePlan p;
  const hal::Status s = plan(addr, data, len, p);
  if (s != hal::Status::ok || p.changed == 0) return s;
  return write_plan(p);
}

hal::Status NvmStorage::erase(uint32_t addr) {
  if (!valid() || addr % kEraseSize != 0 || !in_range(addr, kEraseSize)) return hal::Status::invalid_argument;
  begin_write();
  const hal::Status s = command(Cmd::erase_block, addr, kErasePolls);
  end_write();
  if (s != hal::Status::ok) return s;
  for (uint32_t i = 0; i < kEraseSize; ++i) {
    if (region_.flash[addr + i] != 0xFF) {
      ++stats_.verify_failures;
      return hal::Status::io_error;
    }
  }
  return hal::Status::ok;
}

}  // namespace swarmsat::bsp
