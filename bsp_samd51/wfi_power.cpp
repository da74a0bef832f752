#include "bsp_samd51/wfi_power.hpp"

#include "bsp_samd51/regs.hpp"

namespace swarmsat::bsp {
namespace {
// The 1 ms tick wakes at most 1000 times per kMaxSleepUs; other interrupts
// may wake more often, and the loop then returns early (callers re-sleep).
constexpr uint32_t kMaxWakeups = 4 * (WfiPower::kMaxSleepUs / 1000);
}  // namespace

void WfiPower::raise(hal::EventMask events) {
  const uint32_t primask = reg::irq_save();
  pending_ = pending_ | events;
  reg::irq_restore(primask);
}

hal::EventMask WfiPower::sleep_until(uint64_t deadline_us, hal::EventMask wake_mask) {
  const hal::EventMask mask = wake_mask | hal::kEventShutdown;
  const uint64_t start = clock_.now_us();
  uint64_t limit = deadline_us;  // a deadline already passed returns at once
  if (deadline_us > start && deadline_us - start > kMaxSleepUs) limit = start + kMaxSleepUs;
  for (uint32_t i = 0; i < kMaxWakeups; ++i) {
    // Check and sleep with interrupts masked: an event raised between the
    // check and WFI still ends the WFI (a pending interrupt wakes the core
    // even under PRIMASK) and its handler runs at irq_restore.
    const uint32_t primask = reg::irq_save();
    const hal::EventMask fired = pending_ & mask;
    if (fired != 0) {
      pending_ = pending_ & ~fired;
      reg::irq_restore(primask);
      return fired;
    }
    if (clock_.now_us() >= limit) {
      reg::irq_restore(primask);
      return 0;
    }
    reg::wfi();
    ++wakeups_;
    reg::irq_restore(primask);
  }
  return 0;
}

}  // namespace swarmsat::bsp
