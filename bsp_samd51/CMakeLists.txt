# bsp_samd51: the PyCubed (ATSAMD51J19A) flight image swarmsat-samd51.elf/.bin.
# Links the real App (swarmsat_firmware) with this board; never hal_wire, as
# the flight image talks to hardware, not to the simulator.

option(SWARMSAT_BOOTLOADER_OFFSET
       "Link the image at 0x4000, behind PyCubed's 16 KiB UF2 bootloader" OFF)
set(SWARMSAT_FLASH_BUDGET 262144 CACHE STRING "Flight image flash budget in bytes (DESIGN.md §9)")
set(SWARMSAT_RAM_BUDGET 98304 CACHE STRING "Flight image static RAM budget incl. stack (DESIGN.md §9)")

set(SWARMSAT_SAMD51_LD ${PROJECT_SOURCE_DIR}/linker/samd51j19a.ld)

# Host-testable drivers (bsp_samd51/drivers, also built into the host test
# library by tests/bsp_samd51) plus the target-only files of this directory.
file(GLOB SWARMSAT_SAMD51_DRIVERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drivers/*.cpp)
add_executable(swarmsat-samd51
  ${SWARMSAT_SAMD51_DRIVERS}
  startup.cpp
  cortex_m.cpp
  fault.cpp
  board.cpp
  main.cpp)
set_target_properties(swarmsat-samd51 PROPERTIES
  SUFFIX .elf
  LINK_DEPENDS ${SWARMSAT_SAMD51_LD})
target_include_directories(swarmsat-samd51 PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmsat-samd51 PRIVATE swarmsat_firmware)
swarmsat_freestanding(swarmsat-samd51)

set(_map ${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.map)
target_link_options(swarmsat-samd51 PRIVATE
  -T${SWARMSAT_SAMD51_LD}
  -Wl,-Map=${_map}
  -Wl,--cref)
if(SWARMSAT_BOOTLOADER_OFFSET)
  target_link_options(swarmsat-samd51 PRIVATE -Wl,--defsym=__flash_origin=0x4000)
endif()

find_program(SWARMSAT_READELF NAMES arm-none-eabi-readelf REQUIRED)

# Size report first: past a budget it fails the build and deletes the ELF,
# so an over-budget image never reaches objcopy or a later incremental build.
add_custom_command(TARGET swarmsat-samd51 POST_BUILD
  COMMAND ${CMAKE_COMMAND}
    -DMAP=${_map}
    -DELF=$<TARGET_FILE:swarmsat-samd51>
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.size.txt
    -DBIN=${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.bin
    -DFLASH_BUDGET=${SWARMSAT_FLASH_BUDGET}
    -DRAM_BUDGET=${SWARMSAT_RAM_BUDGET}
    -DREADELF=${SWARMSAT_READELF}
    -P ${PROJECT_SOURCE_DIR}/cmake/size_report.cmake
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:swarmsat-samd51>
    ${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.bin
  BYPRODUCTS
    ${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.bin
    ${CMAKE_CURRENT_BINARY_DIR}/swarmsat-samd51.size.txt
  COMMENT "swarmsat-samd51: size report against the budget, then .bin"
  VERBATIM)
