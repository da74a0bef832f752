// Vector table and reset for the mps2-an386 (Cortex-M4F).
//
// -nostartfiles: there is no crt0, so this file is the whole path from reset
// to main(): enable the FPU, paint the stack, copy .data, zero .bss, run the
// static constructors, call main(), and hand its result to QEMU as the exit
// code.
#include <cstdint>

#include "bsp_qemu/mmio.hpp"
#include "bsp_qemu/semihosting.hpp"

int main();

// Symbols from linker/mps2_an386.ld.
extern "C" {
extern uint32_t __stack_top[];
extern uint32_t __data_start[];
extern uint32_t __data_end[];
extern const uint32_t __data_load[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
using InitFn = void (*)();
extern const InitFn __preinit_array_start[];
extern const InitFn __preinit_array_end[];
extern const InitFn __init_array_start[];
extern const InitFn __init_array_end[];

[[noreturn]] void Reset_Handler();
void Fault_Handler();    // faults.cpp: HardFault, MemManage, BusFault, UsageFault
void Default_Handler();  // faults.cpp: anything nobody enabled
void SysTick_Handler();  // systick_clock.cpp
[[noreturn]] void bsp_start();
}

namespace {

using Handler = void (*)();

constexpr int kIrqCount = 32;  // the an386's external interrupts

struct VectorTable {
  const void* initial_sp;
  Handler core[15];  // exceptions 1..15
  Handler irq[kIrqCount];
};

// All IRQs start at Default_Handler; a driver that enables one puts its
// handler here.
constexpr VectorTable make_vector_table() {
  VectorTable t{__stack_top,
                {
                    Reset_Handler,
                    Default_Handler,  // NMI
                    Fault_Handler,    // HardFault
                    Fault_Handler,    // MemManage
                    Fault_Handler,    // BusFault
                    Fault_Handler,    // UsageFault
                    nullptr, nullptr, nullptr, nullptr,
                    Default_Handler,  // SVCall
                    Default_Handler,  // DebugMonitor
                    nullptr,
                    Default_Handler,  // PendSV
                    SysTick_Handler,
                },
                {}};
  for (auto& h : t.irq) h = Default_Handler;
  return t;
}

}  // namespace

// Placed at address 0 by the linker script; constinit: it must be in flash
// before the first instruction runs, never built by code.
[[gnu::section(".isr_vector"), gnu::used]] constinit const VectorTable g_vector_table =
    make_vector_table();

// Naked, in assembly: the hard-float ABI lets the compiler use FPU registers
// in any C++ function (even its prologue), and they fault until CPACR grants
// CP10/CP11. So the FPU is switched on before the first compiled instruction.
extern "C" [[noreturn, gnu::naked]] void Reset_Handler() {
  asm volatile(
      // CPACR |= full access for CP10 and CP11 (bits 20..23).
      "movw r0, #0xED88\n"
      "movt r0, #0xE000\n"
      "ldr  r1, [r0]\n"
      "orr  r1, r1, #(0xF << 20)\n"
      "str  r1, [r0]\n"
      "dsb\n"
      "isb\n"
      // Paint the stack reserve below the current SP (see stack_usage.hpp).
      "movw r0, #:lower16:__stack_bottom\n"
      "movt r0, #:upper16:__stack_bottom\n"
      "mov  r1, sp\n"
      "movw r2, #0xA5A5\n"
      "movt r2, #0xA5A5\n"
      "1:\n"
      "cmp  r0, r1\n"
      "bhs  2f\n"
      "str  r2, [r0], #4\n"
      "b    1b\n"
      "2:\n"
      "b    bsp_start\n");
}

extern "C" [[noreturn, gnu::used, gnu::noinline]] void bsp_start() {
  using namespace swarmsat::bsp_qemu;

  const uint32_t* src = __data_load;
  for (uint32_t* dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;

  // The table is at 0 after reset anyway; saying so keeps the image correct
  // if it is ever linked behind a bootloader.
  reg32(scb::kVtor) = reinterpret_cast<uintptr_t>(&g_vector_table);
  // Give each configurable fault its own report (otherwise all escalate to
  // HardFault), and trap integer division by zero as the host build does.
  reg32(scb::kShcsr) =
      reg32(scb::kShcsr) | scb::kShcsrMemFaultEna | scb::kShcsrBusFaultEna | scb::kShcsrUsgFaultEna;
  reg32(scb::kCcr) = reg32(scb::kCcr) | scb::kCcrDiv0Trap;
  asm volatile("dsb\n isb" ::: "memory");

  for (const InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (const InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  semihost::exit(main());
}
