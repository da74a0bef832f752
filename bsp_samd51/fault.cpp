// Fault handlers, the invariant handler and the pure-virtual trap: each one
// records what happened in .noinit RAM and resets the chip.
#include "bsp_samd51/fault.hpp"

#include "bsp_samd51/cortex_m.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/scb.hpp"
#include "firmware/core/invariant.hpp"

// NOLINTBEGIN(bugprone-reserved-identifier): names the linker script defines
extern "C" {
extern uint32_t __ram_start[];
extern uint32_t __ram_end[];
// NOLINTEND(bugprone-reserved-identifier)
}

namespace swarmsat::bsp {
namespace {

// Mutable global, needed by the fault handlers: they run when no object
// can be trusted. .noinit so the startup code neither zeroes nor copies it
// and it survives the reset that follows the fault.
[[gnu::section(".noinit")]] FaultRecord g_fault_record;

// Exception frames can only be read where RAM is: a fault taken on a wild
// stack pointer must not fault again while recording.
bool frame_readable(const uint32_t* frame) {
  const auto p = reinterpret_cast<uintptr_t>(frame);
  return p >= reinterpret_cast<uintptr_t>(__ram_start) &&
         p + 8 * sizeof(uint32_t) <= reinterpret_cast<uintptr_t>(__ram_end) && (p & 3u) == 0;
}

}  // namespace

FaultRecord& fault_record_slot() { return g_fault_record; }

void fault_reset(FaultKind kind, const uint32_t* frame, const char* file, int32_t line) {
  asm volatile("cpsid i" ::: "memory");
  const regs::Scb& scb = block_at<regs::Scb>(regs::kScbBase);
  FaultRecord r{};
  r.kind = kind;
  if (frame != nullptr && frame_readable(frame)) {
    r.lr = frame[5];
    r.pc = frame[6];
  }
  r.cfsr = scb.CFSR;
  r.hfsr = scb.HFSR;
  // MMARVALID / BFARVALID say which address register holds the culprit.
  if (r.cfsr & regs::scb::kCfsrMmarValid) {
    r.addr = scb.MMFAR;
  } else if (r.cfsr & regs::scb::kCfsrBfarValid) {
    r.addr = scb.BFAR;
  }
  r.ipsr = scb.ICSR & regs::scb::kIcsrVectActiveMask;
  r.file = file;
  r.line = line;
  seal_fault_record(r);
  g_fault_record = r;
  cortex_m::system_reset();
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
extern "C" [[noreturn]] void __cxa_pure_virtual() {  // NOLINT(bugprone-reserved-identifier): the C++ ABI's name
  swarmsat::bsp::fault_reset(swarmsat::bsp::FaultKind::pure_virtual, nullptr, nullptr, 0);
}
