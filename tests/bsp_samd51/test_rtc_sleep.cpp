// RtcSleep against RAM RTC/PM/SCB blocks and a Timebase on a RAM TC. The
// world model keeps the true time: every poll costs 1 us, the RTC counts
// 32.768 kHz of it, the TC counts it except in standby. The fake WFI jumps
// to the RTC compare match or to a scheduled external event (an EIC edge
// raising its bit), whichever comes first; a WFI with neither would hang,
// which the model reports as a failure instead. Interrupt handlers run when
// the fake PRIMASK is restored, as on the chip.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "bsp_samd51/drivers/rtc_sleep.hpp"

namespace swarmsat::bsp {
namespace {

constexpr uint64_t kNever = std::numeric_limits<uint64_t>::max();

struct SleepWorld;
SleepWorld* g_world = nullptr;
int g_depth = 0;

uint32_t world_irq_save();
void world_irq_restore(uint32_t);
void world_wfi();

CpuOps world_cpu() {
  CpuOps ops;
  ops.irq_save = world_irq_save;
  ops.irq_restore = world_irq_restore;
  ops.wait_for_interrupt = world_wfi;
  return ops;
}

struct SleepWorld {
  regs::RtcMode0 rtc{};
  regs::Pm pm{};
  regs::Scb scb{};
  regs::TcCount32 tc{};

  uint64_t t = 0;     // true time, us
  uint64_t tc_us = 0; // what TC0 has counted
  uint64_t event_at = kNever;
  hal::EventMask event_bits = 0;
  bool comp_sync_stuck = false;
  bool hung = false;
  bool rtc_isr_pending = false;
  uint32_t wfi_calls = 0;
  uint32_t standby_wfis = 0;
  uint32_t polls = 0;
  uint32_t rtc_isrs = 0;
  std::vector<bool> armed_at_wfi;  // CMP0 cleared (= compare rewritten) since the last wake

  Timebase tb;
  RtcSleep sleep;

  explicit SleepWorld(SleepConfig cfg = {})
      : tb(tc, 8000000, world_cpu(), hook()), sleep(rtc, pm, scb, tb, world_cpu(), hook(), cfg) {
    g_world = this;
    g_depth = 0;
    EXPECT_EQ(tb.start(), hal::Status::ok);
    tc.INTFLAG = 0;
  }
  ~SleepWorld() { g_world = nullptr; }

  PollHook hook() {
    return PollHook{[](void* c) { static_cast<SleepWorld*>(c)->on_poll(); }, this};
  }
  static uint32_t count_at(uint64_t us) { return static_cast<uint32_t>(us * 32768u / 1000000u); }
  // First microsecond at which the RTC has counted `ticks`.
  static uint64_t time_of_tick(uint64_t ticks) { return (ticks * 1000000u + 32767u) / 32768u; }

