// Clock bring-up of the ATSAMD51J19A on PyCubed: the CPU from the 48 MHz
// DFLL it resets on to 120 MHz from DPLL0, locked to the 32.768 kHz crystal
// (XOSC32K); if the crystal does not start, DPLL0 is referenced to the DFLL
// instead (DFLL/24 = 2 MHz x 60), as CircuitPython does on crystal-less
// boards. The flash wait states go up before the CPU speeds up, the CMCC
// cache is switched on, and the generators the peripherals use are set:
//
//   GCLK0  CPU        DPLL0 120 MHz (DFLL 48 MHz if DPLL0 failed)
//   GCLK1  48 MHz     DFLL, for the SERCOM cores and the ADC
//   GCLK2  8 MHz      DPLL0/15 (or DFLL/6), for the TC0/TC1 time base
//   GCLK3  32.768 kHz XOSC32K (or OSCULP32K), for SERCOMx_SLOW and the
//                     DPLL lock timer (peripheral channel 3)
//   GCLK5  2 MHz      DFLL/24, DPLL0 reference in the fallback only
//
// Every wait is bounded; the result says which step failed first, and the
// bring-up carries on with what works (the CPU then stays at 48 MHz).
#pragma once
#include <cstdint>

#include "bsp_samd51/regs/cmcc.hpp"
#include "bsp_samd51/regs/gclk.hpp"
#include "bsp_samd51/regs/mclk.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/nvmctrl.hpp"
#include "bsp_samd51/regs/osc32kctrl.hpp"
#include "bsp_samd51/regs/oscctrl.hpp"
#include "bsp_samd51/regs/sercom.hpp"
#include "hal/status.hpp"

