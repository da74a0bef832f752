/* ATSAMD51J19A flight image: 512 KiB flash at 0, 192 KiB SRAM at 0x20000000
 * (hardware-facts §6.1).
 *
 * Bootloader offset: link with -Wl,--defsym=__flash_origin=0x4000 to place
 * the image behind PyCubed's 16 KiB UF2 bootloader (CMake option
 * SWARMSAT_BOOTLOADER_OFFSET). Without it the image starts at 0.
 *
 * The last two 8 KiB NVM erase blocks of the flash (0x7C000-0x7FFFF) are the
 * boot record (DESIGN.md §4), the two below them (0x78000-0x7BFFF) the
 * command sequence store (the last accepted ground-command sequence, DESIGN.md
 * §7). The code region ends below both, so the link fails ("region FLASH
 * overflowed") before code can overlap them; the ASSERTs at the end check
 * their sizes, their alignment and that no two of image, command store and
 * boot record overlap.
 *
 * Stack: .stack_reserve, 16 KiB at the top of RAM (toolchain-facts §3: the
 * Eigen code needs more than 8 KiB). No heap: the script defines no `end`
 * symbol, so anything that pulls in newlib's malloc (through libnosys's
 * _sbrk) fails the link with "undefined reference to `end'".
 */

__flash_origin = DEFINED(__flash_origin) ? __flash_origin : 0x00000000;
__flash_end = 0x00080000;                  /* 512 KiB */
__nvm_block_size = 0x2000;                 /* 8 KiB NVM erase block */
__nvm_boot_record_size = 2 * __nvm_block_size;
__nvm_command_store_size = 2 * __nvm_block_size;
__nvm_reserved_size = __nvm_command_store_size + __nvm_boot_record_size;
__stack_size = DEFINED(__stack_size) ? __stack_size : 0x4000;

MEMORY
{
  FLASH (rx)   : ORIGIN = __flash_origin, LENGTH = __flash_end - __nvm_reserved_size - __flash_origin
  CMDSEQ (r)   : ORIGIN = __flash_end - __nvm_reserved_size, LENGTH = __nvm_command_store_size
  BOOTREC (r)  : ORIGIN = __flash_end - __nvm_boot_record_size, LENGTH = __nvm_boot_record_size
  RAM (rwx)    : ORIGIN = 0x20000000, LENGTH = 192K
}

/* The boot record's and the command store's flash blocks: addresses only,
 * nothing links there (NvmStorage writes them through NVMCTRL). */
__nvm_boot_record_start = ORIGIN(BOOTREC);
__nvm_boot_record_end = ORIGIN(BOOTREC) + LENGTH(BOOTREC);
__nvm_command_store_start = ORIGIN(CMDSEQ);
__nvm_command_store_end = ORIGIN(CMDSEQ) + LENGTH(CMDSEQ);
__ram_start = ORIGIN(RAM);
__ram_end = ORIGIN(RAM) + LENGTH(RAM);

ENTRY(Reset_Handler)

SECTIONS
{
  /* VTOR needs the table aligned to its size rounded up to a power of two:
   * 153 words -> 1 KiB. Both 0 and 0x4000 satisfy that. */
  .vectors :
  {
    __vectors_start = .;
    KEEP(*(.vectors))
    __vectors_end = .;
  } > FLASH

  .text :
  {
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    . = ALIGN(4);
  } > FLASH

  .rodata :
  {
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: empty with -fno-exceptions, kept for what libgcc brings. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Constructor tables, run by swarmsat_startup (bsp_samd51/startup.cpp). */
  .init_array :
  {
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT_BY_INIT_PRIORITY(.init_array.*) SORT_BY_INIT_PRIORITY(.ctors.*)))
    KEEP(*(.init_array .ctors))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  /* Initialised data: runs in RAM, stored in flash right after the code. */
  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);
  __flash_image_end = LOADADDR(.data) + SIZEOF(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* Neither zeroed nor copied: the fault record and the placeholder boot
   * record storage survive a reset that keeps power (bsp_samd51/README.md). */
  .noinit (NOLOAD) : ALIGN(4)
  {
    __noinit_start = .;
    *(.noinit .noinit.*)
    . = ALIGN(4);
    __noinit_end = .;
  } > RAM

  /* The main stack, at the top of RAM; full-descending from __stack_top. */
  .stack_reserve ORIGIN(RAM) + LENGTH(RAM) - __stack_size (NOLOAD) :
  {
    __stack_limit = .;
    . = . + __stack_size;
    __stack_top = .;
  } > RAM

  /* Nothing of the toolchain's start files (linked with -nostartfiles). */
  /DISCARD/ : { *(.init) *(.fini) *(.fini_array*) *(.dtors*) }

  .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}

ASSERT(__vectors_start == __flash_origin, "vector table must start the image")
ASSERT(__flash_origin % 0x400 == 0, "VTOR needs the vector table 1 KiB aligned")
ASSERT(__vectors_end - __vectors_start == (16 + 137) * 4, "16 core + 137 peripheral vectors")
ASSERT(__flash_image_end <= __nvm_boot_record_start, "code overlaps the boot record blocks")
ASSERT(__nvm_boot_record_start % __nvm_block_size == 0, "boot record not on an NVM block")
ASSERT(__nvm_boot_record_end - __nvm_boot_record_start == 2 * __nvm_block_size,
       "boot record must be two NVM erase blocks")
ASSERT(__nvm_boot_record_end <= __flash_end, "boot record past the end of the flash")
ASSERT(__nvm_command_store_end - __nvm_command_store_start == 2 * __nvm_block_size,
       "command store must be two NVM erase blocks")
ASSERT(__nvm_command_store_start % __nvm_block_size == 0, "command store not on an NVM block")
ASSERT(__flash_image_end <= __nvm_command_store_start, "code overlaps the command store blocks")
ASSERT(__nvm_command_store_end <= __nvm_boot_record_start || __nvm_command_store_start >= __nvm_boot_record_end,
       "command store overlaps the boot record")
ASSERT(__nvm_command_store_start >= 0x40000 && __nvm_boot_record_start >= 0x40000,
       "NVM records must sit in flash bank B, away from the code in bank A")
ASSERT(__noinit_end <= __stack_limit, "static RAM runs into the stack reserve")
ASSERT(__stack_size >= 0x4000, "stack reserve below the 16 KiB the Eigen code needs")
