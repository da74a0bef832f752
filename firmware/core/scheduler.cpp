#include "firmware/core/scheduler.hpp"

namespace swarmsat::core {

Result<TaskId> Scheduler::add(Task& task, uint8_t priority) {
  if (count_ == kMaxTasks) return Status::overflow;
  Slot& s = slots_[count_];
  s.task = &task;
  s.priority = priority;
  return static_cast<TaskId>(count_++);
}

uint64_t Scheduler::first_slot_at_or_after(const Slot& s, uint64_t t) const {
  if (s.period_us == 0) return kNever;
  if (t <= s.phase_us) return s.phase_us;
  const uint64_t k = (t - s.phase_us + s.period_us - 1) / s.period_us;
  return s.phase_us + k * s.period_us;
}

void Scheduler::set_periodic(TaskId id, uint32_t period_us, uint32_t phase_us) {
  if (id >= count_) return;
  Slot& s = slots_[id];
  s.period_us = period_us;
  s.phase_us = period_us ? phase_us % period_us : 0;
  s.next_due = first_slot_at_or_after(s, clock_.now_us());
}

void Scheduler::set_enabled(TaskId id, bool enabled) {
  if (id >= count_) return;
  Slot& s = slots_[id];
  if (enabled && !s.enabled) {
    const uint64_t now = clock_.now_us();
    s.next_due = first_slot_at_or_after(s, now);
    // A wait armed while disabled counts its timeout from the enable.
    if (s.wait_mask && s.wait_timeout_us) s.timeout_at = now + s.wait_timeout_us;
  }
  s.enabled = enabled;
  if (!enabled) cancel_wait(id);  // a disabled task waits for nothing
}

void Scheduler::wait_event(TaskId id, hal::EventMask mask, uint32_t timeout_us, bool repeat) {
  if (id >= count_) return;
  Slot& s = slots_[id];
  s.wait_mask = mask;
  s.wait_timeout_us = timeout_us;
  s.wait_repeat = repeat;
  s.timeout_at = timeout_us ? clock_.now_us() + timeout_us : kNever;
  s.fired = 0;
}

void Scheduler::cancel_wait(TaskId id) {
  if (id >= count_) return;
  Slot& s = slots_[id];
  s.wait_mask = 0;
  s.timeout_at = kNever;
  s.fired = 0;
}

bool Scheduler::ready(const Slot& s, uint64_t now) const {
  if (!s.enabled) return false;
  return s.fired != 0 || s.next_due <= now || s.timeout_at <= now;
}

void Scheduler::run(Slot& s, uint64_t now) {
  RunContext ctx{now, Wake::periodic, 0};
  const bool periodic_due = s.next_due <= now;
  // One run per instant: a timeout that falls on a grid slot is reported as
  // the timeout, and the slot is consumed by the same run.
  if (s.fired) {
    ctx.reason = Wake::event;
    ctx.events = s.fired;
    ++s.stats.event_wakes;
  } else if (s.timeout_at <= now) {
    ctx.reason = Wake::timeout;
    ++s.stats.timeouts;
  }
  const bool woke_by_wait = ctx.reason != Wake::periodic;
  if (woke_by_wait) {
    s.fired = 0;
    if (s.wait_repeat) {
      s.timeout_at = kNever;  // re-armed after the run
    } else {
      s.wait_mask = 0;
      s.timeout_at = kNever;
    }
  }
  const uint64_t due = s.next_due;
  const hal::EventMask mask_before = s.wait_mask;
  const uint64_t timeout_before = s.timeout_at;

  s.task->run(ctx);

  const uint64_t end = clock_.now_us();
  const uint64_t took = end - now;
  const uint32_t took32 = took > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<uint32_t>(took);
  ++s.stats.runs;
  s.stats.last_us = took32;
  if (took32 > s.stats.worst_us) s.stats.worst_us = took32;
  s.stats.busy_us += took;

  if (periodic_due && s.period_us) {
    // Back on the grid: the first slot after the run ended. Every slot passed
    // over (by lateness or by a long run) is an overrun, not a catch-up run.
    uint64_t next = due + s.period_us;
    if (next < end) {
      const uint64_t after = first_slot_at_or_after(s, end);
      s.stats.overruns += static_cast<uint32_t>((after - next) / s.period_us);
      next = after;
    }
    s.next_due = next;
  }
  // A repeating wait whose task did not re-arm it restarts its timeout now.
  if (woke_by_wait && s.wait_repeat && s.wait_mask == mask_before && s.timeout_at == timeout_before &&
      s.wait_timeout_us)
    s.timeout_at = end + s.wait_timeout_us;
}

bool Scheduler::step() {
  const uint64_t now = clock_.now_us();
  Slot* best = nullptr;
  for (size_t i = 0; i < count_; ++i) {
    Slot& s = slots_[i];
    if (ready(s, now) && (!best || s.priority > best->priority)) best = &s;
  }
  if (best) {
    run(*best, now);
    return true;
  }
  uint64_t deadline = kNever;
  hal::EventMask mask = 0;
  for (size_t i = 0; i < count_; ++i) {
    const Slot& s = slots_[i];
    if (!s.enabled) continue;
    if (s.next_due < deadline) deadline = s.next_due;
    if (s.timeout_at < deadline) deadline = s.timeout_at;
    mask |= s.wait_mask;
  }
  ++sleeps_;
  const hal::EventMask fired = power_.sleep_until(deadline, mask);
  if (fired & hal::kEventShutdown) return false;
  for (size_t i = 0; i < count_; ++i) {
    Slot& s = slots_[i];
    if (s.enabled) s.fired |= fired & s.wait_mask;
  }
  return true;
}

uint32_t Scheduler::total_overruns() const {
  uint32_t n = 0;
  for (size_t i = 0; i < count_; ++i) n += slots_[i].stats.overruns;
  return n;
}

uint64_t Scheduler::total_busy_us() const {
  uint64_t n = 0;
  for (size_t i = 0; i < count_; ++i) n += slots_[i].stats.busy_us;
  return n;
}

}  // namespace swarmsat::core
