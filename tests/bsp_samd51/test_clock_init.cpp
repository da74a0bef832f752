// Clock bring-up against RAM register blocks. A small model plays the
// oscillators in the poll hook (crystal ready after some polls, DPLL ready
// after some polls, CMCC status follows CTRL); the trace snapshots the
// registers after every step, so the tests check the values written and the
// order they were written in. Expected values are worked out by hand here,
// not taken from the driver's constants.
#include <gtest/gtest.h>

#include <vector>

#include "bsp_samd51/drivers/clock_init.hpp"

namespace swarmsat::bsp {
namespace {

struct ClockHw {
  regs::Nvmctrl nvm{};
  regs::Mclk mclk{};
  regs::Osc32kctrl osc32k{};
  regs::Oscctrl osc{};
  regs::Gclk gclk{};
  regs::Cmcc cmcc{};

  // Scenario.
  bool crystal_dead = false;
  bool dpll_dead = false;
  uint32_t crystal_delay = 50;  // polls after enable until XOSC32KRDY
  uint32_t dpll_delay = 20;     // polls after enable until CLKRDY and LOCK
  uint32_t stuck_gclk_sync = 0; // SYNCBUSY bits that never clear

  // Observations.
  uint32_t polls = 0;
  bool cpu_fast_without_wait_states = false;
  struct Snapshot {
    ClockStep step;
    uint32_t genctrl0;
    uint16_t nvm_ctrla;
    uint32_t polls;
  };
  std::vector<Snapshot> trace;

  uint32_t crystal_polls_ = 0;
  uint32_t dpll_polls_ = 0;

  ClockHw() {
    // Reset values (hardware-facts §6.5): CPU on the DFLL via GCLK0, NVM
    // automatic wait states, CPU undivided, DPLL reference XOSC32.
    gclk.GENCTRL[0] = 0x00000106;  // SRC = DFLL (6), GENEN
    nvm.CTRLA = 0x0004;            // AUTOWS
    mclk.CPUDIV = 0x01;
    osc.DPLL[0].DPLLCTRLB = 0x20;
  }

  ClockRegs regs() { return ClockRegs{nvm, mclk, osc32k, osc, gclk, cmcc}; }

  void on_poll() {
    ++polls;
    check_order();
    if (mclk.CPUDIV == 1) mclk.INTFLAG = static_cast<uint8_t>(mclk.INTFLAG | 1u);
    if ((osc32k.XOSC32K & 0x0002) != 0 && (osc32k.STATUS & 1u) == 0) {
      if (!crystal_dead && ++crystal_polls_ >= crystal_delay) osc32k.STATUS = 1u;
    }
    gclk.SYNCBUSY = stuck_gclk_sync;
    regs::Dpll& d = osc.DPLL[0];
    d.DPLLSYNCBUSY = 0;
    if ((d.DPLLCTRLA & 0x02) != 0) {
      if (!dpll_dead && ++dpll_polls_ >= dpll_delay) d.DPLLSTATUS = 0x3;  // LOCK | CLKRDY
    } else {
      d.DPLLSTATUS = 0;
      dpll_polls_ = 0;
    }
    if ((cmcc.CTRL & 1u) != 0) cmcc.SR = 1u;
  }

  // The rule under test: the CPU never runs from DPLL0 with fewer than the
  // 5 wait states 120 MHz needs.
  void check_order() {
    const bool on_dpll = (gclk.GENCTRL[0] & 0x1F) == 7;
    const uint32_t rws = (nvm.CTRLA >> 8) & 0xF;
    if (on_dpll && rws < 5) cpu_fast_without_wait_states = true;
  }

  void on_step(ClockStep step) {
    check_order();
    trace.push_back({step, gclk.GENCTRL[0], nvm.CTRLA, polls});
  }

  PollHook hook() {
    return PollHook{[](void* c) { static_cast<ClockHw*>(c)->on_poll(); }, this};
  }
  ClockTrace tracer() {
    return ClockTrace{[](void* c, ClockStep s) { static_cast<ClockHw*>(c)->on_step(s); }, this};
  }

