// Reset entry and vector table of the ATSAMD51J19A: 16 Cortex-M4 entries and
// the 137 peripheral interrupt slots (hardware-facts §6.2). Every peripheral
// handler is a weak alias of Default_Handler, so a driver takes its
// interrupt just by defining the function; an interrupt nobody handles
// records itself and resets (fault.cpp).
//
// Order: FPU on (naked Reset_Handler, before any compiled code), VTOR,
// whatever a bootloader left running switched off, .data/.bss, constructors,
// main. The clocks are brought up by the board, first thing in main
// (board.cpp): the C++ start-up runs on the 48 MHz reset clock.
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/cortex_m.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/nvic.hpp"
#include "bsp_samd51/regs/scb.hpp"
#include "bsp_samd51/regs/systick.hpp"

// NOLINTBEGIN(bugprone-reserved-identifier): names the linker script defines
extern "C" {
// Linker script symbols (linker/samd51j19a.ld).
extern uint32_t __stack_top[];
extern uint32_t __data_load[];
extern uint32_t __data_start[];
extern uint32_t __data_end[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
using InitFn = void (*)();
extern InitFn __preinit_array_start[];
extern InitFn __preinit_array_end[];
extern InitFn __init_array_start[];
extern InitFn __init_array_end[];
// NOLINTEND(bugprone-reserved-identifier)

void Reset_Handler();
void Default_Handler();
void NMI_Handler();
void HardFault_Handler();
void MemManage_Handler();
void BusFault_Handler();
void UsageFault_Handler();
}

// Peripheral IRQ n is entry 16 + n. R() marks a slot the J19A package lacks
// (SERCOM6/7, CAN, GMAC, TC6/7, SDHC1) or the DFP leaves reserved.
#define SAMD51_IRQS(X, R)                                                              \
  X(PM_Handler) X(MCLK_Handler)                                              /* 0-1 */ \
  X(OSCCTRL_0_Handler) X(OSCCTRL_1_Handler) X(OSCCTRL_2_Handler)                       \
  X(OSCCTRL_3_Handler) X(OSCCTRL_4_Handler)                                  /* 2-6 */ \
  X(OSC32KCTRL_Handler) X(SUPC_0_Handler) X(SUPC_1_Handler)                 /* 7-9 */ \
  X(WDT_Handler) X(RTC_Handler)                                            /* 10-11 */ \
  X(EIC_0_Handler) X(EIC_1_Handler) X(EIC_2_Handler) X(EIC_3_Handler)                  \
  X(EIC_4_Handler) X(EIC_5_Handler) X(EIC_6_Handler) X(EIC_7_Handler)                  \
  X(EIC_8_Handler) X(EIC_9_Handler) X(EIC_10_Handler) X(EIC_11_Handler)                \
  X(EIC_12_Handler) X(EIC_13_Handler) X(EIC_14_Handler) X(EIC_15_Handler)  /* 12-27 */ \
  X(FREQM_Handler) X(NVMCTRL_0_Handler) X(NVMCTRL_1_Handler)               /* 28-30 */ \
  X(DMAC_0_Handler) X(DMAC_1_Handler) X(DMAC_2_Handler) X(DMAC_3_Handler)              \
  X(DMAC_4_Handler)                                                        /* 31-35 */ \
  X(EVSYS_0_Handler) X(EVSYS_1_Handler) X(EVSYS_2_Handler) X(EVSYS_3_Handler)          \
  X(EVSYS_4_Handler)                                                       /* 36-40 */ \
  X(PAC_Handler) R() R() R() X(RAMECC_Handler)                             /* 41-45 */ \
  X(SERCOM0_0_Handler) X(SERCOM0_1_Handler) X(SERCOM0_2_Handler) X(SERCOM0_3_Handler)  \
  X(SERCOM1_0_Handler) X(SERCOM1_1_Handler) X(SERCOM1_2_Handler) X(SERCOM1_3_Handler)  \
  X(SERCOM2_0_Handler) X(SERCOM2_1_Handler) X(SERCOM2_2_Handler) X(SERCOM2_3_Handler)  \
  X(SERCOM3_0_Handler) X(SERCOM3_1_Handler) X(SERCOM3_2_Handler) X(SERCOM3_3_Handler)  \
  X(SERCOM4_0_Handler) X(SERCOM4_1_Handler) X(SERCOM4_2_Handler) X(SERCOM4_3_Handler)  \
  X(SERCOM5_0_Handler) X(SERCOM5_1_Handler) X(SERCOM5_2_Handler)                       \
  X(SERCOM5_3_Handler)                                                     /* 46-69 */ \
  R() R() R() R() R() R() R() R() R() R()                                  /* 70-79 */ \
  X(USB_0_Handler) X(USB_1_Handler) X(USB_2_Handler) X(USB_3_Handler) R()  /* 80-84 */ \
  X(TCC0_0_Handler) X(TCC0_1_Handler) X(TCC0_2_Handler) X(TCC0_3_Handler)              \
  X(TCC0_4_Handler) X(TCC0_5_Handler) X(TCC0_6_Handler)                    /* 85-91 */ \
  X(TCC1_0_Handler) X(TCC1_1_Handler) X(TCC1_2_Handler) X(TCC1_3_Handler)              \
  X(TCC1_4_Handler)                                                        /* 92-96 */ \
  X(TCC2_0_Handler) X(TCC2_1_Handler) X(TCC2_2_Handler) X(TCC2_3_Handler) /* 97-100 */ \
  X(TCC3_0_Handler) X(TCC3_1_Handler) X(TCC3_2_Handler)                  /* 101-103 */ \
  X(TCC4_0_Handler) X(TCC4_1_Handler) X(TCC4_2_Handler)                  /* 104-106 */ \
  X(TC0_Handler) X(TC1_Handler) X(TC2_Handler) X(TC3_Handler) X(TC4_Handler)           \
  X(TC5_Handler) R() R()                                                 /* 107-114 */ \
  X(PDEC_0_Handler) X(PDEC_1_Handler) X(PDEC_2_Handler)                  /* 115-117 */ \
  X(ADC0_0_Handler) X(ADC0_1_Handler) X(ADC1_0_Handler) X(ADC1_1_Handler)/* 118-121 */ \
  X(AC_Handler) X(DAC_0_Handler) X(DAC_1_Handler) X(DAC_2_Handler) X(DAC_3_Handler)    \
  X(DAC_4_Handler)                                                       /* 122-127 */ \
  X(I2S_Handler) X(PCC_Handler) X(AES_Handler) X(TRNG_Handler) X(ICM_Handler)          \
  X(PUKCC_Handler) X(QSPI_Handler) X(SDHC0_Handler) R()                  /* 128-136 */

#define SWARMSAT_WEAK_IRQ(name) void name() noexcept __attribute__((weak, alias("Default_Handler")));
#define SWARMSAT_NO_DECL()
extern "C" {
SWARMSAT_WEAK_IRQ(SVC_Handler)
SWARMSAT_WEAK_IRQ(DebugMon_Handler)
SWARMSAT_WEAK_IRQ(PendSV_Handler)
SWARMSAT_WEAK_IRQ(SysTick_Handler)
SAMD51_IRQS(SWARMSAT_WEAK_IRQ, SWARMSAT_NO_DECL)
}

namespace {

union VectorEntry {
  void (*handler)();
  const void* stack;
};

constexpr unsigned kCoreVectors = 16;
constexpr unsigned kPeripheralVectors = 137;  // PERIPH_COUNT_IRQn

}  // namespace

#define SWARMSAT_VECTOR(name) {.handler = (name)},
#define SWARMSAT_RESERVED_IRQ() {.handler = Default_Handler},

// Placed first in flash by the linker script (KEEP(*(.vectors))).
extern "C" [[gnu::section(".vectors"), gnu::used]] const VectorEntry
    swarmsat_vectors[kCoreVectors + kPeripheralVectors] = {
        {.stack = __stack_top},
        {.handler = Reset_Handler},
        {.handler = NMI_Handler},
        {.handler = HardFault_Handler},
        {.handler = MemManage_Handler},
        {.handler = BusFault_Handler},
        {.handler = UsageFault_Handler},
        {.handler = nullptr},  // 7-10 reserved by the architecture
        {.handler = nullptr},
        {.handler = nullptr},
        {.handler = nullptr},
        {.handler = SVC_Handler},
        {.handler = DebugMon_Handler},
        {.handler = nullptr},  // 13 reserved
        {.handler = PendSV_Handler},
        {.handler = SysTick_Handler},
        SAMD51_IRQS(SWARMSAT_VECTOR, SWARMSAT_RESERVED_IRQ)};

static_assert(sizeof(swarmsat_vectors) == (kCoreVectors + kPeripheralVectors) * 4,
              "16 core + 137 SAMD51 peripheral vectors");

// Runs after the FPU is on and before any constructor: memory, then
// constructors. Plain C++; Reset_Handler below calls it and then main.
extern "C" [[gnu::used]] void swarmsat_startup() {
  using namespace swarmsat::bsp;
  regs::Scb& scb = block_at<regs::Scb>(regs::kScbBase);
  // A bootloader may have left VTOR at its own table...
  scb.VTOR = reinterpret_cast<uintptr_t>(swarmsat_vectors);
  // ...and its SysTick and peripheral interrupts running (the UF2 bootloader
  // uses SysTick and USB): none of them has a handler here.
  block_at<regs::SysTick>(regs::kSysTickBase).CSR = 0;
  scb.ICSR = regs::scb::kIcsrPendStClr;
  regs::Nvic& nvic = block_at<regs::Nvic>(regs::kNvicBase);
  for (uint32_t i = 0; i < 8; ++i) {
    nvic.ICER[i] = 0xFFFFFFFFu;
    nvic.ICPR[i] = 0xFFFFFFFFu;
  }
  // Separate MemManage/BusFault/UsageFault handlers, so the record says which.
  scb.SHCSR = scb.SHCSR | regs::scb::kShcsrMemFaultEna | regs::scb::kShcsrBusFaultEna |
              regs::scb::kShcsrUsgFaultEna;

  // Bounded by the linker's symbols, as counts (the symbols are distinct
  // objects to the compiler, so their pointers are not compared); words, as
  // the script aligns both ends to 4. GCC may turn these loops into
  // memcpy/memset calls: newlib's use no static data, so that is safe
  // before .data and .bss exist.
  const size_t data_words = (reinterpret_cast<uintptr_t>(__data_end) - reinterpret_cast<uintptr_t>(__data_start)) / 4;
  const size_t bss_words = (reinterpret_cast<uintptr_t>(__bss_end) - reinterpret_cast<uintptr_t>(__bss_start)) / 4;
  for (size_t i = 0; i < data_words; ++i) __data_start[i] = __data_load[i];
  for (size_t i = 0; i < bss_words; ++i) __bss_start[i] = 0;
  cortex_m::dsb();

  const auto count = [](InitFn* begin, InitFn* end) {
    return (reinterpret_cast<uintptr_t>(end) - reinterpret_cast<uintptr_t>(begin)) / sizeof(InitFn);
  };
  const size_t preinit = count(__preinit_array_start, __preinit_array_end);
  for (size_t i = 0; i < preinit; ++i) __preinit_array_start[i]();
  const size_t init = count(__init_array_start, __init_array_end);
  for (size_t i = 0; i < init; ++i) __init_array_start[i]();
}

// main() never returns on the board; if it does, reset.
extern "C" [[noreturn, gnu::used]] void swarmsat_main_returned() { swarmsat::bsp::cortex_m::system_reset(); }

// Naked: the FPU must be enabled (CPACR CP10/CP11 full access, then DSB/ISB)
// before any compiled code runs, since the compiler may use FP registers
// anywhere with -mfloat-abi=hard. SP is reloaded because a bootloader may
// jump here on its own stack.
extern "C" [[gnu::naked]] void Reset_Handler() {
  asm volatile(
      "movw r0, #:lower16:__stack_top\n\t"
      "movt r0, #:upper16:__stack_top\n\t"
      "mov sp, r0\n\t"
      "movw r0, #0xED88\n\t"  // SCB CPACR
      "movt r0, #0xE000\n\t"
      "ldr r1, [r0]\n\t"
      "orr r1, r1, #0x00F00000\n\t"
      "str r1, [r0]\n\t"
      "dsb\n\t"
      "isb\n\t"
      "bl swarmsat_startup\n\t"
      "bl main\n\t"
      "b swarmsat_main_returned\n\t");
}

// Naked, so the exception frame is untouched when fault.cpp records it.
extern "C" [[gnu::naked]] void Default_Handler() {
  asm volatile("b swarmsat_unexpected_irq\n\t");
}
