// hal::Clock from TC0+TC1 as one 32-bit counter at 1 MHz: the counter gives
// the microseconds, the overflow interrupt (every 71.6 minutes) counts the
// wraps, and together they make a 64-bit time that never wraps.
//
// Reading across a wrap: now_us() reads the wrap count, the counter and the
// pending overflow flag, then the wrap count again. A changed wrap count
// means the interrupt ran in between, so it reads again; a pending flag
// with a small counter means a wrap the interrupt has not counted yet. So
// neither a lost nor a double wrap, from thread or interrupt context, with
// or without interrupts masked.
//
// TC0 stops in standby (its GCLK comes from DPLL0); RtcSleep measures such
// a sleep with the RTC and adds it with advance_us(), so the time goes on.
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/cpu_ops.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/tc.hpp"
#include "hal/clock.hpp"
#include "hal/status.hpp"

namespace swarmsat::bsp {

class Timebase final : public hal::Clock {
 public:
  // A COUNT read-sync is a few GCLK cycles; 1000 polls are far more.
  static constexpr uint32_t kSyncPolls = 1000;

  // `gclk_hz`: the TC0/TC1 generator; it must be 1 MHz times one of the TC
  // prescaler divisions (1, 2, 4, 8, 16, 64, 256, 1024).
  Timebase(regs::TcCount32& tc, uint32_t gclk_hz, const CpuOps& cpu, PollHook hook = {});

  // The CTRLA.PRESCALER code that divides gclk_hz to 1 MHz, or -1.
  static constexpr int prescaler_code(uint32_t gclk_hz) {
    for (int code = 0; code < 8; ++code)
      if (gclk_hz == 1000000u * regs::tc::kPrescalerDivs[code]) return code;
    return -1;
  }

  // Resets and starts TC0 in COUNT32 mode with the overflow interrupt on.
  // The board has already clocked TC0 and TC1 (APB mask, GCLK channel 9).
  hal::Status start();

  uint64_t now_us() override;

  // TC0 interrupt handler body: counts a wrap and clears the flag.
  void on_overflow();
  // Adds time that passed while the counter was stopped (standby).
  void advance_us(uint64_t us);

  bool running() const { return running_; }
  uint32_t wraps() const { return wraps_; }
  uint32_t sync_timeouts() const { return sync_timeouts_; }

 private:
  bool read_count(uint32_t& out);

  regs::TcCount32& tc_;
  uint32_t gclk_hz_;
  CpuOps cpu_;
  PollHook hook_;
  bool running_ = false;
  volatile uint32_t wraps_ = 0;          // written only by on_overflow, with interrupts masked
  volatile uint32_t last_count_ = 0;     // used if a read-sync ever times out
  uint64_t offset_us_ = 0;               // written only with interrupts masked (RtcSleep)
  uint32_t sync_timeouts_ = 0;
};

}  // namespace swarmsat::bsp