  std::vector<ClockStep> steps() const {
    std::vector<ClockStep> out;
    for (const Snapshot& s : trace) out.push_back(s.step);
    return out;
  }
  const Snapshot* find(ClockStep step) const {
    for (const Snapshot& s : trace)
      if (s.step == step) return &s;
    return nullptr;
  }
};

// Small bounds so a failing wait ends quickly in the tests.
ClockLimits small_limits() {
  ClockLimits l;
  l.sync_polls = 200;
  l.xosc32k_polls = 5000;
  l.dpll_ready_polls = 3000;
  l.dpll_lock_polls = 1000;
  return l;
}

ClockResult run(ClockHw& hw, const ClockLimits& limits = ClockLimits{}) {
  return bring_up_clocks(hw.regs(), hw.hook(), limits, hw.tracer());
}

TEST(ClockInit, CrystalPathReaches120MHzWithTheRightRegisterValues) {
  ClockHw hw;
  const ClockResult r = run(hw);

  EXPECT_EQ(r.status, hal::Status::ok);
  EXPECT_EQ(r.failed_step, ClockStep::none);
  EXPECT_TRUE(r.crystal_ok);
  EXPECT_EQ(r.dpll_ref, DpllReference::xosc32k);
  EXPECT_TRUE(r.dpll_locked);
  EXPECT_TRUE(r.cache_on);
  // 32768 * (3661 + 1 + 3/32) Hz, just under 120 MHz.
  EXPECT_EQ(r.cpu_hz, 119999488u);
  EXPECT_EQ(r.peripheral_hz, 48000000u);
  EXPECT_EQ(r.timebase_hz, 8000000u);
  EXPECT_EQ(r.rtc_source, regs::osc32kctrl::RtcSource::xosc32k);

  // NVM: RWS = 5 (bits 11:8), AUTOWS and WMODE cleared.
  EXPECT_EQ(hw.nvm.CTRLA, 0x0500);
  // XOSC32K: ENABLE | XTALEN | EN32K | RUNSTDBY | STARTUP 3 | CGM XT.
  EXPECT_EQ(hw.osc32k.XOSC32K, 0x234E);
  EXPECT_EQ(hw.osc32k.RTCCTRL, 5);  // RTCSEL = XOSC32K
  // DPLL0: LDR 3661 = 0xE4D, LDRFRAC 3 at bit 16.
  EXPECT_EQ(hw.osc.DPLL[0].DPLLRATIO, 0x00030E4Du);
  // REFCLK XOSC32 (1 << 5) | WUF (1 << 4) | LBYPASS (1 << 11).
  EXPECT_EQ(hw.osc.DPLL[0].DPLLCTRLB, 0x00000830u);
  EXPECT_EQ(hw.osc.DPLL[0].DPLLCTRLA, 0x02);
  // Generators: SRC | GENEN (bit 8) | IDC for odd dividers (bit 9) | DIV << 16.
  EXPECT_EQ(hw.gclk.GENCTRL[0], 0x00010107u);  // DPLL0 / 1
  EXPECT_EQ(hw.gclk.GENCTRL[1], 0x00010106u);  // DFLL / 1 = 48 MHz
  EXPECT_EQ(hw.gclk.GENCTRL[2], 0x000F0307u);  // DPLL0 / 15 = 8 MHz, IDC
  EXPECT_EQ(hw.gclk.GENCTRL[3], 0x00010105u);  // XOSC32K / 1
  EXPECT_EQ(hw.gclk.GENCTRL[5], 0u);           // the fallback reference stays unused
  EXPECT_EQ(hw.gclk.PCHCTRL[3], 0x43u);        // channel 3 (slow/lock timer) <- GCLK3, CHEN
  EXPECT_EQ(hw.gclk.PCHCTRL[1], 0u);
  // CMCC invalidated, then enabled.
  EXPECT_EQ(hw.cmcc.MAINT0, 1u);
  EXPECT_EQ(hw.cmcc.CTRL, 1u);
}

TEST(ClockInit, WaitStatesAreRaisedBeforeTheCpuSwitchesTo120MHz) {
  ClockHw hw;
  run(hw);
  EXPECT_FALSE(hw.cpu_fast_without_wait_states);

  const std::vector<ClockStep> expected = {
      ClockStep::cpu_divider, ClockStep::wait_states,    ClockStep::cpu_on_dfll,
      ClockStep::xosc32k,     ClockStep::slow_clock,     ClockStep::dpll_config,
      ClockStep::dpll_enable, ClockStep::dpll_ready,     ClockStep::cpu_switch,
      ClockStep::peripheral_48m, ClockStep::timebase_clock, ClockStep::cache};
  EXPECT_EQ(hw.steps(), expected);

  const auto* ws = hw.find(ClockStep::wait_states);
  const auto* sw = hw.find(ClockStep::cpu_switch);
  ASSERT_NE(ws, nullptr);
  ASSERT_NE(sw, nullptr);
  // At the wait-state step the CPU is still on the DFLL, RWS already 5.
  EXPECT_EQ(ws->genctrl0 & 0x1F, 6u);
  EXPECT_EQ((ws->nvm_ctrla >> 8) & 0xF, 5u);
  // The switch step is the first one with the CPU on DPLL0.
  for (const auto& s : hw.trace) {
    if (&s == sw) break;
    EXPECT_NE(s.genctrl0 & 0x1F, 7u) << "CPU on DPLL0 before the switch step";
  }
  EXPECT_EQ(sw->genctrl0 & 0x1F, 7u);
}

TEST(ClockInit, BootloaderLeftTheCpuOnDpll0SoItMovesToTheDfllFirst) {
  ClockHw hw;
  hw.gclk.GENCTRL[0] = 0x00010107;  // DPLL0
  hw.nvm.CTRLA = 0x0504;            // with the wait states it needed
  hw.mclk.CPUDIV = 2;               // and divided
  const ClockResult r = run(hw);
  EXPECT_EQ(r.status, hal::Status::ok);
  EXPECT_EQ(hw.mclk.CPUDIV, 1);
  const auto* dfll = hw.find(ClockStep::cpu_on_dfll);
  const auto* cfg = hw.find(ClockStep::dpll_config);
  ASSERT_NE(dfll, nullptr);
  ASSERT_NE(cfg, nullptr);
  EXPECT_EQ(dfll->genctrl0, 0x00010106u);  // DFLL / 1 before DPLL0 is touched
  EXPECT_EQ(cfg->genctrl0 & 0x1F, 6u);
  EXPECT_EQ(hw.gclk.GENCTRL[0], 0x00010107u);
  EXPECT_FALSE(hw.cpu_fast_without_wait_states);
}

TEST(ClockInit, DeadCrystalFallsBackToTheDfllReferenceWithinItsBound) {
  ClockHw hw;
  hw.crystal_dead = true;
  const ClockLimits limits = small_limits();
  const ClockResult r = run(hw, limits);

  EXPECT_EQ(r.status, hal::Status::timeout);
  EXPECT_EQ(r.failed_step, ClockStep::xosc32k);
  EXPECT_FALSE(r.crystal_ok);
  // The crystal wait gave up after exactly its bound (nothing polled before it).
  const auto* xosc = hw.find(ClockStep::xosc32k);
  ASSERT_NE(xosc, nullptr);
  EXPECT_EQ(xosc->polls, limits.xosc32k_polls);
  // DPLL0 from DFLL/24 = 2 MHz, LDR 59: 120 MHz.
  EXPECT_EQ(r.dpll_ref, DpllReference::dfll);
  EXPECT_EQ(r.cpu_hz, 120000000u);
  EXPECT_EQ(hw.gclk.GENCTRL[5], 0x00180106u);  // DFLL / 24 (even: no IDC)
  EXPECT_EQ(hw.gclk.PCHCTRL[1], 0x45u);        // FDPLL0 reference <- GCLK5, CHEN
  EXPECT_EQ(hw.osc.DPLL[0].DPLLRATIO, 59u);
  EXPECT_EQ(hw.osc.DPLL[0].DPLLCTRLB, 0x00000810u);  // REFCLK GCLK (0) | WUF | LBYPASS
  EXPECT_EQ(hw.gclk.GENCTRL[0], 0x00010107u);
  // 32 kHz things from the ULP oscillator instead.
  EXPECT_EQ(hw.gclk.GENCTRL[3], 0x00010104u);
  EXPECT_EQ(hw.osc32k.RTCCTRL, 1);  // RTCSEL = ULP32K
  EXPECT_EQ(r.rtc_source, regs::osc32kctrl::RtcSource::ulp32k);
  EXPECT_FALSE(hw.cpu_fast_without_wait_states);
}

TEST(ClockInit, DpllThatNeverBecomesReadyLeavesTheCpuAt48MHz) {
  ClockHw hw;
  hw.dpll_dead = true;
  const ClockLimits limits = small_limits();
  const ClockResult r = run(hw, limits);

  EXPECT_EQ(r.status, hal::Status::timeout);
  EXPECT_EQ(r.failed_step, ClockStep::dpll_ready);
  EXPECT_TRUE(r.crystal_ok);
  EXPECT_EQ(r.dpll_ref, DpllReference::none);
  EXPECT_EQ(r.cpu_hz, 48000000u);
  EXPECT_EQ(hw.gclk.GENCTRL[0] & 0x1F, 6u);      // still the DFLL
  EXPECT_EQ(hw.osc.DPLL[0].DPLLCTRLA, 0);        // left off, not half started
  EXPECT_EQ(hw.gclk.GENCTRL[2], 0x00060106u);    // time base 8 MHz = DFLL / 6
  EXPECT_EQ(r.timebase_hz, 8000000u);
  EXPECT_TRUE(r.cache_on);
  // Both references were tried, and the CPU switch never happened.
  int ready_steps = 0;
  for (ClockStep s : hw.steps()) {
    EXPECT_NE(s, ClockStep::cpu_switch);
    if (s == ClockStep::dpll_ready) ++ready_steps;
  }
  EXPECT_EQ(ready_steps, 2);
  // Bounded: a crystal start, two DPLL attempts and nothing else.
  EXPECT_LE(hw.polls, hw.crystal_delay + 2 * limits.dpll_ready_polls + 10 * limits.sync_polls);
}

TEST(ClockInit, GeneratorSyncThatNeverClearsIsReportedAsTheFailedStep) {
  ClockHw hw;
  hw.stuck_gclk_sync = 1u << 2;  // SYNCBUSY.GENCTRL0
  hw.gclk.SYNCBUSY = hw.stuck_gclk_sync;
  const ClockLimits limits = small_limits();
  const ClockResult r = run(hw, limits);
  EXPECT_EQ(r.status, hal::Status::timeout);
  EXPECT_EQ(r.failed_step, ClockStep::cpu_switch);
  EXPECT_EQ(r.cpu_hz, 48000000u);  // not claimed when the switch is not confirmed
  EXPECT_LE(hw.polls, hw.crystal_delay + hw.dpll_delay + 2 * limits.sync_polls);
}

TEST(ClockInit, ConnectChannelSetsGeneratorAndEnable) {
  ClockHw hw;
  EXPECT_EQ(connect_channel(hw.gclk, regs::gclk::kChannelTc0Tc1, kGenTimebase, hw.hook()), hal::Status::ok);
  EXPECT_EQ(hw.gclk.PCHCTRL[9], 0x42u);  // GEN 2 | CHEN
  EXPECT_EQ(connect_channel(hw.gclk, 48, 0, hw.hook()), hal::Status::invalid_argument);
  EXPECT_EQ(connect_channel(hw.gclk, 9, 12, hw.hook()), hal::Status::invalid_argument);
  hw.gclk.PCHCTRL[10] = 0x80;  // WRTLOCK
  EXPECT_EQ(connect_channel(hw.gclk, 10, 1, hw.hook()), hal::Status::not_supported);
  EXPECT_EQ(hw.gclk.PCHCTRL[10], 0x80u);
}

TEST(ClockInit, ConnectSercomSetsItsApbBitOnItsBusAndItsCoreChannel) {
  ClockHw hw;
  hw.mclk.APBAMASK = 0x7FF;  // the reset value: other bits are kept
  hw.mclk.APBBMASK = 0;
  hw.mclk.APBDMASK = 1u << 7;
  EXPECT_EQ(connect_sercom(hw.mclk, hw.gclk, regs::kSercom0, kGen48MHz, hw.hook()), hal::Status::ok);
  EXPECT_EQ(hw.mclk.APBAMASK, 0x7FFu | (1u << 12));
  EXPECT_EQ(hw.gclk.PCHCTRL[7], 0x41u);  // GEN 1 | CHEN
  EXPECT_EQ(connect_sercom(hw.mclk, hw.gclk, regs::kSercom2, kGen48MHz, hw.hook()), hal::Status::ok);
  EXPECT_EQ(hw.mclk.APBBMASK, 1u << 9);
  EXPECT_EQ(hw.gclk.PCHCTRL[23], 0x41u);
  EXPECT_EQ(connect_sercom(hw.mclk, hw.gclk, regs::kSercom5, kGen48MHz, hw.hook()), hal::Status::ok);
  EXPECT_EQ(hw.mclk.APBDMASK, (1u << 7) | (1u << 1));
  EXPECT_EQ(hw.gclk.PCHCTRL[35], 0x41u);
  // A locked channel still gets its bus clock (harmless), and says so.
  hw.gclk.PCHCTRL[34] = 0x80;
  EXPECT_EQ(connect_sercom(hw.mclk, hw.gclk, regs::kSercom4, kGen48MHz, hw.hook()), hal::Status::not_supported);
  EXPECT_EQ(hw.mclk.APBDMASK, (1u << 7) | (1u << 1) | (1u << 0));
}

}  // namespace
}  // namespace swarmsat::bsp
