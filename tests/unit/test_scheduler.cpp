// firmware/core/scheduler.hpp: grid, overruns, priorities, sleeping, events.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "firmware/core/scheduler.hpp"
#include "support/fake_hal.hpp"

namespace {

using swarmsat::Status;
using swarmsat::core::RunContext;
using swarmsat::core::Scheduler;
using swarmsat::core::TaskId;
using swarmsat::core::Wake;
using swarmsat::test::FakeClock;
using swarmsat::test::FakePower;
using swarmsat::test::kForever;

struct RunRecord {
  uint64_t t;
  Wake reason;
  hal::EventMask events;
};

// A task that records each run and takes `duration_us` (or what `hook` says)
// of simulated time.
class FakeTask final : public swarmsat::core::Task {
 public:
  FakeTask(const char* name, FakeClock& clock, std::vector<std::string>* order = nullptr)
      : name_(name), clock_(clock), order_(order) {}
  const char* name() const override { return name_; }
  void run(const RunContext& ctx) override {
    runs.push_back(RunRecord{ctx.now_us, ctx.reason, ctx.events});
    if (order_) order_->push_back(name_);
    if (hook) hook(ctx, runs.size() - 1);
    clock_.advance(duration_us);
  }
  std::vector<uint64_t> times() const {
    std::vector<uint64_t> t;
    for (const RunRecord& r : runs) t.push_back(r.t);
    return t;
  }

  std::vector<RunRecord> runs;
  uint64_t duration_us = 0;
  std::function<void(const RunContext&, size_t run_index)> hook;

 private:
  const char* name_;
  FakeClock& clock_;
  std::vector<std::string>* order_;
};

class SchedulerTest : public ::testing::Test {
 protected:
  FakeClock clock;
  FakePower power{clock};
  Scheduler sched{clock, power};

  TaskId add(FakeTask& t, uint8_t prio) {
    auto id = sched.add(t, prio);
    EXPECT_TRUE(id.ok());
    return id.value_or(0);
  }
  // Steps until everything due strictly before t has run (or shutdown).
  bool run_until(uint64_t t) {
    for (int guard = 0; guard < 10000000 && clock.now_us() < t; ++guard)
      if (!sched.step()) return false;
    return true;
  }
};

TEST_F(SchedulerTest, TasksStartDisabledWithoutAPeriod) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  EXPECT_FALSE(sched.enabled(id));
  EXPECT_EQ(sched.period_us(id), 0u);
  EXPECT_EQ(sched.next_due(id), Scheduler::kNever);
  EXPECT_STREQ(sched.name(id), "a");
  EXPECT_EQ(sched.size(), 1u);
}

TEST_F(SchedulerTest, PeriodicTaskRunsExactlyOnItsGrid) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 250);
  sched.set_enabled(id, true);
  EXPECT_EQ(sched.next_due(id), 250u);
  run_until(5000);
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{250, 1250, 2250, 3250, 4250}));
  for (const RunRecord& r : a.runs) EXPECT_EQ(r.reason, Wake::periodic);
  // Between runs the scheduler sleeps to exactly the next slot.
  ASSERT_GE(power.calls.size(), 5u);
  EXPECT_EQ(power.calls[0].deadline_us, 250u);
  EXPECT_EQ(power.calls[1].deadline_us, 1250u);
  EXPECT_EQ(sched.stats(id).overruns, 0u);
}

TEST_F(SchedulerTest, GridIsCountedFromBootNotFromWhenThePeriodWasSet) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  clock.advance_to(1300);
  sched.set_periodic(id, 1000, 250);
  sched.set_enabled(id, true);
  EXPECT_EQ(sched.next_due(id), 2250u);
  run_until(4000);
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{2250, 3250}));
}

TEST_F(SchedulerTest, PhaseLargerThanThePeriodIsTakenModuloThePeriod) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 2250);
  sched.set_enabled(id, true);
  run_until(3000);
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{250, 1250, 2250}));
}

