/*
 * swarmsat on QEMU mps2-an386 (Cortex-M4F).
 *
 * The an386 has 4 MB of RAM at 0x00000000 and at 0x20000000, but we give the
 * linker only the ATSAMD51J19A's sizes (512 KiB flash at 0, 192 KiB SRAM at
 * 0x20000000), so the QEMU image shows the flight budget and a section that
 * would not fit the chip fails the link here too.
 *
 * RAM layout, low to high:
 *   .stack_reserve  the main stack; it grows down towards 0x20000000, so an
 *                   overflow leaves SRAM (a bus fault on the SAMD51; QEMU's
 *                   unimplemented region below discards the writes and the
 *                   code derails into a fault soon after) instead of silently
 *                   overwriting .data/.bss. startup.cpp paints it so the
 *                   high-water mark can be reported.
 *   .data           initialised data, copied from its load address in flash
 *   .bss            zeroed at reset
 *
 * There is no heap: no `end`, `__heap_start` or `_end` is provided, and
 * bsp_qemu/heap_trap.cpp defines malloc/free/_sbrk as traps. A libc routine
 * that wants a heap either fails to link or is caught by the symbol check
 * that runs after every link (bsp_qemu/check_symbols.cmake).
 */

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 192K
}

ENTRY(Reset_Handler)

/* Eigen's fixed-size kernels need several KiB (toolchain-facts §3: a 13x13
 * float EKF step takes 4.3 KiB at -Os, more at -O2); 16 KiB is the floor. */
__stack_size = DEFINED(__stack_size) ? __stack_size : 16K;

SECTIONS
{
  /* The core fetches the initial SP and the reset vector from address 0. */
  .isr_vector ORIGIN(FLASH) :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    . = ALIGN(4);
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables from libgcc; unused (-fno-exceptions) but kept where the
   * toolchain expects them rather than as orphans. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Static constructors, run by bsp_start() (-nostartfiles: no crt0). */
  .preinit_array :
  {
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array*))
    __preinit_array_end = .;
  } > FLASH
  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT_BY_INIT_PRIORITY(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH
  /* The image never returns from main (it exits through semihosting), so
   * destructors are never run: no KEEP, --gc-sections drops them. */
  .fini_array : { *(SORT_BY_INIT_PRIORITY(.fini_array.*)) *(.fini_array) } > FLASH

  .stack_reserve (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_bottom = .;
    . = . + __stack_size;
    . = ALIGN(8);
    __stack_top = .;   /* initial SP: the first word of the vector table */
  } > RAM

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* Static RAM in use (stack included), for the budget check. */
  __ram_used = __bss_end - ORIGIN(RAM);
  __flash_used = LOADADDR(.data) + SIZEOF(.data) - ORIGIN(FLASH);

  ASSERT(__stack_size >= 16K, "stack reserve must be at least 16 KiB (Eigen)")
  ASSERT(SIZEOF(.isr_vector) > 0, "no vector table: bsp_qemu/startup.cpp not linked")

  .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
