#pragma once
#include <cstdint>

namespace hal {

enum class ResetCause : uint8_t {
  unknown = 0,
  power_on,
  brown_out,
  external,  // reset pin
  watchdog,
  software,  // requested by the software itself
  lockup,    // fault handler / core lockup
};

constexpr const char* to_string(ResetCause c) {
  switch (c) {
    case ResetCause::unknown: return "unknown";
    case ResetCause::power_on: return "power_on";
    case ResetCause::brown_out: return "brown_out";
    case ResetCause::external: return "external";
    case ResetCause::watchdog: return "watchdog";
    case ResetCause::software: return "software";
    case ResetCause::lockup: return "lockup";
  }
  return "unknown";
}

// Why the processor last reset, and a way to reset it on purpose.
class ResetInfo {
 public:
  virtual ResetCause cause() = 0;
  // Does not return on a board. On the simulator bus the node stops and the
  // simulator restarts it with cause software.
  virtual void reset_now() = 0;

 protected:
  ~ResetInfo() = default;
};

}  // namespace hal
