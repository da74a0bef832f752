// Fault and unexpected-exception handlers, and the firmware's invariant
// handler. Under QEMU a fault must end the run with a distinct exit code (a
// hang would only show up as a test timeout), after a line saying where.
#include <cstdint>

#include "bsp_qemu/cmsdk_uart.hpp"
#include "bsp_qemu/exit_codes.hpp"
#include "bsp_qemu/mmio.hpp"
#include "bsp_qemu/panic.hpp"
#include "bsp_qemu/semihosting.hpp"
#include "firmware/core/invariant.hpp"
#include "firmware/core/line_writer.hpp"

namespace swarmsat::bsp_qemu {
namespace {

template <size_t N>
void hex(LineWriter<N>& w, const char* key, uint32_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  w.ch(' ').str(key).str("=0x");
  for (int shift = 28; shift >= 0; shift -= 4) w.ch(kDigits[(v >> shift) & 0xF]);
}

uint32_t ipsr() {
  uint32_t v;
  asm volatile("mrs %0, ipsr" : "=r"(v));
  return v & 0x1FF;
}

const char* exception_name(uint32_t n) {
  switch (n) {
    case 2: return "nmi";
    case 3: return "hardfault";
    case 4: return "memmanage";
    case 5: return "busfault";
    case 6: return "usagefault";
    case 11: return "svcall";
    case 12: return "debugmon";
    case 14: return "pendsv";
    case 15: return "systick";
    default: return n >= 16 ? "irq" : "reserved";
  }
}

}  // namespace

void panic(const uint8_t* line, size_t len, int exit_code) {
  uart0_panic_write(line, len);
  static constexpr uint8_t kNewline = '\n';
  uart0_panic_write(&kNewline, 1);
  semihost::exit(exit_code);
}

void panic(const char* line, int exit_code) {
  size_t n = 0;
  while (line && line[n]) ++n;
  panic(reinterpret_cast<const uint8_t*>(line), n, exit_code);
}

}  // namespace swarmsat::bsp_qemu

// `frame` is the exception frame the core stacked: r0-r3, r12, lr, pc, xpsr.
extern "C" [[noreturn, gnu::used]] void bsp_fault_report(const uint32_t* frame) {
  using namespace swarmsat::bsp_qemu;
  const uint32_t n = ipsr();
  swarmsat::LineWriter<160> w;
  w.str("FAULT ").str(exception_name(n));
  hex(w, "pc", frame[6]);
  hex(w, "lr", frame[5]);
  hex(w, "xpsr", frame[7]);
  hex(w, "cfsr", reg32(scb::kCfsr));
  hex(w, "hfsr", reg32(scb::kHfsr));
  hex(w, "bfar", reg32(scb::kBfar));
  hex(w, "mmfar", reg32(scb::kMmfar));
  panic(w.data(), w.size(), kExitFault);
}

// Finds the frame on whichever stack was in use (EXC_RETURN bit 2) and leaves
// the work to C++. Naked: no prologue may push onto a stack that broke.
extern "C" [[gnu::naked]] void Fault_Handler() {
  asm volatile(
      "tst   lr, #4\n"
      "ite   eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "b     bsp_fault_report\n");
}

// Nothing in the image enables NMI, SVC, PendSV or any IRQ without giving it
// a handler, so reaching this is a bug of its own.
extern "C" [[noreturn]] void Default_Handler() {
  using namespace swarmsat::bsp_qemu;
  swarmsat::LineWriter<64> w;
  const uint32_t n = ipsr();
  w.str("UNEXPECTED ").str(exception_name(n)).kv("exception", n);
  if (n >= 16) w.kv("irq", n - 16);
  panic(w.data(), w.size(), kExitUnexpectedIrq);
}

namespace swarmsat {

void invariant_failed(const char* file, int line) {
  LineWriter<160> w;
  w.str("INVARIANT ").str(file).ch(':').i64(line);
  bsp_qemu::panic(w.data(), w.size(), bsp_qemu::kExitInvariant);
}

}  // namespace swarmsat
