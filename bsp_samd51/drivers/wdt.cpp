#include "bsp_samd51/drivers/wdt.hpp"

namespace swarmsat::bsp {

bool WdtWatchdog::wait_sync(uint32_t bits) {
  return wait_until([&] { return (wdt_.SYNCBUSY & bits) == 0; }, kSyncPolls, hook_);
}

hal::Status WdtWatchdog::start(uint32_t timeout_ms) {
  using namespace regs::wdt;
  if (timeout_ms < kMinTimeoutMs || timeout_ms > kMaxTimeoutMs || wdi_pin_ > 31)
    return hal::Status::invalid_argument;
  if (started_) return hal::Status::ok;  // cannot be stopped or re-armed

  // The external line first: low, then an output, so it never floats high.
  wdi_.OUTCLR = wdi_mask();
  wdi_.DIRSET = wdi_mask();

  if (!wait_sync(kSyncEnable | kSyncAlwaysOn | kSyncClear)) return hal::Status::timeout;
  if ((wdt_.CTRLA & kCtrlaAlwaysOn) != 0) {
    fuse_locked_ = true;  // CONFIG is read-only now; keep the fused period
  } else {
    if ((wdt_.CTRLA & kCtrlaEnable) != 0) {
      wdt_.CTRLA = 0;  // CONFIG may only change while disabled
      if (!wait_sync(kSyncEnable)) return hal::Status::timeout;
    }
    wdt_.CONFIG = period_code(timeout_ms);  // WINDOW unused: no window mode
    wdt_.CTRLA = kCtrlaAlwaysOn;
    if (!wait_sync(kSyncAlwaysOn)) return hal::Status::timeout;
  }
  started_ = true;
  kick();
  return hal::Status::ok;
}

void WdtWatchdog::kick() {
  using namespace regs::wdt;
  if (!started_) return;
  if ((wdt_.SYNCBUSY & kSyncClear) == 0)
    wdt_.CLEAR = kClearKey;
  else
    ++skipped_clears_;
  wdi_.OUTTGL = wdi_mask();
  ++kicks_;
}

}  // namespace swarmsat::bsp
