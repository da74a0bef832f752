// Fault handlers, the invariant handler and the pure-virtual trap (target
// only): each records what happened in the .noinit fault record
// (drivers/fault_record.hpp) and resets the chip. The board's reset-cause
// reader consumes the record at the next boot.
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/fault_record.hpp"

namespace swarmsat::bsp {

// The one fault record, in .noinit: kept across the reset that follows.
FaultRecord& fault_record_slot();

// Records `kind` (with the exception frame when `frame` is non-null) and
// resets through SCB AIRCR SYSRESETREQ.
[[noreturn]] void fault_reset(FaultKind kind, const uint32_t* frame, const char* file, int32_t line);

}  // namespace swarmsat::bsp
