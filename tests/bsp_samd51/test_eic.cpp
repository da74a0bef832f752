// Eic against a RAM register block: sense/filter nibbles, enable protection,
// flag clearing and the event bits raised per line.
#include <gtest/gtest.h>

#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/io_hooks.hpp"
#include "tests/bsp_samd51/io_sim.hpp"

namespace swarmsat::bsp {
namespace {

using test::PollCounter;
using test::RegBlock;
namespace eic = regs::eic;

struct Raised {
  hal::EventMask events = 0;
  int calls = 0;
};
EventSink sink_into(Raised& r) {
  return EventSink{[](void* ctx, hal::EventMask e) {
                     auto* self = static_cast<Raised*>(ctx);
                     self->events |= e;
                     ++self->calls;
                   },
                   &r};
}

TEST(Eic, InitSelectsTheClockAndEnables) {
  RegBlock<regs::Eic> regs;
  Eic ulp(regs.get(), EventSink{});
  ASSERT_EQ(ulp.init(EicClock::ulp32k), hal::Status::ok);
  EXPECT_EQ(regs.get().CTRLA, eic::kCtrlaCkselUlp32k | eic::kCtrlaEnable);

  RegBlock<regs::Eic> regs2;
  Eic gclk(regs2.get(), EventSink{});
  ASSERT_EQ(gclk.init(EicClock::gclk), hal::Status::ok);
  EXPECT_EQ(regs2.get().CTRLA, eic::kCtrlaEnable);
}

TEST(Eic, SyncThatNeverEndsIsATimeoutWithinItsBound) {
  RegBlock<regs::Eic> regs;
  regs.get().SYNCBUSY = eic::kSyncbusySwrst | eic::kSyncbusyEnable;
  PollCounter polls;
  Eic e(regs.get(), EventSink{}, polls.hook());
  EXPECT_EQ(e.init(EicClock::ulp32k), hal::Status::timeout);
  EXPECT_LE(polls.polls(), kIoSyncPolls);

  test::hw_set(regs.get().SYNCBUSY, 0u);
  ASSERT_EQ(e.init(EicClock::ulp32k), hal::Status::ok);
  test::hw_set(regs.get().SYNCBUSY, eic::kSyncbusyEnable);
  polls.reset();
  EXPECT_EQ(e.configure_line(3, hal::Edge::rising, false, 1), hal::Status::timeout);
  EXPECT_LE(polls.polls(), kIoSyncPolls);
}

TEST(Eic, ConfigureLineWritesItsNibbleOnly) {
  RegBlock<regs::Eic> regs;
  Eic e(regs.get(), EventSink{});
  EXPECT_EQ(e.configure_line(5, hal::Edge::rising, false, 1u << 3), hal::Status::io_error);  // before init
  ASSERT_EQ(e.init(EicClock::ulp32k), hal::Status::ok);
  regs.get().CONFIG[0] = 0xFFFFFFFF;

  ASSERT_EQ(e.configure_line(5, hal::Edge::rising, false, 1u << 3), hal::Status::ok);
  EXPECT_EQ(regs.get().CONFIG[0], 0xFF1FFFFFu);  // line 5 = bits 23:20
  EXPECT_EQ(regs.get().INTFLAG, 1u << 5);        // stale edge cleared before enabling
  EXPECT_EQ(regs.get().INTENSET, 1u << 5);
  EXPECT_EQ(regs.get().CTRLA, eic::kCtrlaCkselUlp32k | eic::kCtrlaEnable);  // enabled again

  ASSERT_EQ(e.configure_line(12, hal::Edge::both, true, 1u << 9), hal::Status::ok);
  EXPECT_EQ(regs.get().CONFIG[1], (eic::kSenseBoth | eic::kFilten) << 16);  // line 12 = CONFIG1 bits 19:16
  ASSERT_EQ(e.configure_line(6, hal::Edge::falling, false, 1u << 4), hal::Status::ok);
  EXPECT_EQ((regs.get().CONFIG[0] >> 24) & 0xFu, eic::kSenseFall);
  EXPECT_EQ(e.line_event(6), 1u << 4);

  EXPECT_EQ(e.configure_line(16, hal::Edge::rising, false, 1), hal::Status::invalid_argument);
}

TEST(Eic, InterruptClearsExactlyTheHandledFlagsAndRaisesTheirBits) {
  RegBlock<regs::Eic> regs;
  Raised raised;
  Eic e(regs.get(), sink_into(raised));
  ASSERT_EQ(e.init(EicClock::ulp32k), hal::Status::ok);
  ASSERT_EQ(e.configure_line(5, hal::Edge::rising, false, 1u << 3), hal::Status::ok);
  ASSERT_EQ(e.configure_line(6, hal::Edge::rising, false, 1u << 4), hal::Status::ok);

  regs.get().INTFLAG = (1u << 5) | (1u << 6) | (1u << 1);  // line 1 is not ours
  e.on_interrupt();
  EXPECT_EQ(regs.get().INTFLAG, (1u << 5) | (1u << 6));  // the write-1-to-clear value
  EXPECT_EQ(raised.events, (1u << 3) | (1u << 4));
  EXPECT_EQ(raised.calls, 1);
  EXPECT_EQ(e.edges(), 2u);

  test::hw_set(regs.get().INTFLAG, 1u << 1);
  e.on_interrupt();
  EXPECT_EQ(raised.calls, 1);
  EXPECT_EQ(e.spurious_irqs(), 1u);
}

TEST(Eic, DisabledLineRaisesNothing) {
  RegBlock<regs::Eic> regs;
  Raised raised;
  Eic e(regs.get(), sink_into(raised));
  ASSERT_EQ(e.init(EicClock::ulp32k), hal::Status::ok);
  ASSERT_EQ(e.configure_line(7, hal::Edge::rising, false, 1u << 5), hal::Status::ok);
  ASSERT_EQ(e.configure_line(7, hal::Edge::none, false, 1u << 5), hal::Status::ok);
  EXPECT_EQ(regs.get().INTENCLR, 1u << 7);
  EXPECT_EQ(e.line_event(7), 0u);
  test::hw_set(regs.get().INTFLAG, 1u << 7);
  e.on_interrupt();
  EXPECT_EQ(raised.calls, 0);
}

}  // namespace
}  // namespace swarmsat::bsp
