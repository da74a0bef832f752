# bsp_samd51: the PyCubed (ATSAMD51J19A) flight image swarmsat-samd51.elf/.bin.
# Links the real App (swarmsat_firmware) with this board; never hal_wire, as
# the flight image talks to hardware, not to the simulator.

set(SWARMSAT_FLASH_BUDGET 262144 CACHE STRING "Flight image flash budget in bytes (DESIGN.md §9)")
set(SWARMSAT_RAM_BUDGET 98304 CACHE STRING "Flight image static RAM budget incl. stack (DESIGN.md §9)")

set(SWARMSAT_SAMD51_LD ${PROJECT_SOURCE_DIR}/linker/samd51j19a.ld)

# Host-testable drivers (bsp_samd51/drivers, also built into the host test
# library by tests/bsp_samd51) plus the target-only files of this directory,
# compiled once for both images.
file(GLOB SWARMSAT_SAMD51_DRIVERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drivers/*.cpp)
add_library(swarmsat_bsp_samd51 OBJECT
  ${SWARMSAT_SAMD51_DRIVERS}
  startup.cpp
  cortex_m.cpp
  fault.cpp
  board.cpp
  main.cpp)
target_include_directories(swarmsat_bsp_samd51 PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmsat_bsp_samd51 PRIVATE swarmsat_firmware)
swarmsat_freestanding(swarmsat_bsp_samd51)

find_program(SWARMSAT_READELF NAMES arm-none-eabi-readelf REQUIRED)
find_program(SWARMSAT_NM NAMES arm-none-eabi-nm REQUIRED)

# One flight image linked at `origin`: .elf, .map, size report (which fails
# the build past a budget and deletes the ELF, so an over-budget image never
# reaches objcopy or a later incremental build), the symbol check (no heap,
# stdio, assert, atexit or exception machinery), then .bin.
function(swarmsat_flight_image name origin)
  add_executable(${name} $<TARGET_OBJECTS:swarmsat_bsp_samd51>)
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${SWARMSAT_SAMD51_LD})
  target_link_libraries(${name} PRIVATE swarmsat_firmware)
  set(map ${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
  set(bin ${CMAKE_CURRENT_BINARY_DIR}/${name}.bin)
  target_link_options(${name} PRIVATE -T${SWARMSAT_SAMD51_LD} -Wl,-Map=${map} -Wl,--cref
                      -Wl,--defsym=__flash_origin=${origin})
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND}
      -DMAP=${map}
      -DELF=$<TARGET_FILE:${name}>
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.size.txt
      -DBIN=${bin}
      -DFLASH_BUDGET=${SWARMSAT_FLASH_BUDGET}
      -DRAM_BUDGET=${SWARMSAT_RAM_BUDGET}
      -DREADELF=${SWARMSAT_READELF}
      -P ${PROJECT_SOURCE_DIR}/cmake/size_report.cmake
    COMMAND ${CMAKE_COMMAND} -DNM=${SWARMSAT_NM} -DELF=$<TARGET_FILE:${name}>
      -P ${PROJECT_SOURCE_DIR}/cmake/check_symbols.cmake
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${bin}
    BYPRODUCTS ${bin} ${CMAKE_CURRENT_BINARY_DIR}/${name}.size.txt
    COMMENT "${name}: size report against the budget, then .bin"
    VERBATIM)
endfunction()

# Bare: at 0, for a chip programmed over SWD (OpenOCD) with no bootloader.
swarmsat_flight_image(swarmsat-samd51 0x0)

# Behind PyCubed's 16 KiB UF2 bootloader: at 0x4000, plus the .uf2 to drop
# on the bootloader's USB drive (or flash with bossac --offset=0x4000).
swarmsat_flight_image(swarmsat-samd51-app 0x4000)
add_custom_command(TARGET swarmsat-samd51-app POST_BUILD
  COMMAND ${CMAKE_COMMAND}
    -DBIN=${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51-app.bin
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.uf2
    -DBASE=0x4000
    -DCC=${CMAKE_C_COMPILER}
    -DOBJCOPY=${CMAKE_OBJCOPY}
    -P ${PROJECT_SOURCE_DIR}/cmake/uf2.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.uf2
  COMMENT "swarmsat-samd51.uf2 for the UF2 bootloader (SAMD51 family)"
  VERBATIM)
