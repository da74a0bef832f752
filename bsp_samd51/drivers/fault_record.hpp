// What a fault, an unexpected interrupt or a broken invariant leaves for the
// next boot: one record in .noinit RAM, kept across the SYSRESETREQ that
// follows and rejected by its CRC after power loss. fault.cpp writes it;
// reset_cause reads it to tell a fault reset (lockup) from a plain one.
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
  uint32_t pc;       // stacked PC of the faulting code (0 when not an exception)
  uint32_t lr;       // stacked LR
  uint32_t cfsr;     // SCB configurable fault status
  uint32_t hfsr;     // SCB hard fault status
  uint32_t addr;     // MMFAR or BFAR when valid
  uint32_t ipsr;     // exception number that recorded it
  const char* file;  // invariant: __FILE__ (points into this image's flash)
  int32_t line;      // invariant: __LINE__
  uint32_t crc;      // CRC-32 over everything above
};

// Sets magic and CRC so the record reads as valid.
void seal_fault_record(FaultRecord& r);
bool fault_record_valid(const FaultRecord& r);
// Copies a valid record out of `slot`, then invalidates the slot so the next
// boot does not report it again. Returns whether one was there.
bool take_fault_record(FaultRecord& slot, FaultRecord& out);

}  // namespace swarmsat::bsp
