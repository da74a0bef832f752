#include "bsp_samd51/drivers/clock_init.hpp"

namespace swarmsat::bsp {
namespace {

using regs::gclk::Source;

class BringUp {
 public:
  BringUp(const ClockRegs& r, const PollHook& hook, const ClockLimits& limits, const ClockTrace& trace)
      : r_(r), hook_(hook), limits_(limits), trace_(trace) {}

  ClockResult run();

 private:
  // Records the first failure; the sequence goes on with what still works.
  bool check(bool ok, ClockStep step, hal::Status why = hal::Status::timeout) {
    if (!ok && res_.failed_step == ClockStep::none) {
      res_.status = why;
      res_.failed_step = step;
    }
    return ok;
  }
  bool wait(uint32_t limit, bool (*done)(const ClockRegs&)) {
    return wait_until([&] { return done(r_); }, limit, hook_);
  }
  bool set_generator(uint32_t gen, uint32_t value) {
    r_.gclk.GENCTRL[gen] = value;
    return wait_until([&] { return (r_.gclk.SYNCBUSY & regs::gclk::syncbusy_genctrl(gen)) == 0; },
                      limits_.sync_polls, hook_);
  }

  void cpu_divider();
  void wait_states();
  void cpu_on_dfll();
  void start_crystal();
  void slow_clock();
  bool start_dpll(DpllReference ref);
  void switch_cpu();
  void peripheral_generators();
  void cache();

