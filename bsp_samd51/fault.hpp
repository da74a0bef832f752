// What a fault, an unexpected interrupt or a broken invariant leaves behind
// for the next boot: one record in .noinit RAM (kept across the
// SYSRESETREQ that follows; lost, and detected as invalid, on power loss).
// ResetInfo reads it to tell a software reset from a fault reset.
#pragma once
#include <cstdint>

namespace swarmsat::bsp {

enum class FaultKind : uint32_t {
  none = 0,
  nmi,
  hard_fault,
  mem_manage,
  bus_fault,
  usage_fault,
  unexpected_irq,  // an interrupt fired that no driver handles
  invariant,       // swarmsat::invariant_failed
  pure_virtual,    // a call through an abstract vtable slot
};

struct FaultRecord {
  uint32_t magic;
  FaultKind kind;
  uint32_t pc;      // stacked PC of the faulting code (0 when not an exception)
  uint32_t lr;      // stacked LR
  uint32_t cfsr;    // SCB configurable fault status
  uint32_t hfsr;    // SCB hard fault status
  uint32_t addr;    // MMFAR or BFAR when valid
  uint32_t ipsr;    // exception number that recorded it
  const char* file; // invariant: __FILE__ (points into this image's flash)
  int32_t line;     // invariant: __LINE__
  uint32_t crc;     // CRC-32 over everything above
};

// Returns true and copies the record when a valid one is present, then
// invalidates it so the next reset does not report it again.
bool take_fault_record(FaultRecord& out);

// Records `kind` (with the exception frame when `frame` is non-null) and
// resets through SCB AIRCR SYSRESETREQ.
[[noreturn]] void fault_reset(FaultKind kind, const uint32_t* frame, const char* file,
                              int32_t line);

// SYSRESETREQ; does not return.
[[noreturn]] void system_reset();

}  // namespace swarmsat::bsp