TEST_F(SchedulerTest, NoDriftOverTenThousandPeriods) {
  FakeTask a("a", clock);
  a.duration_us = 37;  // every run takes time; the grid must not slide by it
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 250);
  sched.set_enabled(id, true);
  run_until(250 + 10000ull * 1000);
  ASSERT_EQ(a.runs.size(), 10000u);
  for (size_t k = 0; k < a.runs.size(); ++k)
    ASSERT_EQ(a.runs[k].t, 250 + k * 1000) << "run " << k;
  EXPECT_EQ(sched.stats(id).overruns, 0u);
  EXPECT_EQ(sched.stats(id).runs, 10000u);
}

TEST_F(SchedulerTest, LongRunCountsOverrunsAndDoesNotBurst) {
  FakeTask a("a", clock);
  // The third run (at 2000) takes 2500 us and ends at 4500: the slots at 3000
  // and 4000 are lost, the next run is at 5000, the first slot after the end.
  a.hook = [&](const RunContext&, size_t i) {
    if (i == 2) clock.advance(2500);
  };
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 0);
  sched.set_enabled(id, true);
  run_until(7500);
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{0, 1000, 2000, 5000, 6000, 7000}));
  EXPECT_EQ(sched.stats(id).overruns, 2u);
  EXPECT_EQ(sched.total_overruns(), 2u);
  EXPECT_EQ(sched.stats(id).worst_us, 2500u);
}

TEST_F(SchedulerTest, TaskDelayedByAnotherIsLateOnceThenBackOnItsGrid) {
  std::vector<std::string> order;
  FakeTask hog("hog", clock, &order), tick("tick", clock, &order);
  hog.hook = [&](const RunContext&, size_t i) {
    if (i == 0) clock.advance(3500);
  };
  const TaskId h = add(hog, 9);
  const TaskId t = add(tick, 1);
  sched.set_periodic(h, 10000, 0);
  sched.set_periodic(t, 1000, 0);
  sched.set_enabled(h, true);
  sched.set_enabled(t, true);
  run_until(6500);
  // tick's slot 0 runs late at 3500 (once), slots 1000..3000 are overruns,
  // then it is back on its grid at 4000: never three quick runs in a row.
  EXPECT_EQ(tick.times(), (std::vector<uint64_t>{3500, 4000, 5000, 6000}));
  EXPECT_EQ(sched.stats(t).overruns, 3u);
  EXPECT_EQ(sched.stats(h).overruns, 0u);
}

TEST_F(SchedulerTest, HigherPriorityRunsFirstWhenBothAreDue) {
  std::vector<std::string> order;
  FakeTask low("low", clock, &order), high("high", clock, &order);
  const TaskId l = add(low, 10);  // added first, but lower priority
  const TaskId h = add(high, 20);
  for (TaskId id : {l, h}) {
    sched.set_periodic(id, 1000, 0);
    sched.set_enabled(id, true);
  }
  run_until(2500);
  EXPECT_EQ(order, (std::vector<std::string>{"high", "low", "high", "low", "high", "low"}));
}

TEST_F(SchedulerTest, EqualPrioritiesRunInTheOrderTheyWereAdded) {
  std::vector<std::string> order;
  FakeTask a("a", clock, &order), b("b", clock, &order), c("c", clock, &order);
  FakeTask urgent("urgent", clock, &order);
  const TaskId ids[] = {add(a, 5), add(b, 5), add(c, 5), add(urgent, 6)};
  for (TaskId id : ids) {
    sched.set_periodic(id, 1000, 0);
    sched.set_enabled(id, true);
  }
  run_until(1500);
  EXPECT_EQ(order, (std::vector<std::string>{"urgent", "a", "b", "c", "urgent", "a", "b", "c"}));
}

