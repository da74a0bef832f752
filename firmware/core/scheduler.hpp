// Cooperative run-to-completion scheduler (DESIGN.md §4).
//
// Each task may run periodically on a fixed grid (due times phase + k*period,
// counted from boot) and/or be woken by events with an optional timeout.
// When several tasks are ready the highest priority runs first, ties in the
// order the tasks were added. A periodic task that runs late is put back on its
// grid at the first slot at or after the end of its run: slots it missed are
// counted as overruns and never run in a burst. Disabling a task cancels its
// event wait. When nothing is ready the scheduler
// sleeps until the earliest deadline or a subscribed event.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "hal/clock.hpp"
#include "hal/power.hpp"

namespace swarmsat::core {

enum class Wake : uint8_t { periodic, event, timeout };

struct RunContext {
  uint64_t now_us;
  Wake reason;
  hal::EventMask events;  // the events that woke the task (reason event)
};

class Task {
 public:
  virtual const char* name() const = 0;
  virtual void run(const RunContext& ctx) = 0;

 protected:
  ~Task() = default;
};

struct TaskStats {
  uint32_t runs = 0;
  uint32_t overruns = 0;     // grid slots missed because the task (or others) ran late
  uint32_t worst_us = 0;     // longest single run
  uint32_t last_us = 0;      // duration of the latest run
  uint32_t event_wakes = 0;  // runs caused by an event
  uint32_t timeouts = 0;     // runs caused by an event wait timing out
  uint64_t busy_us = 0;      // total run time
};

using TaskId = uint8_t;

class Scheduler {
 public:
  static constexpr size_t kMaxTasks = 16;
  static constexpr uint64_t kNever = ~uint64_t{0};

  Scheduler(hal::Clock& clock, hal::Power& power) : clock_(clock), power_(power) {}

  // Higher priority runs first. Tasks start disabled and without a period.
  Result<TaskId> add(Task& task, uint8_t priority);

  // period 0 stops periodic runs. The grid is phase + k*period from time 0;
  // the next due time is the first grid point at or after now.
  void set_periodic(TaskId id, uint32_t period_us, uint32_t phase_us = 0);
  void set_enabled(TaskId id, bool enabled);
  // Wakes the task when any event of `mask` fires or, when timeout_us > 0,
  // that long after this call with reason timeout. One-shot unless `repeat`:
  // a repeating wait re-arms its timeout from the end of each run.
  void wait_event(TaskId id, hal::EventMask mask, uint32_t timeout_us, bool repeat = false);
  void cancel_wait(TaskId id);

  // Runs the most urgent ready task, or sleeps until something is due.
  // Returns false once the platform has signalled shutdown.
  bool step();

  size_t size() const { return count_; }
  const TaskStats& stats(TaskId id) const { return slots_[id].stats; }
  const char* name(TaskId id) const { return slots_[id].task->name(); }
  bool enabled(TaskId id) const { return slots_[id].enabled; }
  uint32_t period_us(TaskId id) const { return slots_[id].period_us; }
  uint64_t next_due(TaskId id) const { return slots_[id].next_due; }
  uint32_t total_overruns() const;
  uint64_t total_busy_us() const;
  uint32_t sleeps() const { return sleeps_; }

 private:
  struct Slot {
    Task* task = nullptr;
    uint8_t priority = 0;
    bool enabled = false;
    uint32_t period_us = 0;
    uint32_t phase_us = 0;
    uint64_t next_due = kNever;
    hal::EventMask wait_mask = 0;
    uint32_t wait_timeout_us = 0;
    bool wait_repeat = false;
    uint64_t timeout_at = kNever;
    hal::EventMask fired = 0;
    TaskStats stats;
  };

  uint64_t first_slot_at_or_after(const Slot& s, uint64_t t) const;
  bool ready(const Slot& s, uint64_t now) const;
  void run(Slot& s, uint64_t now);

  hal::Clock& clock_;
  hal::Power& power_;
  Slot slots_[kMaxTasks];
  size_t count_ = 0;
  uint32_t sleeps_ = 0;
};

}  // namespace swarmsat::core
