#include "bsp_samd51/ext_watchdog.hpp"

#include "bsp_samd51/regs.hpp"

namespace swarmsat::bsp {
namespace {
// The internal WDT's longest period is 16384 cycles of 1.024 kHz = 16 s.
constexpr uint32_t kMaxTimeoutMs = 16000;
constexpr uint32_t kMinTimeoutMs = 8;
}  // namespace

hal::Status ExternalWatchdog::start(uint32_t timeout_ms) {
  if (timeout_ms < kMinTimeoutMs || timeout_ms > kMaxTimeoutMs || pin_ > 31)
    return hal::Status::invalid_argument;
  if (started_) return hal::Status::ok;  // cannot be stopped or re-armed
  const uint32_t bit = 1u << pin_;
  // Drive low first, then make it an output, so the line never floats high.
  reg::r32(reg::port_reg(group_, reg::kPortOutClr)) = bit;
  reg::r32(reg::port_reg(group_, reg::kPortDirSet)) = bit;
  started_ = true;
  kick();
  return hal::Status::ok;
}

void ExternalWatchdog::kick() {
  if (!started_) return;
  reg::r32(reg::port_reg(group_, reg::kPortOutTgl)) = 1u << pin_;
  ++kicks_;
}

}  // namespace swarmsat::bsp