TEST_F(SchedulerTest, SleepsUntilTheEarliestDeadlineWithTheUnionOfArmedWaits) {
  FakeTask periodic("periodic", clock), waiter("waiter", clock), listener("listener", clock),
      off("off", clock);
  const TaskId p = add(periodic, 1);
  const TaskId w = add(waiter, 1);
  const TaskId l = add(listener, 1);
  const TaskId o = add(off, 1);
  sched.set_periodic(p, 1000, 300);
  sched.set_enabled(p, true);
  sched.set_enabled(w, true);
  sched.wait_event(w, 0x4, 700);  // timeout at 700
  sched.set_enabled(l, true);
  sched.wait_event(l, 0x10, 0);  // no timeout: only the mask matters
  sched.wait_event(o, 0x100, 50);  // disabled: neither its mask nor its timeout
  ASSERT_TRUE(sched.step());
  ASSERT_EQ(power.calls.size(), 1u);
  EXPECT_EQ(power.calls[0].at_us, 0u);
  EXPECT_EQ(power.calls[0].deadline_us, 300u);
  EXPECT_EQ(power.calls[0].mask, 0x14u);
  EXPECT_EQ(sched.sleeps(), 1u);

  run_until(301);  // periodic runs at 300, next sleep is to the waiter's timeout
  ASSERT_EQ(periodic.runs.size(), 1u);
  ASSERT_EQ(power.calls.size(), 2u);
  EXPECT_EQ(power.calls[1].deadline_us, 700u);
  EXPECT_EQ(power.calls[1].mask, 0x14u);
  run_until(701);  // the waiter timed out: its one-shot mask is gone
  ASSERT_EQ(waiter.runs.size(), 1u);
  EXPECT_EQ(power.calls.back().deadline_us, 1300u);
  EXPECT_EQ(power.calls.back().mask, 0x10u);
  EXPECT_TRUE(off.runs.empty());
}

TEST_F(SchedulerTest, EventWakeBeforeTheTimeout) {
  FakeTask w("w", clock);
  const TaskId id = add(w, 1);
  sched.set_enabled(id, true);
  sched.wait_event(id, 0x4, 5000);
  power.schedule(1200, 0x4 | 0x8);  // 0x8 is not subscribed
  run_until(10000);
  ASSERT_EQ(w.runs.size(), 1u);
  EXPECT_EQ(w.runs[0].t, 1200u);
  EXPECT_EQ(w.runs[0].reason, Wake::event);
  EXPECT_EQ(w.runs[0].events, 0x4u);
  EXPECT_EQ(sched.stats(id).event_wakes, 1u);
  EXPECT_EQ(sched.stats(id).timeouts, 0u);
  EXPECT_EQ(power.calls[0].deadline_us, 5000u);
  EXPECT_EQ(power.calls[0].mask, 0x4u);
}

TEST_F(SchedulerTest, TimeoutWakeWhenNoEventComes) {
  FakeTask w("w", clock);
  const TaskId id = add(w, 1);
  sched.set_enabled(id, true);
  clock.advance_to(100);
  sched.wait_event(id, 0x4, 700);  // timeout counted from the call: 800
  power.schedule(900, 0x4);         // too late for this wait
  run_until(5000);
  ASSERT_EQ(w.runs.size(), 1u);
  EXPECT_EQ(w.runs[0].t, 800u);
  EXPECT_EQ(w.runs[0].reason, Wake::timeout);
  EXPECT_EQ(w.runs[0].events, 0u);
  EXPECT_EQ(sched.stats(id).timeouts, 1u);
  EXPECT_EQ(sched.stats(id).event_wakes, 0u);
}

TEST_F(SchedulerTest, OneShotWaitIsConsumedByItsWake) {
  FakeTask w("w", clock);
  const TaskId id = add(w, 1);
  sched.set_enabled(id, true);
  sched.wait_event(id, 0x2, 3000);
  power.schedule(100, 0x2);
  power.schedule(200, 0x2);
  run_until(5000);
  ASSERT_EQ(w.runs.size(), 1u);  // neither the second event nor the old timeout
  EXPECT_EQ(w.runs[0].t, 100u);
  EXPECT_EQ(w.runs[0].reason, Wake::event);
  // After the wake the scheduler no longer subscribes to the bit.
  EXPECT_EQ(power.calls.back().mask, 0u);
  EXPECT_EQ(power.calls.back().deadline_us, kForever);
}

TEST_F(SchedulerTest, OneShotWaitReArmedByTheTaskWakesAgain) {
  FakeTask w("w", clock);
  const TaskId id = add(w, 1);
  w.hook = [&](const RunContext&, size_t) { sched.wait_event(id, 0x2, 0); };
  sched.set_enabled(id, true);
  sched.wait_event(id, 0x2, 0);
  power.schedule(100, 0x2);
  power.schedule(200, 0x2);
  power.schedule(300, 0x2);
  run_until(1000);
  EXPECT_EQ(w.times(), (std::vector<uint64_t>{100, 200, 300}));
  EXPECT_EQ(sched.stats(id).event_wakes, 3u);
}

