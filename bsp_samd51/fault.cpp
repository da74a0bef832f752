// Fault handlers, the invariant handler and the pure-virtual trap: each one
// records what happened in .noinit RAM and resets the chip.
#include "bsp_samd51/fault.hpp"

#include <cstddef>

#include "bsp_samd51/regs.hpp"
#include "firmware/core/invariant.hpp"
#include "hal/crc.hpp"

extern "C" {
extern uint32_t __ram_start[];
extern uint32_t __ram_end[];
}

namespace swarmsat::bsp {
namespace {

constexpr uint32_t kFaultMagic = 0x544C4146u;  // "FALT"
constexpr size_t kCrcSpan = offsetof(FaultRecord, crc);

// The one record; .noinit so the startup code neither zeroes nor copies it
// and it survives the reset that follows the fault.
[[gnu::section(".noinit")]] FaultRecord g_fault_record;

uint32_t record_crc(const FaultRecord& r) {
  return hal::crc32(reinterpret_cast<const uint8_t*>(&r), kCrcSpan);
}

// Exception frames can only be read where RAM is: a fault taken on a wild
// stack pointer must not fault again while recording.
bool frame_readable(const uint32_t* frame) {
  const auto p = reinterpret_cast<uintptr_t>(frame);
  return p >= reinterpret_cast<uintptr_t>(__ram_start) &&
         p + 8 * sizeof(uint32_t) <= reinterpret_cast<uintptr_t>(__ram_end) && (p & 3u) == 0;
}

}  // namespace

bool take_fault_record(FaultRecord& out) {
  const FaultRecord r = g_fault_record;
  g_fault_record.magic = 0;
  if (r.magic != kFaultMagic || r.crc != record_crc(r)) return false;
  out = r;
  return true;
}

void system_reset() {
  reg::dsb();  // let outstanding writes (the fault record) finish first
  reg::r32(reg::kScbAircr) = reg::kScbAircrSysResetReq;
  reg::dsb();
  // The reset takes a few cycles; should it never come, fault so the
  // external watchdog (or a core lockup) ends this instead of a silent hang.
  for (uint32_t i = 0; i < 100000u; ++i) asm volatile("" ::: "memory");
  __builtin_trap();
}

void fault_reset(FaultKind kind, const uint32_t* frame, const char* file, int32_t line) {
  asm volatile("cpsid i" ::: "memory");
  FaultRecord r{};
  r.magic = kFaultMagic;
  r.kind = kind;
  if (frame != nullptr && frame_readable(frame)) {
    r.lr = frame[5];
    r.pc = frame[6];
  }
  r.cfsr = reg::r32(reg::kScbCfsr);
  r.hfsr = reg::r32(reg::kScbHfsr);
  // MMARVALID (bit 7) / BFARVALID (bit 15) say which address register holds the culprit.
  if (r.cfsr & (1u << 7)) {
    r.addr = reg::r32(reg::kScbMmfar);
  } else if (r.cfsr & (1u << 15)) {
    r.addr = reg::r32(reg::kScbBfar);
  }
  r.ipsr = reg::r32(reg::kScbIcsr) & reg::kScbIcsrVectActiveMask;
  r.file = file;
  r.line = line;
  r.crc = record_crc(r);
  g_fault_record = r;
  system_reset();
}

}  // namespace swarmsat::bsp

// Called by the naked handlers below with the active stack's exception frame.
extern "C" [[noreturn, gnu::used]] void swarmsat_fault_entry(const uint32_t* frame, uint32_t kind) {
  swarmsat::bsp::fault_reset(static_cast<swarmsat::bsp::FaultKind>(kind), frame, nullptr, 0);
}

// Naked so that nothing touches the (possibly broken) stack before the
// frame pointer is taken: EXC_RETURN bit 2 says whether MSP or PSP holds it.
#define SWARMSAT_STR2(x) #x
#define SWARMSAT_STR(x) SWARMSAT_STR2(x)
#define SWARMSAT_FAULT_HANDLER(name, kind)                                    \
  extern "C" [[gnu::naked, noreturn]] void name() {                          \
    asm volatile(                                                             \
        "tst lr, #4\n\t"                                                      \
        "ite eq\n\t"                                                          \
        "mrseq r0, msp\n\t"                                                   \
        "mrsne r0, psp\n\t"                                                   \
        "movs r1, #" SWARMSAT_STR(kind) "\n\t"                                \
        "b swarmsat_fault_entry\n\t");                                        \
  }

// The numbers are FaultKind values (checked below).
SWARMSAT_FAULT_HANDLER(NMI_Handler, 1)
SWARMSAT_FAULT_HANDLER(HardFault_Handler, 2)
SWARMSAT_FAULT_HANDLER(MemManage_Handler, 3)
SWARMSAT_FAULT_HANDLER(BusFault_Handler, 4)
SWARMSAT_FAULT_HANDLER(UsageFault_Handler, 5)
SWARMSAT_FAULT_HANDLER(swarmsat_unexpected_irq, 6)
static_assert(static_cast<uint32_t>(swarmsat::bsp::FaultKind::nmi) == 1);
static_assert(static_cast<uint32_t>(swarmsat::bsp::FaultKind::hard_fault) == 2);
static_assert(static_cast<uint32_t>(swarmsat::bsp::FaultKind::mem_manage) == 3);
static_assert(static_cast<uint32_t>(swarmsat::bsp::FaultKind::bus_fault) == 4);
static_assert(static_cast<uint32_t>(swarmsat::bsp::FaultKind::usage_fault) == 5);
static_assert(static_cast<uint32_t>(swarmsat::bsp::FaultKind::unexpected_irq) == 6);

namespace swarmsat {
// Broken invariants on the board: record where, then reset (invariant.hpp).
void invariant_failed(const char* file, int line) {
  bsp::fault_reset(bsp::FaultKind::invariant, nullptr, file, line);
}
}  // namespace swarmsat

// An abstract vtable slot was called. Ours instead of libsupc++'s, which
// would pull in std::terminate and abort.
extern "C" [[noreturn]] void __cxa_pure_virtual() {
  swarmsat::bsp::fault_reset(swarmsat::bsp::FaultKind::pure_virtual, nullptr, nullptr, 0);
}
