// The 1 MHz TC0/TC1 time base against a RAM TC block. The model holds the
// true time; a READSYNC command (seen in the poll hook) latches its low 32
// bits into COUNT, and crossing 2^32 sets INTFLAG.OVF. The tests run the
// overflow "interrupt" themselves, early, late or in the middle of a read,
// and check that the 64-bit time never loses or doubles a wrap.
// RAM cannot clear a flag on a written 1, so isr() clears OVF itself.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "bsp_samd51/drivers/timebase.hpp"

namespace swarmsat::bsp {
namespace {

constexpr uint64_t kWrap = 1ull << 32;

int g_masked_depth = 0;
int g_mask_calls = 0;
uint32_t fake_irq_save() {
  ++g_mask_calls;
  return static_cast<uint32_t>(g_masked_depth++);
}
void fake_irq_restore(uint32_t) { --g_masked_depth; }
CpuOps fake_cpu() {
  CpuOps ops;
  ops.irq_save = fake_irq_save;
  ops.irq_restore = fake_irq_restore;
  return ops;
}

struct TcModel {
  regs::TcCount32 tc{};
  uint64_t true_us = 0;
  bool sync_stuck = false;
  bool reset_stuck = false;
  uint32_t polls = 0;
  std::function<void()> on_latch;  // runs inside a read, right before COUNT is latched
  Timebase tb;

  explicit TcModel(uint32_t gclk_hz = 8000000) : tb(tc, gclk_hz, fake_cpu(), hook()) {}

