// hal::Watchdog for PyCubed's external watchdog: its WDI input is PA23
// (hardware-facts §7.1), which firmware must keep toggling; each kick
// toggles it once through PORT OUTTGL. REAL for the external part. The
// SAMD51's internal WDT (WDT CONFIG/CLEAR, §6.7) is armed by the bsp_samd51
// issue; until then `timeout_ms` is only range-checked.
#pragma once
#include <cstdint>

#include "hal/watchdog.hpp"

namespace swarmsat::bsp {

class ExternalWatchdog final : public hal::Watchdog {
 public:
  // PORT group (0 = A, 1 = B) and pin of the WDI line.
  constexpr ExternalWatchdog(uint32_t group, uint32_t pin) : group_(group), pin_(pin) {}

  hal::Status start(uint32_t timeout_ms) override;
  void kick() override;

  uint32_t kicks() const { return kicks_; }

 private:
  uint32_t group_;
  uint32_t pin_;
  bool started_ = false;
  uint32_t kicks_ = 0;
};

}  // namespace swarmsat::bsp
