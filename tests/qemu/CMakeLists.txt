# QEMU boot tests of the Cortex-M4F image (DESIGN.md §10, rung 3).
#
# Included from the HOST build. The image needs the cross toolchain, so it is
# built as an ExternalProject from this same source tree into
# ${CMAKE_BINARY_DIR}/qemu-an386; each test then boots it under
# qemu-system-arm and checks the exact semihosting exit code through
# run_qemu.cmake.
#
# For other tests (a simulator scenario with a QEMU satellite):
#   SWARMSAT_AN386_ELF      the image's path (variable in the parent scope
#                           and GLOBAL property of the same name)
#   SWARMSAT_QEMU_ARM       qemu-system-arm (GLOBAL property)
#   swarmsat_an386_image    the target that builds it (add_dependencies)

find_program(SWARMSAT_ARM_GXX arm-none-eabi-g++)
find_program(SWARMSAT_QEMU_ARM qemu-system-arm)
if(NOT SWARMSAT_ARM_GXX OR NOT SWARMSAT_QEMU_ARM)
  message(STATUS "QEMU tests: arm-none-eabi-g++ or qemu-system-arm not found; "
                 "no Cortex-M4F image and no QEMU tests in this build")
  set_property(GLOBAL PROPERTY SWARMSAT_AN386_ELF "")
  set(SWARMSAT_AN386_ELF "" PARENT_SCOPE)
  return()
endif()

include(ExternalProject)

# The repository root (this file is tests/qemu/CMakeLists.txt); the same as
# CMAKE_SOURCE_DIR in the project's own build, and right when a scratch
# project includes this directory too.
get_filename_component(_swarmsat_root "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
set(_an386_dir ${CMAKE_BINARY_DIR}/qemu-an386)
set(_an386_elf ${_an386_dir}/bsp_qemu/swarmsat-an386.elf)
if(CMAKE_BUILD_TYPE)
  set(_an386_build_type ${CMAKE_BUILD_TYPE})
else()
  set(_an386_build_type Release)
endif()

ExternalProject_Add(swarmsat_an386_image
  SOURCE_DIR ${_swarmsat_root}
  BINARY_DIR ${_an386_dir}
  CMAKE_ARGS
    -DSWARMSAT_TARGET=qemu-an386
    -DCMAKE_TOOLCHAIN_FILE=${_swarmsat_root}/cmake/arm-none-eabi.cmake
    -DCMAKE_BUILD_TYPE=${_an386_build_type}
  BUILD_ALWAYS ON          # the firmware sources change under it; its own build is incremental
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${_an386_elf})

set_property(GLOBAL PROPERTY SWARMSAT_AN386_ELF ${_an386_elf})
set_property(GLOBAL PROPERTY SWARMSAT_QEMU_ARM ${SWARMSAT_QEMU_ARM})
set(SWARMSAT_AN386_ELF ${_an386_elf} PARENT_SCOPE)

# swarmsat_qemu_test(<name> MODE "<mode args>" EXPECT <code> [MATCH <regex>])
function(swarmsat_qemu_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "MODE;EXPECT;MATCH" "")
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${SWARMSAT_QEMU_ARM}
      -DELF=${_an386_elf}
      "-DMODE=${arg_MODE}"
      -DEXPECT=${arg_EXPECT}
      "-DMATCH=${arg_MATCH}"
      -DTIMEOUT=60
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.cmake)
  set_tests_properties(${name} PROPERTIES TIMEOUT 90 LABELS qemu)
endfunction()

# Exit codes: bsp_qemu/exit_codes.hpp.
swarmsat_qemu_test(qemu_selftest_pass
  MODE "selftest" EXPECT 0 MATCH "SELFTEST PASS\n")
swarmsat_qemu_test(qemu_selftest_fail
  MODE "selftest fault" EXPECT 3 MATCH "SELFTEST FAIL checks=3\n")
swarmsat_qemu_test(qemu_fault_exit
  MODE "fault" EXPECT 91 MATCH "FAULT busfault [^\n]*bfar=0xf0000000")
swarmsat_qemu_test(qemu_invariant_exit
  MODE "invariant" EXPECT 92 MATCH "INVARIANT [^\n]*main\\.cpp:[0-9]+")
swarmsat_qemu_test(qemu_bad_mode
  MODE "no-such-mode" EXPECT 2 MATCH "USAGE")
# sim mode with nowhere to connect: the open fails at once (no FIFO, no
# directory), so this proves the wire error path without a simulator.
swarmsat_qemu_test(qemu_sim_no_fifo
  MODE "sim ${CMAKE_CURRENT_BINARY_DIR}/no-such-dir/node" EXPECT 5 MATCH "SIM FAIL cannot open")
# The orbit EKF on the Cortex-M4F (issue 6): 100 steps run to completion on
# the FPU image (bench/run-ekf-insns counts their instructions).
swarmsat_qemu_test(qemu_ekf_bench
  MODE "ekf-bench 100" EXPECT 0 MATCH "EKF-BENCH steps=100 checksum=[0-9]+\\.[0-9]+\n")
swarmsat_qemu_test(qemu_ekf_bench_bad_count
  MODE "ekf-bench 12x" EXPECT 2 MATCH "USAGE")
