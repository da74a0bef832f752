// WdtWatchdog against a RAM WDT block and a RAM PORT group: the period code
// for given timeouts, what start() writes for a reset, fuse-enabled or
// fuse-always-on WDT, the kick (CLEAR key and WDI toggle), and the bound of
// a synchronisation that never ends.
#include <gtest/gtest.h>

#include "bsp_samd51/drivers/wdt.hpp"

namespace swarmsat::bsp {
namespace {

constexpr uint8_t kWdiPin = 23;  // PyCubed WDT_WDI = PA23
constexpr uint32_t kWdiMask = 1u << 23;

struct WdtModel {
  regs::Wdt wdt{};
  regs::PortGroup pa{};
  uint32_t stuck_sync = 0;
  uint32_t polls = 0;
  PollHook hook() {
    return PollHook{[](void* c) {
                      auto* m = static_cast<WdtModel*>(c);
                      ++m->polls;
                      m->wdt.SYNCBUSY = m->stuck_sync;
                    },
                    this};
  }
};

TEST(Wdt, PeriodCodeIsTheShortestPeriodNotBelowTheTimeout) {
  static_assert(WdtWatchdog::period_code(8000) == 10);  // 8192 cycles of 1.024 kHz = 8.000 s
  EXPECT_EQ(WdtWatchdog::period_code(1000), 7);          // 1024 cycles = 1.000 s
  EXPECT_EQ(WdtWatchdog::period_code(1001), 8);
  EXPECT_EQ(WdtWatchdog::period_code(4000), 9);
  EXPECT_EQ(WdtWatchdog::period_code(16000), 11);        // the longest: 16384 cycles
  EXPECT_EQ(WdtWatchdog::period_code(100), 4);           // 128 cycles = 125 ms
  EXPECT_EQ(WdtWatchdog::period_code(8), 1);             // 8 cycles is 7.8 ms, too short
  EXPECT_EQ(WdtWatchdog::period_ms(0), 7u);
  EXPECT_EQ(WdtWatchdog::period_ms(11), 16000u);
}

TEST(Wdt, StartArmsAnAlwaysOnWdtAndDrivesWdi) {
  WdtModel m;
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  ASSERT_EQ(w.start(8000), hal::Status::ok);
  EXPECT_EQ(m.wdt.CONFIG, 0x0A);  // PER = 10, no window
  EXPECT_EQ(m.wdt.CTRLA, 0x80);   // ALWAYSON
  EXPECT_EQ(m.wdt.CLEAR, 0xA5);   // the first kick
  EXPECT_EQ(m.pa.OUTCLR, kWdiMask);
  EXPECT_EQ(m.pa.DIRSET, kWdiMask);
  EXPECT_EQ(m.pa.OUTTGL, kWdiMask);
  EXPECT_TRUE(w.started());
  EXPECT_FALSE(w.fuse_locked());
  EXPECT_EQ(w.kicks(), 1u);
}

TEST(Wdt, FuseEnabledWdtIsDisabledReconfiguredAndMadeAlwaysOn) {
  WdtModel m;
  m.wdt.CTRLA = 0x02;   // ENABLE from the user row
  m.wdt.CONFIG = 0x0B;  // its 16 s period
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  ASSERT_EQ(w.start(1000), hal::Status::ok);
  EXPECT_EQ(m.wdt.CONFIG, 0x07);
  EXPECT_EQ(m.wdt.CTRLA, 0x80);
}

TEST(Wdt, FuseAlwaysOnWdtKeepsItsPeriodAndIsStillKicked) {
  WdtModel m;
  m.wdt.CTRLA = 0x82;   // ALWAYSON | ENABLE from the user row
  m.wdt.CONFIG = 0x0B;
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  ASSERT_EQ(w.start(1000), hal::Status::ok);
  EXPECT_TRUE(w.fuse_locked());
  EXPECT_EQ(m.wdt.CONFIG, 0x0B);
  EXPECT_EQ(m.wdt.CTRLA, 0x82);
  EXPECT_EQ(m.wdt.CLEAR, 0xA5);
}

TEST(Wdt, TimeoutOutsideTheWdtRangeIsRefusedWithoutTouchingAnything) {
  WdtModel m;
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  EXPECT_EQ(w.start(7), hal::Status::invalid_argument);
  EXPECT_EQ(w.start(16001), hal::Status::invalid_argument);
  EXPECT_EQ(m.wdt.CTRLA, 0);
  EXPECT_EQ(m.pa.DIRSET, 0u);
  w.kick();  // not started: nothing
  EXPECT_EQ(m.wdt.CLEAR, 0);
  EXPECT_EQ(m.pa.OUTTGL, 0u);
  WdtWatchdog bad_pin(m.wdt, m.pa, 32, m.hook());
  EXPECT_EQ(bad_pin.start(1000), hal::Status::invalid_argument);
}

TEST(Wdt, KickClearsAndTogglesButNeverWaitsForABusyClear) {
  WdtModel m;
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  ASSERT_EQ(w.start(8000), hal::Status::ok);
  m.wdt.CLEAR = 0;
  m.pa.OUTTGL = 0;
  m.wdt.SYNCBUSY = 1u << 4;  // the previous clear still synchronising
  const uint32_t polls = m.polls;
  w.kick();
  EXPECT_EQ(m.wdt.CLEAR, 0);  // skipped, not waited for
  EXPECT_EQ(m.pa.OUTTGL, kWdiMask);
  EXPECT_EQ(w.skipped_clears(), 1u);
  EXPECT_EQ(m.polls, polls);
  m.wdt.SYNCBUSY = 0;
  w.kick();
  EXPECT_EQ(m.wdt.CLEAR, 0xA5);
  EXPECT_EQ(w.kicks(), 3u);
}

TEST(Wdt, StartTwiceDoesNotReconfigure) {
  WdtModel m;
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  ASSERT_EQ(w.start(8000), hal::Status::ok);
  ASSERT_EQ(w.start(1000), hal::Status::ok);
  EXPECT_EQ(m.wdt.CONFIG, 0x0A);
}

TEST(Wdt, SynchronisationThatNeverEndsTimesOutWithinItsBound) {
  WdtModel m;
  m.stuck_sync = 1u << 3;  // ALWAYSON busy forever
  m.wdt.SYNCBUSY = m.stuck_sync;
  WdtWatchdog w(m.wdt, m.pa, kWdiPin, m.hook());
  EXPECT_EQ(w.start(8000), hal::Status::timeout);
  EXPECT_EQ(m.polls, WdtWatchdog::kSyncPolls);
  EXPECT_FALSE(w.started());
}

}  // namespace
}  // namespace swarmsat::bsp
