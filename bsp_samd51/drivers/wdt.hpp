// hal::Watchdog for PyCubed: the SAMD51's internal WDT together with the
// board's external watchdog, whose WDI input (PA23, hardware-facts §7.1)
// must keep toggling. start() arms the WDT with the shortest period not
// below timeout_ms (8 ms .. 16 s, powers of two of 1.024 kHz cycles) in
// ALWAYSON mode, so nothing short of a reset stops it, and drives WDI;
// kick() clears the WDT and toggles WDI.
//
// The user-row fuses may already have enabled the WDT at power-up: an
// always-on one keeps its fused period (fuse_locked() says so), a merely
// enabled one is disabled, given our period, and re-enabled always-on.
//
// kick() never waits: a WDT clear takes a few 1 kHz cycles to synchronise,
// and a kick that finds the previous one still in flight is skipped (the
// counter was cleared milliseconds ago) and counted.
#pragma once
#include <cstdint>

#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "bsp_samd51/regs/wdt.hpp"
#include "hal/status.hpp"
#include "hal/watchdog.hpp"

namespace swarmsat::bsp {

class WdtWatchdog final : public hal::Watchdog {
 public:
  static constexpr uint32_t kMinTimeoutMs = 8;
  static constexpr uint32_t kMaxTimeoutMs = 16000;
  // Enable/disable synchronise in a few 1.024 kHz cycles: >= 10 ms here.
  static constexpr uint32_t kSyncPolls = 300000;

  // `wdi_group`/`wdi_pin`: the PORT group and pin of the external WDI line.
  WdtWatchdog(regs::Wdt& wdt, regs::PortGroup& wdi_group, uint8_t wdi_pin, PollHook hook = {})
      : wdt_(wdt), wdi_(wdi_group), wdi_pin_(wdi_pin), hook_(hook) {}

  // CONFIG.PER for a timeout: the smallest n with 8 * 2^n / 1.024 kHz >= ms.
  static constexpr uint8_t period_code(uint32_t timeout_ms) {
    for (uint32_t n = 0; n < regs::wdt::kPerMax; ++n)
      if (period_ms(n) >= timeout_ms) return static_cast<uint8_t>(n);
    return static_cast<uint8_t>(regs::wdt::kPerMax);
  }
  // Period of CONFIG.PER n in ms (rounded down).
  static constexpr uint32_t period_ms(uint32_t n) { return (8u << n) * 1000u / regs::wdt::kClockHz; }

  hal::Status start(uint32_t timeout_ms) override;
  void kick() override;

  bool started() const { return started_; }
  bool fuse_locked() const { return fuse_locked_; }
  uint32_t kicks() const { return kicks_; }
  uint32_t skipped_clears() const { return skipped_clears_; }

 private:
  bool wait_sync(uint32_t bits);

  uint32_t wdi_mask() const { return 1u << wdi_pin_; }

  regs::Wdt& wdt_;
  regs::PortGroup& wdi_;
  uint8_t wdi_pin_;
  PollHook hook_;
  bool started_ = false;
  bool fuse_locked_ = false;
  uint32_t kicks_ = 0;
  uint32_t skipped_clears_ = 0;
};

}  // namespace swarmsat::bsp
