#include "bsp_samd51/drivers/rtc_sleep.hpp"

namespace swarmsat::bsp {

RtcSleep::RtcSleep(regs::RtcMode0& rtc, regs::Pm& pm, regs::Scb& scb, Timebase& clock, const CpuOps& cpu,
                   PollHook hook, const SleepConfig& cfg)
    : rtc_(rtc), pm_(pm), scb_(scb), clock_(clock), cpu_(cpu), hook_(hook), cfg_(cfg) {}

hal::Status RtcSleep::start() {
  using namespace regs::rtc;
  running_ = false;
  if (cfg_.rtc_hz == 0) return hal::Status::invalid_argument;
  rtc_.CTRLA = kCtrlaSwrst;
  if (!wait_until([&] { return (rtc_.SYNCBUSY & kSyncSwrst) == 0 && (rtc_.CTRLA & kCtrlaSwrst) == 0; },
                  kSyncPolls, hook_))
    return hal::Status::timeout;
  // MODE 0 (COUNT32) is the zero field value.
  const uint16_t ctrla = ctrla_prescaler(kPrescalerDiv1) | kCtrlaCountSync;
  rtc_.CTRLA = ctrla;
  rtc_.INTFLAG = kIntCmp0 | kIntOvf;
  rtc_.INTENSET = kIntCmp0;
  rtc_.CTRLA = static_cast<uint16_t>(ctrla | kCtrlaEnable);
  if (!wait_until([&] { return (rtc_.SYNCBUSY & (kSyncEnable | kSyncCountSync)) == 0; }, kSyncPolls, hook_))
    return hal::Status::timeout;
  running_ = true;
  armed_ = false;
  return hal::Status::ok;
}

void RtcSleep::on_rtc_interrupt() { rtc_.INTFLAG = regs::rtc::kIntCmp0; }

bool RtcSleep::read_count(uint32_t& out) {
  if (!wait_until([&] { return (rtc_.SYNCBUSY & regs::rtc::kSyncCountSync) == 0; }, kSyncPolls, hook_)) {
    ++stats_.sync_timeouts;
    return false;
  }
  out = rtc_.COUNT;
  return true;
}

bool RtcSleep::next_tick(uint32_t& out) {
  uint32_t first = 0;
  if (!read_count(first)) return false;
  uint32_t now = first;
  const bool ok = wait_until([&] { return read_count(now) && now != first; }, kSyncPolls, hook_);
  if (!ok) ++stats_.sync_timeouts;
  out = now;
  return ok;
}

uint64_t RtcSleep::ticks_to_us(uint32_t ticks) {
  // Exact over many sleeps: the fraction of a microsecond is carried.
  const uint64_t scaled = static_cast<uint64_t>(ticks) * 1000000u + tick_remainder_;
  tick_remainder_ = scaled % cfg_.rtc_hz;
  return scaled / cfg_.rtc_hz;
}

bool RtcSleep::arm_compare(uint32_t compare) {
  // Re-arming the same compare is skipped: a UART byte that ends a sleep
  // early costs no RTC synchronisation when the deadline is unchanged.
  if (armed_ && compare == armed_compare_) return true;
  rtc_.INTFLAG = regs::rtc::kIntCmp0;
  rtc_.COMP[0] = compare;
  if (!wait_until([&] { return (rtc_.SYNCBUSY & regs::rtc::kSyncComp0) == 0; }, kSyncPolls, hook_)) {
    ++stats_.sync_timeouts;
    armed_ = false;
    return false;
  }
  armed_ = true;
  armed_compare_ = compare;
  return true;
}

bool RtcSleep::set_sleep_mode(uint8_t mode) {
  // The mode takes effect once SLEEPCFG reads back as written.
  pm_.SLEEPCFG = mode;
  if (mode == regs::pm::kSleepStandby)
    scb_.SCR = scb_.SCR | regs::scb::kScrSleepDeep;
  else
    scb_.SCR = scb_.SCR & ~regs::scb::kScrSleepDeep;
  const bool ok = wait_until([&] { return (pm_.SLEEPCFG & regs::pm::kSleepModeMask) == mode; }, kSyncPolls,
                             hook_);
  if (!ok) ++stats_.sync_timeouts;
  return ok;
}

uint32_t RtcSleep::ticks_for(uint64_t us) const {
  // Rounded up: the compare must not fire before the deadline.
  const uint64_t ticks = (us * cfg_.rtc_hz + 999999u) / 1000000u;
  if (ticks < kMinTicks) return kMinTicks;
  if (ticks > 0x7FFFFFFFu) return 0x7FFFFFFFu;
  return static_cast<uint32_t>(ticks);
}

bool RtcSleep::arm_wakeup(uint64_t remaining_us, bool& standby) {
  uint32_t rtc_now = 0;
  if (!read_count(rtc_now)) return false;
  // The current tick began up to one tick before now: count from the next.
  uint32_t compare = rtc_now + 1 + ticks_for(remaining_us);
  // Keep an armed compare that is still ahead and at most one tick later
  // than needed (the same deadline recomputed after an early wake-up rounds
  // to either side), so it is not rewritten and synchronised again.
  if (armed_ && static_cast<int32_t>(armed_compare_ - rtc_now) >= static_cast<int32_t>(kMinTicks) &&
      static_cast<int32_t>(compare - armed_compare_) >= -1)
    compare = armed_compare_;
  if (!arm_compare(compare)) return false;
  standby = cfg_.allow_standby && !standby_held_ && remaining_us >= cfg_.standby_min_us;
  return set_sleep_mode(standby ? regs::pm::kSleepStandby : regs::pm::kSleepIdle);
}

void RtcSleep::wfi_measured(bool standby) {
  uint32_t tick_before = 0;
  const bool measured = standby && next_tick(tick_before);
  // No edge to measure from: stay in IDLE, where the time base runs.
  if (standby && !measured && !set_sleep_mode(regs::pm::kSleepIdle)) return;
  const uint64_t tb_before = clock_.now_us();
  if (cpu_.wait_for_interrupt) cpu_.wait_for_interrupt();
  uint32_t tick_after = 0;
  if (!measured || !next_tick(tick_after)) {
    ++stats_.idle_sleeps;
    return;
  }
  ++stats_.standby_sleeps;
  // The time base was stopped; the RTC was not. Add what it missed.
  const uint64_t slept_us = ticks_to_us(tick_after - tick_before);
  const uint64_t counted_us = clock_.now_us() - tb_before;
  if (slept_us > counted_us) {
    clock_.advance_us(slept_us - counted_us);
    stats_.standby_us += slept_us - counted_us;
  }
}

bool RtcSleep::sleep_once(uint64_t limit_us, hal::EventMask mask, hal::EventMask& fired) {
  const uint32_t primask = cpu_.save();
  fired = pending_.load(std::memory_order_relaxed) & mask;
  if (fired != 0) pending_.fetch_and(~fired, std::memory_order_relaxed);
  const uint64_t now = clock_.now_us();
  bool standby = false;
  // Without a wake-up armed a WFI could last until some unrelated interrupt:
  // on any failure hand control back instead (the caller tries again).
  const bool sleep = fired == 0 && now < limit_us && arm_wakeup(limit_us - now, standby);
  if (sleep) wfi_measured(standby);
  cpu_.restore(primask);
  return sleep;
}

hal::EventMask RtcSleep::sleep_until(uint64_t deadline_us, hal::EventMask wake_mask) {
  const hal::EventMask mask = wake_mask | hal::kEventShutdown;
  const uint64_t now = clock_.now_us();
  uint64_t limit = deadline_us;  // a deadline already passed returns at once
  if (deadline_us > now && deadline_us - now > cfg_.max_sleep_us) limit = now + cfg_.max_sleep_us;
  if (!running_) {
    // No wake-up source: report pending events, never block.
    const hal::EventMask fired = pending_.load(std::memory_order_relaxed) & mask;
    pending_.fetch_and(~fired, std::memory_order_relaxed);
    return fired;
  }
  for (uint32_t i = 0; i < kMaxWakeups; ++i) {
    hal::EventMask fired = 0;
    if (!sleep_once(limit, mask, fired)) return fired;
  }
  ++stats_.wakeup_limit_hits;
  return 0;
}

}  // namespace swarmsat::bsp