  PollHook hook() {
    return PollHook{[](void* c) { static_cast<TcModel*>(c)->on_poll(); }, this};
  }
  void on_poll() {
    ++polls;
    if ((tc.CTRLA & regs::tc::kCtrlaSwrst) != 0 && !reset_stuck) tc.CTRLA = 0;
    if ((tc.CTRLBSET & regs::tc::kCmdMask) == regs::tc::kCmdReadSync && !sync_stuck) {
      if (on_latch) on_latch();
      tc.COUNT = static_cast<uint32_t>(true_us);
      tc.CTRLBSET = 0;
    }
  }
  void set_time(uint64_t t) {
    if (t / kWrap != true_us / kWrap) tc.INTFLAG = static_cast<uint8_t>(tc.INTFLAG | regs::tc::kIntOvf);
    true_us = t;
  }
  void isr() {
    tb.on_overflow();
    tc.INTFLAG = static_cast<uint8_t>(tc.INTFLAG & ~regs::tc::kIntOvf);
  }
  void start() {
    ASSERT_EQ(tb.start(), hal::Status::ok);
    tc.INTFLAG = 0;  // start() cleared the flags by writing ones
  }
};

TEST(Timebase, PrescalerCodeDividesTheGclkToOneMegahertz) {
  static_assert(Timebase::prescaler_code(1000000) == 0);
  static_assert(Timebase::prescaler_code(8000000) == 3);
  EXPECT_EQ(Timebase::prescaler_code(2000000), 1);
  EXPECT_EQ(Timebase::prescaler_code(4000000), 2);
  EXPECT_EQ(Timebase::prescaler_code(16000000), 4);
  EXPECT_EQ(Timebase::prescaler_code(64000000), 5);
  EXPECT_EQ(Timebase::prescaler_code(256000000), 6);
  EXPECT_EQ(Timebase::prescaler_code(3000000), -1);
  EXPECT_EQ(Timebase::prescaler_code(48000000), -1);
  EXPECT_EQ(Timebase::prescaler_code(0), -1);
}

TEST(Timebase, StartWritesCount32Prescaler8AndTheOverflowInterrupt) {
  TcModel m;
  m.start();
  // MODE COUNT32 (2 << 2) | PRESCALER DIV8 (3 << 8) | ENABLE (1 << 1).
  EXPECT_EQ(m.tc.CTRLA, 0x0000030Au);
  EXPECT_EQ(m.tc.WAVE, 0);         // normal frequency: count to 0xFFFFFFFF, wrap
  EXPECT_EQ(m.tc.INTENSET, 0x01);  // OVF
  EXPECT_TRUE(m.tb.running());
}

TEST(Timebase, StartAtOneMegahertzUsesNoPrescaler) {
  TcModel m(1000000);
  m.start();
  EXPECT_EQ(m.tc.CTRLA, 0x0000000Au);
}

TEST(Timebase, StartRefusesAGclkItCannotDivideToOneMegahertz) {
  TcModel m(48000000);
  EXPECT_EQ(m.tb.start(), hal::Status::invalid_argument);
  EXPECT_EQ(m.tc.CTRLA, 0u);
  EXPECT_FALSE(m.tb.running());
}

TEST(Timebase, StartTimesOutWithinItsBoundWhenResetNeverEnds) {
  TcModel m;
  m.reset_stuck = true;
  EXPECT_EQ(m.tb.start(), hal::Status::timeout);
  EXPECT_EQ(m.polls, Timebase::kSyncPolls);
  EXPECT_FALSE(m.tb.running());
}

TEST(Timebase, ReadsTheCounterThroughReadSync) {
  TcModel m;
  m.start();
  m.set_time(1234);
  EXPECT_EQ(m.tb.now_us(), 1234u);
  m.set_time(0xFFFFFF00u);
  EXPECT_EQ(m.tb.now_us(), 0xFFFFFF00u);
}

TEST(Timebase, WrapCountedByTheInterrupt) {
  TcModel m;
  m.start();
  m.set_time(kWrap - 16);
  EXPECT_EQ(m.tb.now_us(), kWrap - 16);
  m.set_time(kWrap + 5);
  m.isr();
  EXPECT_EQ(m.tb.now_us(), kWrap + 5);
  EXPECT_EQ(m.tb.wraps(), 1u);
}

TEST(Timebase, PendingWrapIsCountedOnceBeforeAndAfterTheInterrupt) {
  TcModel m;
  m.start();
  m.set_time(kWrap + 5);  // wrapped, interrupt not run yet (masked)
  EXPECT_EQ(m.tb.now_us(), kWrap + 5);
  m.isr();
  EXPECT_EQ(m.tb.now_us(), kWrap + 5);
  EXPECT_EQ(m.tb.wraps(), 1u);
}

TEST(Timebase, CounterLatchedJustBeforeTheWrapIsNotCountedTwice) {
  TcModel m;
  m.start();
  m.set_time(kWrap - 2);
  // The flag rises after COUNT was latched but before it is read.
  m.on_latch = [&] {
    m.on_latch = nullptr;
    m.tc.INTFLAG = static_cast<uint8_t>(m.tc.INTFLAG | regs::tc::kIntOvf);
  };
  EXPECT_EQ(m.tb.now_us(), kWrap - 2);
}

TEST(Timebase, InterruptInTheMiddleOfAReadIsNotLost) {
  TcModel m;
  m.start();
  m.set_time(kWrap - 10);
  // While the read waits for its sync, time wraps and the interrupt runs.
  m.on_latch = [&] {
    m.on_latch = nullptr;
    m.set_time(kWrap + 3);
    m.isr();
  };
  EXPECT_EQ(m.tb.now_us(), kWrap + 3);
  EXPECT_EQ(m.tb.wraps(), 1u);
}

TEST(Timebase, SweepOverThreeWrapsWithLateInterruptsMatchesTrueTime) {
  // Readings every 97 us around each of three wraps, and some in between.
  std::vector<uint64_t> times;
  for (uint64_t w = 1; w <= 3; ++w) {
    for (uint64_t t = w * kWrap - 1000; t < w * kWrap + 1000; t += 97) times.push_back(t);
    times.push_back(w * kWrap + kWrap / 2);
  }
  for (int delay = 0; delay < 4; ++delay) {
    TcModel m;
    m.start();
    int reads_since_wrap = -1;
    uint64_t last = 0;
    for (uint64_t t : times) {
      if (t / kWrap != m.true_us / kWrap) reads_since_wrap = 0;
      m.set_time(t);
      if (reads_since_wrap == delay) m.isr();  // the interrupt runs `delay` readings late
      if (reads_since_wrap >= 0) ++reads_since_wrap;
      const uint64_t now = m.tb.now_us();
      ASSERT_EQ(now, t) << "interrupt delay " << delay;
      ASSERT_GE(now, last);
      last = now;
    }
    if (reads_since_wrap >= 0 && reads_since_wrap <= delay) m.isr();
    EXPECT_EQ(m.tb.wraps(), 3u);
  }
}

TEST(Timebase, OverflowHandlerCountsWithInterruptsMasked) {
  TcModel m;
  m.start();
  m.set_time(kWrap + 1);
  g_mask_calls = 0;
  m.isr();
  EXPECT_EQ(g_mask_calls, 1);
  EXPECT_EQ(g_masked_depth, 0);
  // A spurious call (flag not set) changes nothing.
  m.isr();
  EXPECT_EQ(m.tb.wraps(), 1u);
}

TEST(Timebase, AdvanceAddsTimeTheCounterMissed) {
  TcModel m;
  m.start();
  m.set_time(1000);
  m.tb.advance_us(250000);
  EXPECT_EQ(m.tb.now_us(), 251000u);
}

TEST(Timebase, StuckReadSyncIsBoundedAndTimeDoesNotGoBack) {
  TcModel m;
  m.start();
  m.set_time(5000);
  EXPECT_EQ(m.tb.now_us(), 5000u);
  m.sync_stuck = true;
  m.set_time(9000);
  const uint32_t before = m.polls;
  const uint64_t t = m.tb.now_us();
  EXPECT_EQ(m.polls - before, Timebase::kSyncPolls);
  EXPECT_EQ(m.tb.sync_timeouts(), 1u);
  EXPECT_EQ(t, 5000u);  // the last good reading
}

}  // namespace
}  // namespace swarmsat::bsp