namespace swarmsat::bsp {

inline constexpr uint32_t kGenCpu = 0;
inline constexpr uint32_t kGen48MHz = 1;
inline constexpr uint32_t kGenTimebase = 2;
inline constexpr uint32_t kGen32k = 3;
inline constexpr uint32_t kGenDpllRef = 5;

inline constexpr uint32_t kXosc32kHz = 32768;
inline constexpr uint32_t kDfllHz = 48000000;
inline constexpr uint32_t kTimebaseGclkHz = 8000000;
// DPLL0 from XOSC32K: 32768 * (3661 + 1 + 3/32) = 119 999 488 Hz, the
// nearest ratio that does not exceed the rated 120 MHz (LDRFRAC 4 would be
// 512 Hz over).
inline constexpr uint32_t kDpllLdrXosc = 3661;
inline constexpr uint32_t kDpllLdrFracXosc = 3;
inline constexpr uint32_t kCpuHzXosc = kXosc32kHz * (kDpllLdrXosc + 1) + kXosc32kHz * kDpllLdrFracXosc / 32;
// DPLL0 from DFLL/24 = 2 MHz: 2 MHz * (59 + 1) = 120 MHz.
inline constexpr uint32_t kDpllRefDiv = 24;
inline constexpr uint32_t kDpllLdrDfll = 59;
inline constexpr uint32_t kCpuHzDfll = kDfllHz / kDpllRefDiv * (kDpllLdrDfll + 1);
// GCLK2 dividers to 8 MHz from each CPU source.
inline constexpr uint32_t kTimebaseDivDpll = 15;
inline constexpr uint32_t kTimebaseDivDfll = 6;
// XOSC32K start-up count 3 (about 1 s): a slow-starting crystal (cold, or
// the rev B erratum) gets time before it is trusted.
inline constexpr uint32_t kXosc32kStartup = 3;

enum class ClockStep : uint8_t {
  none = 0,
  cpu_divider,     // MCLK.CPUDIV = 1
  wait_states,     // NVMCTRL.CTRLA.RWS = 5, before any speed-up
  cpu_on_dfll,     // GCLK0 on the DFLL while DPLL0 is reprogrammed
  xosc32k,         // 32.768 kHz crystal started (or not)
  slow_clock,      // GCLK3 32 kHz, channel 3, RTC clock source
  dpll_reference,  // fallback only: GCLK5 = DFLL/24 into the FDPLL0 channel
  dpll_config,     // DPLL0 disabled, ratio and reference written
  dpll_enable,
  dpll_ready,      // DPLLSTATUS.CLKRDY
  cpu_switch,      // GCLK0 = DPLL0
  peripheral_48m,  // GCLK1 = DFLL
  timebase_clock,  // GCLK2 = 8 MHz
  cache,           // CMCC on
};

enum class DpllReference : uint8_t { none = 0, xosc32k, dfll };

struct ClockResult {
  hal::Status status = hal::Status::ok;  // the first failure (timeout, or io_error for a read-back), else ok
  ClockStep failed_step = ClockStep::none;
  DpllReference dpll_ref = DpllReference::none;
  bool crystal_ok = false;
  bool wait_states_ok = false;  // RWS read back as 5; without it the CPU stays at 48 MHz
  bool dpll_locked = false;  // LOCK seen; with LBYPASS only CLKRDY gates the switch
  bool cache_on = false;
  uint32_t cpu_hz = kDfllHz;
  uint32_t peripheral_hz = kDfllHz;  // GCLK1
  uint32_t timebase_hz = kTimebaseGclkHz;  // GCLK2
  uint32_t slow_hz = kXosc32kHz;  // GCLK3
  regs::osc32kctrl::RtcSource rtc_source = regs::osc32kctrl::RtcSource::ulp32k;
};

// Upper bounds of each wait, in polls. A poll is at least 4 cycles, so at
// 48 MHz: sync 100k polls >= 8 ms (a GCLK3 sync is a few 32 kHz cycles),
// crystal 40M >= 3 s (1 s start-up count plus the crystal's own start),
// DPLL ready 6M >= 0.5 s, DPLL lock 2M >= 0.17 s.
struct ClockLimits {
  uint32_t sync_polls = 100000;
  uint32_t xosc32k_polls = 40000000;
  uint32_t dpll_ready_polls = 6000000;
  uint32_t dpll_lock_polls = 2000000;
};

struct ClockRegs {
  regs::Nvmctrl& nvm;
  regs::Mclk& mclk;
  regs::Osc32kctrl& osc32k;
  regs::Oscctrl& osc;
  regs::Gclk& gclk;
  regs::Cmcc& cmcc;
};

// Told each step right after its writes, so a test can check the order of
// the sequence against the registers.
struct ClockTrace {
  void (*fn)(void* ctx, ClockStep step) = nullptr;
  void* ctx = nullptr;
  void operator()(ClockStep step) const {
    if (fn) fn(ctx, step);
  }
};

ClockResult bring_up_clocks(const ClockRegs& r, const PollHook& hook, const ClockLimits& limits = {},
                            const ClockTrace& trace = {});

// Routes generator `gen` to peripheral channel `channel` (PCHCTRL), waiting
// until CHEN reads back as the datasheet asks. not_supported if the channel
// is write-locked, timeout if CHEN never reads back.
hal::Status connect_channel(regs::Gclk& gclk, uint32_t channel, uint32_t gen, const PollHook& hook,
                            uint32_t limit = ClockLimits{}.sync_polls);

// A SERCOM's two clocks: its bus clock (the instance's bit in MCLK
// APBxMASK, other bits kept) on, then its core channel (GCLK_SERCOMx_CORE)
// from generator `gen` as connect_channel does. The core clock's rate is
// the caller's to know (the generator's), for the baud or bit rate.
hal::Status connect_sercom(regs::Mclk& mclk, regs::Gclk& gclk, const regs::SercomInstance& sercom, uint32_t gen,
                           const PollHook& hook, uint32_t limit = ClockLimits{}.sync_polls);

}  // namespace swarmsat::bsp