  void pass(uint64_t dt, bool standby) {
    t += dt;
    if (!standby) tc_us += dt;
    rtc.COUNT = count_at(t);
  }
  void on_poll() {
    ++polls;
    pass(1, false);
    if ((rtc.CTRLA & regs::rtc::kCtrlaSwrst) != 0) rtc.CTRLA = 0;
    rtc.SYNCBUSY = comp_sync_stuck ? regs::rtc::kSyncComp0 : 0;
    if ((tc.CTRLA & regs::tc::kCtrlaSwrst) != 0) tc.CTRLA = 0;
    if ((tc.CTRLBSET & regs::tc::kCmdMask) == regs::tc::kCmdReadSync) {
      tc.COUNT = static_cast<uint32_t>(tc_us);
      tc.CTRLBSET = 0;
    }
  }
  void wfi() {
    ++wfi_calls;
    const bool standby = pm.SLEEPCFG == regs::pm::kSleepStandby && (scb.SCR & regs::scb::kScrSleepDeep) != 0;
    if (standby) ++standby_wfis;
    // arm_compare clears CMP0 by writing a one; RAM keeps the one, so the
    // model reads it as "rewritten" and then plays the clear.
    armed_at_wfi.push_back((rtc.INTFLAG & regs::rtc::kIntCmp0) != 0);
    rtc.INTFLAG = static_cast<uint16_t>(rtc.INTFLAG & ~regs::rtc::kIntCmp0);
    uint64_t compare_at = kNever;
    if ((rtc.INTENSET & regs::rtc::kIntCmp0) != 0) {
      const uint32_t ahead = rtc.COMP[0] - count_at(t);
      if (ahead == 0 || ahead > 0x80000000u) {
        hung = true;  // compare at or behind the count: it would match only after a 36 h wrap
      } else {
        compare_at = time_of_tick(static_cast<uint64_t>(count_at(t)) + ahead);
      }
    }
    const uint64_t wake = compare_at < event_at ? compare_at : event_at;
    if (wake == kNever) {
      hung = true;  // a real WFI would not return
      return;
    }
    pass(wake - t, standby);
    if (wake == compare_at) {
      rtc.INTFLAG = static_cast<uint16_t>(rtc.INTFLAG | regs::rtc::kIntCmp0);
      rtc_isr_pending = true;
    }
    if (wake == event_at) {
      sleep.raise(event_bits);  // the EIC handler, through the board
      event_at = kNever;
    }
  }
  void run_isrs() {
    if (rtc_isr_pending) {
      rtc_isr_pending = false;
      ++rtc_isrs;
      sleep.on_rtc_interrupt();
      rtc.INTFLAG = static_cast<uint16_t>(rtc.INTFLAG & ~regs::rtc::kIntCmp0);  // W1C played here
    }
  }
  int64_t clock_error_us() { return static_cast<int64_t>(tb.now_us()) - static_cast<int64_t>(t); }
};

uint32_t world_irq_save() { return static_cast<uint32_t>(g_depth++); }
void world_irq_restore(uint32_t) {
  if (--g_depth == 0 && g_world) g_world->run_isrs();
}
void world_wfi() {
  if (g_world) g_world->wfi();
}

TEST(RtcSleep, StartRunsTheRtcInMode0WithTheCompareInterrupt) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  // COUNTSYNC (bit 15) | PRESCALER 1 = /1 (1 << 8) | MODE 0 COUNT32 | ENABLE.
  EXPECT_EQ(w.rtc.CTRLA, 0x8102);
  EXPECT_EQ(w.rtc.INTENSET, 0x0100);  // CMP0
  EXPECT_TRUE(w.sleep.running());
}

TEST(RtcSleep, ShortSleepIdlesUntilTheDeadlineThroughTheRtcCompare) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  const uint64_t deadline = w.tb.now_us() + 10000;
  const uint32_t count_before = w.rtc.COUNT;
  EXPECT_EQ(w.sleep.sleep_until(deadline, 0), 0u);
  EXPECT_FALSE(w.hung);
  EXPECT_GE(w.tb.now_us(), deadline);
  EXPECT_LT(w.tb.now_us(), deadline + 100);  // within ~3 RTC ticks
  EXPECT_EQ(w.wfi_calls, 1u);                // one compare, not early
  EXPECT_EQ(w.pm.SLEEPCFG, 2);               // IDLE
  EXPECT_EQ(w.scb.SCR & regs::scb::kScrSleepDeep, 0u);
  EXPECT_EQ(w.standby_wfis, 0u);
  EXPECT_GE(w.sleep.stats().idle_sleeps, 1u);
  // 10 ms is 327.68 ticks: the compare is rounded up, never early.
  EXPECT_GE(w.rtc.COMP[0] - count_before, 328u);
  EXPECT_LE(w.rtc.COMP[0] - count_before, 330u);
  EXPECT_GE(w.rtc_isrs, 1u);
  EXPECT_EQ(w.rtc.INTFLAG & regs::rtc::kIntCmp0, 0);  // acknowledged by the handler
}

TEST(RtcSleep, LongSleepUsesStandbyAndTheTimeBaseCatchesUp) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  const uint64_t deadline = w.tb.now_us() + 500000;
  EXPECT_EQ(w.sleep.sleep_until(deadline, 0), 0u);
  EXPECT_FALSE(w.hung);
  EXPECT_EQ(w.pm.SLEEPCFG, 4);  // STANDBY
  EXPECT_NE(w.scb.SCR & regs::scb::kScrSleepDeep, 0u);
  EXPECT_EQ(w.standby_wfis, 1u);
  EXPECT_EQ(w.sleep.stats().standby_sleeps, 1u);
  // The TC stood still for ~0.5 s; the RTC measured it.
  EXPECT_GT(w.sleep.stats().standby_us, 490000u);
  EXPECT_GE(w.tb.now_us(), deadline);
  EXPECT_LE(std::abs(w.clock_error_us()), 3);
}

TEST(RtcSleep, ManyStandbySleepsDoNotDrift) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  for (int i = 0; i < 500; ++i) {
    // Deadlines at odd offsets, so sleeps start at every phase of a tick.
    const uint64_t deadline = w.tb.now_us() + 60000 + static_cast<uint64_t>(i) * 37;
    w.sleep.sleep_until(deadline, 0);
    ASSERT_FALSE(w.hung);
    ASSERT_GE(w.tb.now_us(), deadline);
  }
  EXPECT_EQ(w.sleep.stats().standby_sleeps, 500u);
  // The model finds tick edges to its 1 us step, so a few us of jitter, but
  // no accumulation (reading at an arbitrary tick phase would add ~15 us a
  // sleep: 7 ms here).
  EXPECT_LE(std::abs(w.clock_error_us()), 8);
}

TEST(RtcSleep, EdgeEventInTheMaskEndsTheSleepEarly) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  const uint64_t start = w.t;
  w.event_at = start + 3000;
  w.event_bits = 1u << 4;
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 100000, 1u << 4), 1u << 4);
  EXPECT_GE(w.t, start + 3000);
  EXPECT_LT(w.t, start + 3100);
  // Cleared: the next sleep waits again.
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 1000, 1u << 4), 0u);
}

