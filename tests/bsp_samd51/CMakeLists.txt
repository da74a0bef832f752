# Register-level host tests of the SAMD51 drivers (bsp_samd51/drivers): each
# driver runs against a RAM register block and the test checks what it wrote.
file(GLOB SWARMSAT_BSP_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bsp_samd51/drivers/*.cpp)
file(GLOB SWARMSAT_BSP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(SWARMSAT_BSP_DRIVER_SOURCES AND SWARMSAT_BSP_TESTS)
  add_library(swarmsat_bsp_samd51_host STATIC ${SWARMSAT_BSP_DRIVER_SOURCES})
  target_include_directories(swarmsat_bsp_samd51_host PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(swarmsat_bsp_samd51_host PUBLIC swarmsat_firmware)
  add_executable(test_bsp_samd51 ${SWARMSAT_BSP_TESTS})
  target_link_libraries(test_bsp_samd51 PRIVATE swarmsat_bsp_samd51_host GTest::gtest_main)
  gtest_discover_tests(test_bsp_samd51 DISCOVERY_TIMEOUT 30 PROPERTIES LABELS bsp)
endif()

# The flight linker script's NVM regions (command store, boot record) and its
# link-time checks, with the cross toolchain if there is one.
find_program(SWARMSAT_ARM_CC arm-none-eabi-gcc)
find_program(SWARMSAT_ARM_NM arm-none-eabi-nm)
if(SWARMSAT_ARM_CC AND SWARMSAT_ARM_NM)
  add_test(NAME bsp_samd51_linker_nvm_regions COMMAND ${CMAKE_COMMAND}
    -DCC=${SWARMSAT_ARM_CC} -DNM=${SWARMSAT_ARM_NM}
    -DLD_SCRIPT=${CMAKE_SOURCE_DIR}/linker/samd51j19a.ld
    -DPROBE=${CMAKE_CURRENT_SOURCE_DIR}/linker_probe.c
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/linker_nvm_regions
    -P ${CMAKE_CURRENT_SOURCE_DIR}/linker_nvm_regions.cmake)
  set_tests_properties(bsp_samd51_linker_nvm_regions PROPERTIES LABELS bsp TIMEOUT 120)
else()
  message(STATUS "bsp_samd51: arm-none-eabi-gcc or -nm missing; no linker region test")
endif()