TEST_F(SchedulerTest, RepeatingWaitStaysArmedAndRearmsItsTimeoutAfterEachRun) {
  FakeTask w("w", clock);
  w.duration_us = 50;
  const TaskId id = add(w, 1);
  sched.set_enabled(id, true);
  sched.wait_event(id, 0x2, 1000, /*repeat=*/true);
  power.schedule(2500, 0x2);
  power.schedule(2700, 0x2);
  run_until(4000);
  // timeout at 1000, re-armed from the end of the run (1050) -> 2050; event
  // at 2500 and 2700 (the mask is still armed); then 2750 + 1000 -> 3750.
  ASSERT_EQ(w.runs.size(), 5u);
  EXPECT_EQ(w.times(), (std::vector<uint64_t>{1000, 2050, 2500, 2700, 3750}));
  EXPECT_EQ(w.runs[0].reason, Wake::timeout);
  EXPECT_EQ(w.runs[1].reason, Wake::timeout);
  EXPECT_EQ(w.runs[2].reason, Wake::event);
  EXPECT_EQ(w.runs[3].reason, Wake::event);
  EXPECT_EQ(w.runs[4].reason, Wake::timeout);
  EXPECT_EQ(sched.stats(id).timeouts, 3u);
  EXPECT_EQ(sched.stats(id).event_wakes, 2u);
}

TEST_F(SchedulerTest, CancelledWaitNeverWakes) {
  FakeTask w("w", clock);
  const TaskId id = add(w, 1);
  sched.set_enabled(id, true);
  sched.wait_event(id, 0x2, 500);
  sched.cancel_wait(id);
  power.schedule(100, 0x2);
  run_until(2000);
  EXPECT_TRUE(w.runs.empty());
}

TEST_F(SchedulerTest, DisabledTasksNeverRun) {
  FakeTask on("on", clock), off("off", clock);
  const TaskId a = add(on, 1);
  const TaskId b = add(off, 9);
  sched.set_periodic(a, 100, 0);
  sched.set_enabled(a, true);
  sched.wait_event(a, 0x2, 0, /*repeat=*/true);
  sched.set_periodic(b, 100, 0);  // a period but not enabled
  sched.wait_event(b, 0x2, 50, /*repeat=*/true);
  power.schedule(550, 0x2);
  run_until(1000);
  EXPECT_TRUE(off.runs.empty());
  EXPECT_EQ(sched.stats(b).runs, 0u);
  EXPECT_FALSE(on.runs.empty());
  // The event that fired while it was disabled was not latched for it: once
  // enabled it runs on its grid (periodic), not for that old event.
  sched.set_enabled(b, true);
  ASSERT_TRUE(sched.step());
  ASSERT_EQ(off.runs.size(), 1u);
  EXPECT_EQ(off.runs[0].reason, Wake::periodic);
  EXPECT_EQ(off.runs[0].t, 1000u);
  // Disabling again stops it.
  sched.set_enabled(b, false);
  const size_t n = off.runs.size();
  run_until(3000);
  EXPECT_EQ(off.runs.size(), n);
}

TEST_F(SchedulerTest, ShutdownEventMakesStepReturnFalse) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 0);
  sched.set_enabled(id, true);
  power.schedule(4500, hal::kEventShutdown);
  int steps = 0;
  while (sched.step() && steps < 1000) ++steps;
  EXPECT_LT(steps, 1000);
  EXPECT_EQ(clock.now_us(), 4500u);
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{0, 1000, 2000, 3000, 4000}));
  EXPECT_EQ(power.idle_forever, 0u);
}