TEST(RtcSleep, EventOutsideTheMaskStaysPendingForALaterSleep) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  w.event_at = w.t + 2000;
  w.event_bits = 1u << 3;
  const uint64_t deadline = w.tb.now_us() + 20000;
  EXPECT_EQ(w.sleep.sleep_until(deadline, 1u << 4), 0u);
  EXPECT_GE(w.tb.now_us(), deadline);
  const uint32_t wfis = w.wfi_calls;
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 20000, 1u << 3), 1u << 3);
  EXPECT_EQ(w.wfi_calls, wfis);  // returned without sleeping
}

TEST(RtcSleep, PendingEventOrPastDeadlineReturnsAtOnce) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  w.sleep.raise(1u << 1);
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 50000, (1u << 1) | (1u << 2)), 1u << 1);
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us(), 0), 0u);
  EXPECT_EQ(w.sleep.sleep_until(0, 0), 0u);
  EXPECT_EQ(w.wfi_calls, 0u);
}

TEST(RtcSleep, ShutdownIsAlwaysInTheMask) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  w.sleep.raise(hal::kEventShutdown);
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 50000, 0), hal::kEventShutdown);
}

TEST(RtcSleep, OneCallSleepsAtMostMaxSleep) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  const uint64_t start = w.tb.now_us();
  EXPECT_EQ(w.sleep.sleep_until(start + 10000000, 0), 0u);
  EXPECT_GE(w.tb.now_us(), start + 1000000);
  EXPECT_LT(w.tb.now_us(), start + 1001000);
}

TEST(RtcSleep, StandbyCanBeSwitchedOff) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  w.sleep.set_allow_standby(false);
  w.sleep.sleep_until(w.tb.now_us() + 200000, 0);
  EXPECT_EQ(w.standby_wfis, 0u);
  EXPECT_EQ(w.pm.SLEEPCFG, 2);
  EXPECT_LE(std::abs(w.clock_error_us()), 3);
}

TEST(RtcSleep, HeldOutOfStandbyLongSleepsAreIdleUntilReleased) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  w.sleep.hold_out_of_standby(true);  // the GPS powered: its UART's clock stops in standby
  w.sleep.sleep_until(w.tb.now_us() + 500000, 0);
  EXPECT_EQ(w.standby_wfis, 0u);
  EXPECT_EQ(w.pm.SLEEPCFG, regs::pm::kSleepIdle);
  EXPECT_EQ(w.sleep.stats().standby_sleeps, 0u);
  EXPECT_LE(std::abs(w.clock_error_us()), 3);

  w.sleep.hold_out_of_standby(false);
  w.sleep.sleep_until(w.tb.now_us() + 500000, 0);
  EXPECT_GE(w.standby_wfis, 1u);

  // A release does not allow what the configuration forbids.
  w.sleep.set_allow_standby(false);
  w.sleep.hold_out_of_standby(true);
  w.sleep.hold_out_of_standby(false);
  const uint32_t before = w.standby_wfis;
  w.sleep.sleep_until(w.tb.now_us() + 500000, 0);
  EXPECT_EQ(w.standby_wfis, before);
}

TEST(RtcSleep, WithoutAStartedRtcItNeverSleeps) {
  SleepWorld w;  // start() not called
  w.sleep.raise(1u << 2);
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 50000, 1u << 2), 1u << 2);
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 50000, 0), 0u);
  EXPECT_EQ(w.wfi_calls, 0u);
}

TEST(RtcSleep, CompareSyncThatNeverEndsReturnsWithoutSleepingWithinItsBound) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  w.comp_sync_stuck = true;
  w.rtc.SYNCBUSY = regs::rtc::kSyncComp0;
  const uint32_t polls = w.polls;
  EXPECT_EQ(w.sleep.sleep_until(w.tb.now_us() + 50000, 0), 0u);
  EXPECT_EQ(w.wfi_calls, 0u);
  EXPECT_GE(w.sleep.stats().sync_timeouts, 1u);
  EXPECT_LE(w.polls - polls, RtcSleep::kSyncPolls + 10);
}

TEST(RtcSleep, UnchangedDeadlineDoesNotRewriteTheCompare) {
  SleepWorld w;
  ASSERT_EQ(w.sleep.start(), hal::Status::ok);
  // Two edges wake the core early; the same deadline stays armed.
  const uint64_t deadline = w.tb.now_us() + 30000;
  w.event_at = w.t + 5000;
  w.event_bits = 1u << 9;  // not in the mask: only ends the WFI
  EXPECT_EQ(w.sleep.sleep_until(deadline, 0), 0u);
  EXPECT_GE(w.tb.now_us(), deadline);
  EXPECT_EQ(w.wfi_calls, 2u);
  EXPECT_EQ(w.rtc_isrs, 1u);
  ASSERT_EQ(w.armed_at_wfi.size(), 2u);
  EXPECT_TRUE(w.armed_at_wfi[0]);
  EXPECT_FALSE(w.armed_at_wfi[1]);
}

}  // namespace
}  // namespace swarmsat::bsp