  const ClockRegs& r_;
  const PollHook& hook_;
  const ClockLimits& limits_;
  const ClockTrace& trace_;
  ClockResult res_{};
};

void BringUp::cpu_divider() {
  // A bootloader may have left the CPU divided; the reset value is /1.
  if (r_.mclk.CPUDIV != regs::mclk::kCpudivDiv1) {
    r_.mclk.INTFLAG = regs::mclk::kIntflagCkrdy;  // clear, then wait for the new one
    r_.mclk.CPUDIV = regs::mclk::kCpudivDiv1;
    check(wait(limits_.sync_polls,
               [](const ClockRegs& c) { return (c.mclk.INTFLAG & regs::mclk::kIntflagCkrdy) != 0; }),
          ClockStep::cpu_divider);
  }
  trace_(ClockStep::cpu_divider);
}

void BringUp::wait_states() {
  // Manual wait states, enough for 120 MHz at any VDD; more than needed at
  // 48 MHz costs only speed, too few at 120 MHz reads wrong instructions.
  using namespace regs::nvm;
  const uint16_t ctrla = r_.nvm.CTRLA;
  r_.nvm.CTRLA = static_cast<uint16_t>((ctrla & ~(kCtrlaRwsMask | kCtrlaAutoWs | kCtrlaWmodeMask)) |
                                       ctrla_rws(kRwsFor120MHz));
  // Read back: without them the switch to 120 MHz must not happen.
  const bool set = (r_.nvm.CTRLA & kCtrlaRwsMask) == ctrla_rws(kRwsFor120MHz);
  check(set, ClockStep::wait_states, hal::Status::io_error);
  res_.wait_states_ok = set;
  trace_(ClockStep::wait_states);
}

void BringUp::cpu_on_dfll() {
  // After reset GCLK0 already runs from the DFLL; a bootloader may have left
  // it on DPLL0, which must not clock the CPU while it is reprogrammed.
  if (regs::gclk::genctrl_source(r_.gclk.GENCTRL[kGenCpu]) != Source::dfll)
    check(set_generator(kGenCpu, regs::gclk::genctrl(Source::dfll, 1)), ClockStep::cpu_on_dfll);
  trace_(ClockStep::cpu_on_dfll);
}

void BringUp::start_crystal() {
  using namespace regs::osc32kctrl;
  // Always on (not on demand) and running in standby: the RTC counts from it.
  r_.osc32k.XOSC32K = static_cast<uint16_t>(kXosc32kEnable | kXosc32kXtalen | kXosc32kEn32k |
                                            kXosc32kRunStdby | xosc32k_startup(kXosc32kStartup) |
                                            kXosc32kCgmXt);
  res_.crystal_ok = wait(limits_.xosc32k_polls, [](const ClockRegs& c) {
    return (c.osc32k.STATUS & kStatusXosc32kRdy) != 0;
  });
  check(res_.crystal_ok, ClockStep::xosc32k);
  trace_(ClockStep::xosc32k);
}

void BringUp::slow_clock() {
  using regs::osc32kctrl::RtcSource;
  const Source src = res_.crystal_ok ? Source::xosc32k : Source::osculp32k;
  bool ok = set_generator(kGen32k, regs::gclk::genctrl(src, 1));
  ok = ok && connect_channel(r_.gclk, regs::gclk::kChannelSlow32k, kGen32k, hook_, limits_.sync_polls) ==
                 hal::Status::ok;
  res_.rtc_source = res_.crystal_ok ? RtcSource::xosc32k : RtcSource::ulp32k;
  r_.osc32k.RTCCTRL = static_cast<uint8_t>(res_.rtc_source);
  check(ok, ClockStep::slow_clock);
  trace_(ClockStep::slow_clock);
}

bool BringUp::start_dpll(DpllReference ref) {
  using namespace regs::oscctrl;
  regs::Dpll& dpll = r_.osc.DPLL[0];
  uint32_t ratio = dpllratio(kDpllLdrXosc, kDpllLdrFracXosc);
  DpllRef refclk = DpllRef::xosc32;
  if (ref == DpllReference::dfll) {
    ratio = dpllratio(kDpllLdrDfll, 0);
    refclk = DpllRef::gclk;
    const bool ok =
        set_generator(kGenDpllRef, regs::gclk::genctrl(Source::dfll, kDpllRefDiv)) &&
        connect_channel(r_.gclk, regs::gclk::kChannelFdpll0, kGenDpllRef, hook_, limits_.sync_polls) ==
            hal::Status::ok;
    trace_(ClockStep::dpll_reference);
    if (!check(ok, ClockStep::dpll_reference)) return false;
  }

  dpll.DPLLCTRLA = 0;
  bool ok = wait(limits_.sync_polls, [](const ClockRegs& c) {
    return (c.osc.DPLL[0].DPLLSYNCBUSY & kDpllSyncbusyEnable) == 0;
  });
  dpll.DPLLRATIO = ratio;
  ok = ok && wait(limits_.sync_polls, [](const ClockRegs& c) {
         return (c.osc.DPLL[0].DPLLSYNCBUSY & kDpllSyncbusyRatio) == 0;
       });
  // Lock bypass: with a 32 kHz reference the DPLL may drop LOCK now and then
  // (SAMD51 errata, as noted by CircuitPython and RIOT); without it the
  // output would gate off each time. WUF: output as soon as it started.
  dpll.DPLLCTRLB = dpllctrlb_refclk(refclk) | kDpllctrlbWuf | kDpllctrlbLbypass;
  trace_(ClockStep::dpll_config);
  if (!check(ok, ClockStep::dpll_config)) return false;

  dpll.DPLLCTRLA = kDpllctrlaEnable;
  ok = wait(limits_.sync_polls, [](const ClockRegs& c) {
    return (c.osc.DPLL[0].DPLLSYNCBUSY & kDpllSyncbusyEnable) == 0;
  });
  trace_(ClockStep::dpll_enable);
  if (!check(ok, ClockStep::dpll_enable)) return false;

  ok = wait(limits_.dpll_ready_polls, [](const ClockRegs& c) {
    return (c.osc.DPLL[0].DPLLSTATUS & kDpllStatusClkRdy) != 0;
  });
  if (ok) {
    res_.dpll_locked = wait(limits_.dpll_lock_polls, [](const ClockRegs& c) {
      return (c.osc.DPLL[0].DPLLSTATUS & kDpllStatusLock) != 0;
    });
  }
  trace_(ClockStep::dpll_ready);
  if (!check(ok, ClockStep::dpll_ready)) {
    dpll.DPLLCTRLA = 0;  // leave it off rather than half started
    return false;
  }
  res_.dpll_ref = ref;
  return true;
}

void BringUp::switch_cpu() {
  const bool ok = set_generator(kGenCpu, regs::gclk::genctrl(Source::dpll0, 1));
  if (check(ok, ClockStep::cpu_switch))
    res_.cpu_hz = res_.dpll_ref == DpllReference::xosc32k ? kCpuHzXosc : kCpuHzDfll;
  trace_(ClockStep::cpu_switch);
}

void BringUp::peripheral_generators() {
  check(set_generator(kGen48MHz, regs::gclk::genctrl(Source::dfll, 1)), ClockStep::peripheral_48m);
  res_.peripheral_hz = kDfllHz;
  trace_(ClockStep::peripheral_48m);

  const bool on_dpll = res_.dpll_ref != DpllReference::none;
  const uint32_t value = on_dpll ? regs::gclk::genctrl(Source::dpll0, kTimebaseDivDpll)
                                 : regs::gclk::genctrl(Source::dfll, kTimebaseDivDfll);
  check(set_generator(kGenTimebase, value), ClockStep::timebase_clock);
  res_.timebase_hz = kTimebaseGclkHz;
  trace_(ClockStep::timebase_clock);
}

void BringUp::cache() {
  using namespace regs::cmcc;
  if ((r_.cmcc.SR & kSrCsts) == 0) {
    r_.cmcc.MAINT0 = kMaint0InvAll;  // only allowed while the cache is off
    r_.cmcc.CTRL = kCtrlCen;
  }
  res_.cache_on = wait(limits_.sync_polls, [](const ClockRegs& c) { return (c.cmcc.SR & kSrCsts) != 0; });
  check(res_.cache_on, ClockStep::cache);
  trace_(ClockStep::cache);
}

ClockResult BringUp::run() {
  cpu_divider();
  wait_states();
  cpu_on_dfll();
  start_crystal();
  slow_clock();
  // Fall back to the DFLL reference once if the crystal path fails.
  bool dpll_ok = res_.crystal_ok && start_dpll(DpllReference::xosc32k);
  if (!dpll_ok) dpll_ok = start_dpll(DpllReference::dfll);
  if (dpll_ok && res_.wait_states_ok) switch_cpu();
  peripheral_generators();
  cache();
  return res_;
}

}  // namespace

ClockResult bring_up_clocks(const ClockRegs& r, const PollHook& hook, const ClockLimits& limits,
                            const ClockTrace& trace) {
  return BringUp(r, hook, limits, trace).run();
}

hal::Status connect_channel(regs::Gclk& gclk, uint32_t channel, uint32_t gen, const PollHook& hook,
                            uint32_t limit) {
  using namespace regs::gclk;
  if (channel >= 48 || gen >= 12) return hal::Status::invalid_argument;
  if ((gclk.PCHCTRL[channel] & kPchctrlWrtlock) != 0) return hal::Status::not_supported;
  gclk.PCHCTRL[channel] = pchctrl(gen);
  const bool ok = wait_until([&] { return (gclk.PCHCTRL[channel] & kPchctrlChen) != 0; }, limit, hook);
  return ok ? hal::Status::ok : hal::Status::timeout;
}

hal::Status connect_sercom(regs::Mclk& mclk, regs::Gclk& gclk, const regs::SercomInstance& sercom, uint32_t gen,
                           const PollHook& hook, uint32_t limit) {
  volatile uint32_t* const masks[] = {&mclk.APBAMASK, &mclk.APBBMASK, &mclk.APBCMASK, &mclk.APBDMASK};
  const auto bus = static_cast<uint8_t>(sercom.apb);
  if (bus >= sizeof(masks) / sizeof(masks[0]) || sercom.apb_bit >= 32) return hal::Status::invalid_argument;
  *masks[bus] = *masks[bus] | (1u << sercom.apb_bit);
  return connect_channel(gclk, sercom.gclk_core, gen, hook, limit);
}

}  // namespace swarmsat::bsp
