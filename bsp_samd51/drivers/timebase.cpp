#include "bsp_samd51/drivers/timebase.hpp"

namespace swarmsat::bsp {

Timebase::Timebase(regs::TcCount32& tc, uint32_t gclk_hz, const CpuOps& cpu, PollHook hook)
    : tc_(tc), gclk_hz_(gclk_hz), cpu_(cpu), hook_(hook) {}

hal::Status Timebase::start() {
  using namespace regs::tc;
  const int code = prescaler_code(gclk_hz_);
  if (code < 0) return hal::Status::invalid_argument;
  tc_.CTRLA = kCtrlaSwrst;
  if (!wait_until([&] { return (tc_.SYNCBUSY & kSyncSwrst) == 0 && (tc_.CTRLA & kCtrlaSwrst) == 0; },
                  kSyncPolls, hook_))
    return hal::Status::timeout;
  // Normal frequency wave mode (WAVE = 0): counts up to 0xFFFFFFFF, wraps, OVF.
  tc_.CTRLA = kCtrlaModeCount32 | (static_cast<uint32_t>(code) << kCtrlaPrescalerShift);
  tc_.WAVE = 0;
  tc_.INTFLAG = kIntAll;
  tc_.INTENSET = kIntOvf;
  tc_.CTRLA = tc_.CTRLA | kCtrlaEnable;
  if (!wait_until([&] { return (tc_.SYNCBUSY & kSyncEnable) == 0; }, kSyncPolls, hook_))
    return hal::Status::timeout;
  running_ = true;
  return hal::Status::ok;
}

bool Timebase::read_count(uint32_t& out) {
  using namespace regs::tc;
  // COUNT is only valid after a READSYNC command has gone through.
  tc_.CTRLBSET = kCmdReadSync;
  const bool ok = wait_until(
      [&] { return (tc_.CTRLBSET & kCmdMask) == 0 && (tc_.SYNCBUSY & (kSyncCtrlb | kSyncCount)) == 0; },
      kSyncPolls, hook_);
  if (!ok) {
    ++sync_timeouts_;
    out = last_count_;
    return false;
  }
  out = tc_.COUNT;
  last_count_ = out;
  return true;
}

uint64_t Timebase::now_us() {
  uint32_t hi = 0;
  uint32_t count = 0;
  bool pending = false;
  // Bounded: the wrap count changes at most once per 71 minutes.
  for (int attempt = 0; attempt < 4; ++attempt) {
    hi = wraps_;
    read_count(count);
    pending = (tc_.INTFLAG & regs::tc::kIntOvf) != 0;
    if (wraps_ == hi) break;
  }
  // A pending wrap belongs to this reading only if the counter is past it.
  if (pending && count < 0x80000000u) ++hi;
  return ((static_cast<uint64_t>(hi) << 32) | count) + offset_us_;
}

void Timebase::on_overflow() {
  // Count and clear together: a higher-priority reader must never see the
  // new count with the flag still pending, or the old count without it.
  with_irqs_masked(cpu_, [&] {
    if ((tc_.INTFLAG & regs::tc::kIntOvf) != 0) {
      wraps_ = wraps_ + 1;
      tc_.INTFLAG = regs::tc::kIntOvf;
    }
  });
}

void Timebase::advance_us(uint64_t us) {
  with_irqs_masked(cpu_, [&] { offset_us_ += us; });
}

}  // namespace swarmsat::bsp