TEST_F(SchedulerTest, StatsCountRunsAndDurations) {
  FakeTask a("a", clock);
  const uint64_t durations[] = {10, 30, 20};
  a.hook = [&](const RunContext&, size_t i) {
    if (i < 3) clock.advance(durations[i]);
  };
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 0);
  sched.set_enabled(id, true);
  run_until(2500);
  const auto& s = sched.stats(id);
  EXPECT_EQ(s.runs, 3u);
  EXPECT_EQ(s.worst_us, 30u);
  EXPECT_EQ(s.last_us, 20u);
  EXPECT_EQ(s.busy_us, 60u);
  EXPECT_EQ(s.event_wakes, 0u);
  EXPECT_EQ(s.timeouts, 0u);
  EXPECT_EQ(sched.total_busy_us(), 60u);
}

TEST_F(SchedulerTest, AddBeyondCapacityFailsWithOverflow) {
  std::vector<FakeTask> tasks;
  tasks.reserve(Scheduler::kMaxTasks + 1);
  for (size_t i = 0; i <= Scheduler::kMaxTasks; ++i) tasks.emplace_back("t", clock);
  for (size_t i = 0; i < Scheduler::kMaxTasks; ++i) {
    auto id = sched.add(tasks[i], 1);
    ASSERT_TRUE(id.ok());
    EXPECT_EQ(size_t{id.value()}, i);
  }
  auto extra = sched.add(tasks[Scheduler::kMaxTasks], 1);
  EXPECT_FALSE(extra.ok());
  EXPECT_EQ(extra.status(), Status::overflow);
  EXPECT_EQ(sched.size(), Scheduler::kMaxTasks);
}

TEST_F(SchedulerTest, CallsWithAnUnknownIdAreIgnored) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  sched.set_periodic(5, 1000, 0);
  sched.set_enabled(5, true);
  sched.wait_event(5, 0x1, 10);
  sched.cancel_wait(5);
  EXPECT_EQ(sched.size(), 1u);
  EXPECT_FALSE(sched.enabled(id));
}

TEST_F(SchedulerTest, NothingArmedSleepsForever) {
  FakeTask a("a", clock);
  add(a, 1);
  EXPECT_FALSE(sched.step());  // the fake answers an endless sleep with shutdown
  ASSERT_EQ(power.calls.size(), 1u);
  EXPECT_EQ(power.calls[0].deadline_us, kForever);
  EXPECT_EQ(power.calls[0].mask, 0u);
}

}  // namespace

namespace {

TEST_F(SchedulerTest, TimeoutOnAGridSlotRunsOnceAsTheTimeout) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  // The first run (at 0) arms a wait that times out at 100, on the next slot.
  a.hook = [&](const RunContext&, size_t i) {
    if (i == 0) sched.wait_event(id, 0x4, 100);
  };
  sched.set_periodic(id, 100, 0);
  sched.set_enabled(id, true);
  ASSERT_TRUE(run_until(250));
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{0, 100, 200}));
  ASSERT_EQ(a.runs.size(), 3u);
  EXPECT_EQ(a.runs[1].reason, Wake::timeout);
  EXPECT_EQ(a.runs[2].reason, Wake::periodic);
  EXPECT_EQ(sched.stats(id).overruns, 0u);
  EXPECT_EQ(sched.stats(id).timeouts, 1u);
}

TEST_F(SchedulerTest, RunTakingExactlyItsPeriodMissesNoSlot) {
  FakeTask a("a", clock);
  a.duration_us = 100;
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 100, 0);
  sched.set_enabled(id, true);
  ASSERT_TRUE(run_until(500));
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{0, 100, 200, 300, 400}));
  EXPECT_EQ(sched.stats(id).overruns, 0u);
}

TEST_F(SchedulerTest, DisablingCancelsTheEventWait) {
  FakeTask a("a", clock);
  const TaskId id = add(a, 1);
  sched.set_periodic(id, 1000, 0);
  sched.wait_event(id, 0x8, 0, /*repeat=*/true);
  sched.set_enabled(id, true);
  sched.set_enabled(id, false);
  sched.set_enabled(id, true);
  power.schedule(50, 0x8);
  ASSERT_TRUE(run_until(1500));
  EXPECT_EQ(a.times(), (std::vector<uint64_t>{0, 1000}));
  EXPECT_EQ(sched.stats(id).event_wakes, 0u);
}

}  // namespace
