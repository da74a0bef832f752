# Host unit tests (DESIGN.md §10, rung 1): one GoogleTest binary per component.
#
# Every binary compiles tests/unit/support/invariant.cpp, which defines the
# firmware's invariant handler for tests (print, then abort), so none of them
# needs swarmsat_node.

set(SWARMSAT_UNIT_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/support/invariant.cpp)

function(swarmsat_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${ARG_SOURCES} ${SWARMSAT_UNIT_SUPPORT})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

swarmsat_unit_test(test_crc)
swarmsat_unit_test(test_containers LIBS swarmsat_firmware)
swarmsat_unit_test(test_scheduler LIBS swarmsat_firmware)
swarmsat_unit_test(test_modes LIBS swarmsat_firmware)
swarmsat_unit_test(test_boot_record LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_config_parse LIBS swarmsat_firmware)
swarmsat_unit_test(test_nor_flash LIBS swarmsat_sim)
swarmsat_unit_test(test_wire_link LIBS swarmsat_hal_wire)

# The frame decoder is the parser that faces the other end of a socket: its
# test compiles codec.cpp itself, so the code under test (not only the test)
# runs under the address and undefined-behaviour sanitizers, and a read one
# byte past a truncated frame fails the test.
swarmsat_unit_test(test_wire_codec SOURCES ${PROJECT_SOURCE_DIR}/hal/wire/codec.cpp)
target_compile_options(test_wire_codec PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                       -fno-sanitize-recover=undefined)
target_link_options(test_wire_codec PRIVATE -fsanitize=address,undefined)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_link.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_radio.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_cmd.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_simrf.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_cmdpath.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_power.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_power_fw.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_log.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_i2c.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_nav.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_truth.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_gps.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_sx1280.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_xlink.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_sband.cmake)
