# swarmsat-an386.elf: the firmware on QEMU mps2-an386 (Cortex-M4F).
# Configured from the top level with -DSWARMSAT_TARGET=qemu-an386 and
# cmake/arm-none-eabi.cmake; run it as bsp_qemu/README.md shows.

set(SWARMSAT_AN386_LD ${PROJECT_SOURCE_DIR}/linker/mps2_an386.ld)
set(SWARMSAT_AN386_MAP ${CMAKE_CURRENT_BINARY_DIR}/swarmsat-an386.map)

add_executable(swarmsat-an386
  startup.cpp
  faults.cpp
  heap_trap.cpp
  stack_usage.cpp
  semihosting.cpp
  semihost_stream.cpp
  cmsdk_uart.cpp
  systick_clock.cpp
  cmdline.cpp
  sim_board.cpp
  main.cpp)
set_target_properties(swarmsat-an386 PROPERTIES
  OUTPUT_NAME swarmsat-an386
  SUFFIX .elf
  LINK_DEPENDS ${SWARMSAT_AN386_LD})
target_include_directories(swarmsat-an386 PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmsat-an386 PRIVATE swarmsat_firmware swarmsat_hal_wire)
swarmsat_freestanding(swarmsat-an386)
# The toolchain file already links with nano.specs, nosys.specs,
# -nostartfiles and --gc-sections.
target_link_options(swarmsat-an386 PRIVATE
  -T${SWARMSAT_AN386_LD}
  -Wl,-Map=${SWARMSAT_AN386_MAP}
  -Wl,--cref
  -Wl,--print-memory-usage)

# After every link: the size, then the proof that nothing allocates or
# formats (no malloc, _sbrk, __assert_func, printf, atexit...).
add_custom_command(TARGET swarmsat-an386 POST_BUILD
  COMMAND ${CMAKE_SIZE} $<TARGET_FILE:swarmsat-an386>
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:swarmsat-an386>
          -P ${PROJECT_SOURCE_DIR}/cmake/check_symbols.cmake
  VERBATIM)
