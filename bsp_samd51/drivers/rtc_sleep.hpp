// hal::Power for the board: sleep until a deadline or an event, woken by an
// RTC mode-0 compare (the RTC counts 32.768 kHz and runs in standby) or by
// any other enabled interrupt (EIC edges, UART bytes). Long sleeps use
// STANDBY, short ones IDLE (PM.SLEEPCFG); the time base stops in standby, so
// the sleep is measured with the RTC and added to it. Both RTC readings are
// taken on a tick edge (a wait of at most one 30.5 us tick each), so the
// measured sleep is exact and the time base does not drift over many.
//
// Events: interrupt handlers call raise(mask) (through the board, which
// owns this object); sleep_until returns and clears the pending bits of its
// mask. The check and the WFI run with interrupts masked, so an event raised
// just before the WFI still ends it (a pending interrupt wakes the core
// under PRIMASK) and its handler runs right after.
//
// The WFI and PRIMASK are CpuOps hooks, so a host test can play the sleep.
#pragma once
#include <atomic>
#include <cstdint>

#include "bsp_samd51/drivers/cpu_ops.hpp"
#include "bsp_samd51/drivers/timebase.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/pm.hpp"
#include "bsp_samd51/regs/rtc.hpp"
#include "bsp_samd51/regs/scb.hpp"
#include "hal/power.hpp"
#include "hal/status.hpp"

namespace swarmsat::bsp {

struct SleepConfig {
  uint32_t rtc_hz = 32768;
  // One call sleeps at most this long, so a caller with nothing scheduled
  // still gets control back.
  uint64_t max_sleep_us = 1000000;
  // Shorter sleeps stay in IDLE: leaving STANDBY restarts DPLL0.
  uint64_t standby_min_us = 50000;
  bool allow_standby = true;
};

class RtcSleep final : public hal::Power {
 public:
  // An RTC sync (COUNT, COMP0) takes a few 32 kHz cycles: about 100 us, so
  // 30000 polls (>= 1 ms at 120 MHz) bound it.
  static constexpr uint32_t kSyncPolls = 30000;
  // Interrupts other than the compare (UART bytes...) end a WFI early; each
  // call re-sleeps at most this often before handing control back.
  static constexpr uint32_t kMaxWakeups = 4096;
  // A compare closer than this may pass before its write has synchronised.
  static constexpr uint32_t kMinTicks = 4;

  RtcSleep(regs::RtcMode0& rtc, regs::Pm& pm, regs::Scb& scb, Timebase& clock, const CpuOps& cpu,
           PollHook hook = {}, const SleepConfig& cfg = {});

  // Resets the RTC and starts it counting in mode 0 (32 bit, prescaler 1,
  // COUNTSYNC) with the compare-0 interrupt enabled. Until it has started,
  // sleep_until never sleeps (it returns at once, the caller stays awake).
  hal::Status start();

  hal::EventMask sleep_until(uint64_t deadline_us, hal::EventMask wake_mask) override;

  // For interrupt handlers (and tests): marks events pending.
  void raise(hal::EventMask events) { pending_.fetch_or(events, std::memory_order_relaxed); }
  // RTC interrupt handler body: acknowledges the compare.
  void on_rtc_interrupt();

  void set_allow_standby(bool allow) { cfg_.allow_standby = allow; }
  // While held, every sleep is IDLE however long: for a peripheral that is
  // receiving on a clock that stops in standby (the GPS UART while the
  // receiver is powered, gps_receiver.hpp). Apart from allow_standby, so a
  // release never allows what the configuration forbids. One holder.
  void hold_out_of_standby(bool hold) { standby_held_ = hold; }
  bool standby_held() const { return standby_held_; }

  struct Stats {
    uint32_t idle_sleeps = 0;
    uint32_t standby_sleeps = 0;
    uint32_t sync_timeouts = 0;
    uint32_t wakeup_limit_hits = 0;  // calls that ran out of kMaxWakeups
    uint64_t standby_us = 0;         // time added to the time base after standby
  };
  const Stats& stats() const { return stats_; }
  bool running() const { return running_; }

 private:
  bool read_count(uint32_t& out);
  // Waits for the RTC to tick and returns the new count: the reading is then
  // at the start of a tick, not at an unknown phase inside one.
  bool next_tick(uint32_t& out);
  uint64_t ticks_to_us(uint32_t ticks);
  bool arm_compare(uint32_t compare);
  bool set_sleep_mode(uint8_t mode);
  uint32_t ticks_for(uint64_t us) const;
  // Compare at the deadline (or the one already armed), sleep mode chosen.
  bool arm_wakeup(uint64_t remaining_us, bool& standby);
  // WFI; in standby measured by the RTC and added to the time base.
  void wfi_measured(bool standby);
  // One masked check-arm-WFI round; false when it is time to return.
  bool sleep_once(uint64_t limit_us, hal::EventMask mask, hal::EventMask& fired);

  regs::RtcMode0& rtc_;
  regs::Pm& pm_;
  regs::Scb& scb_;
  Timebase& clock_;
  CpuOps cpu_;
  PollHook hook_;
  SleepConfig cfg_;
  std::atomic<hal::EventMask> pending_{0};
  bool running_ = false;
  bool armed_ = false;
  bool standby_held_ = false;
  uint32_t armed_compare_ = 0;
  uint64_t tick_remainder_ = 0;  // sub-microsecond rest of past standby sleeps, in 1e6/rtc_hz units
  Stats stats_{};
};

}  // namespace swarmsat::bsp
