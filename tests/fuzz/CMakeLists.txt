# Fuzzing rung (DESIGN.md §10, rung 4): one libFuzzer target per parser, with
# AddressSanitizer and UBSan. A standalone project, configured on its own with
# clang (scripts/run-fuzz does this and runs every target):
#
#   cmake -S tests/fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
#   cmake --build build/fuzz -j
#   ./build/fuzz/fuzz_wire_decoder tests/fuzz/corpus/wire_decoder    # (copy it first)
#
# The project sources under test are compiled here directly, with the same
# language rules as in the main build: firmware/ and hal/ without exceptions
# or RTTI, the simulator's scenario parser with them.
cmake_minimum_required(VERSION 3.25)
project(swarmsat_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang "
                      "(Debian: apt-get install clang libclang-rt-14-dev)")
endif()

get_filename_component(SWARMSAT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The flags below set the optimisation level; keep CMake's build types out.
set(CMAKE_BUILD_TYPE "" CACHE STRING "" FORCE)

find_package(nlohmann_json 3.10 REQUIRED)
set(SWARMSAT_EIGEN_INCLUDE /usr/include/eigen3 CACHE PATH "Eigen 3 headers")

# Everything is instrumented for coverage (fuzzer-no-link) and sanitized; the
# fuzz targets link libFuzzer's main.
set(SWARMSAT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
add_compile_options(${SWARMSAT_FUZZ_FLAGS} -Wall -Wextra -Wshadow
                    -fmacro-prefix-map=${SWARMSAT_ROOT}/=)
include_directories(${SWARMSAT_ROOT})
include_directories(SYSTEM ${SWARMSAT_EIGEN_INCLUDE})

# Firmware and HAL sources, built as they fly: no exceptions, no RTTI.
function(swarmsat_fuzz_freestanding name)
  add_library(${name} OBJECT ${ARGN})
  target_compile_options(${name} PRIVATE -fno-exceptions -fno-rtti)
  target_compile_definitions(${name} PUBLIC EIGEN_NO_MALLOC EIGEN_NO_IO)
endfunction()

swarmsat_fuzz_freestanding(fz_wire_codec ${SWARMSAT_ROOT}/hal/wire/codec.cpp)
swarmsat_fuzz_freestanding(fz_wire_link ${SWARMSAT_ROOT}/hal/wire/link.cpp
                           ${SWARMSAT_ROOT}/hal/wire/wire_hal.cpp)
swarmsat_fuzz_freestanding(fz_beacon ${SWARMSAT_ROOT}/firmware/comms/beacon.cpp)
# The boot record sits on the two-copy region (firmware/app/two_copy_region).
swarmsat_fuzz_freestanding(fz_boot_record ${SWARMSAT_ROOT}/firmware/app/boot_record.cpp
                           ${SWARMSAT_ROOT}/firmware/app/two_copy_region.cpp)
swarmsat_fuzz_freestanding(fz_config_parse ${SWARMSAT_ROOT}/firmware/app/config_parse.cpp)
# The GPS receiver's UART stream (NMEA + SkyTraq binary).
swarmsat_fuzz_freestanding(fz_gps ${SWARMSAT_ROOT}/firmware/drivers/gps/gps_parser.cpp
                           ${SWARMSAT_ROOT}/firmware/drivers/gps/skytraq.cpp)
# The uplink command path: frames, tables, authenticator, sequence store, replies.
swarmsat_fuzz_freestanding(fz_commands
  ${SWARMSAT_ROOT}/firmware/comms/command_frame.cpp
  ${SWARMSAT_ROOT}/firmware/comms/command_table.cpp
  ${SWARMSAT_ROOT}/firmware/comms/command_auth.cpp
  ${SWARMSAT_ROOT}/firmware/comms/downlink_frame.cpp
  ${SWARMSAT_ROOT}/firmware/comms/telemetry_snapshot.cpp
  ${SWARMSAT_ROOT}/firmware/core/hmac.cpp
  ${SWARMSAT_ROOT}/firmware/core/sha256.cpp
  ${SWARMSAT_ROOT}/firmware/app/sequence_store.cpp
  ${SWARMSAT_ROOT}/firmware/app/two_copy_region.cpp
  ${SWARMSAT_ROOT}/firmware/app/modes.cpp)

# The crosslink frames, their replay window and the tag helper, with their
# own HMAC objects (not fz_commands', so the target stands alone).
swarmsat_fuzz_freestanding(fz_crosslink
  ${SWARMSAT_ROOT}/firmware/comms/crosslink_frame.cpp
  ${SWARMSAT_ROOT}/firmware/comms/frame_tag.cpp
  ${SWARMSAT_ROOT}/firmware/core/hmac.cpp
  ${SWARMSAT_ROOT}/firmware/core/sha256.cpp)

# The simulator's scenario reader: host code, with exceptions.
# (It reads the power model's spec, whose defaults come from the battery model.)
add_library(fz_scenario OBJECT ${SWARMSAT_ROOT}/port_host/sim/scenario.cpp
  ${SWARMSAT_ROOT}/port_host/sim/power/power_spec.cpp
  ${SWARMSAT_ROOT}/port_host/sim/power/battery.cpp)
target_link_libraries(fz_scenario PUBLIC nlohmann_json::nlohmann_json)

# The ground tool's input parsing and decoder: host code, with exceptions.
add_library(fz_ground OBJECT
  ${SWARMSAT_ROOT}/ground/bytes.cpp
  ${SWARMSAT_ROOT}/ground/capture.cpp
  ${SWARMSAT_ROOT}/ground/command_spec.cpp
  ${SWARMSAT_ROOT}/ground/decode.cpp
  ${SWARMSAT_ROOT}/ground/key_file.cpp
  ${SWARMSAT_ROOT}/ground/record_types.cpp
  ${SWARMSAT_ROOT}/ground/reply.cpp)
target_link_libraries(fz_ground PUBLIC nlohmann_json::nlohmann_json)

# The invariant handler (traps) and nothing else.
add_library(fz_support OBJECT support/invariant_trap.cpp)

set(SWARMSAT_FUZZ_TARGETS "" CACHE INTERNAL "")
function(swarmsat_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} fz_support)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  set(SWARMSAT_FUZZ_TARGETS ${SWARMSAT_FUZZ_TARGETS} ${name} CACHE INTERNAL "")
endfunction()

swarmsat_fuzz_target(wire_decoder fz_wire_codec)
swarmsat_fuzz_target(wire_link fz_wire_link fz_wire_codec)
swarmsat_fuzz_target(beacon_decoder fz_beacon)
swarmsat_fuzz_target(boot_record fz_boot_record)
swarmsat_fuzz_target(config_parse fz_config_parse)
swarmsat_fuzz_target(scenario fz_scenario)
swarmsat_fuzz_target(command_parser fz_commands)
# The decoder also shows flight-log records (downlink data frames).
swarmsat_fuzz_freestanding(fz_log_record ${SWARMSAT_ROOT}/firmware/log/log_record.cpp)
swarmsat_fuzz_target(ground_decode fz_ground fz_commands fz_beacon fz_log_record)
swarmsat_fuzz_target(gps_parser fz_gps)
swarmsat_fuzz_target(crosslink_frame fz_crosslink)

# Writes the seed corpora of command_parser and ground_decode (valid signed
# frames, replies, beacons as text) without python, which CI does not have:
#   build/fuzz/make_fuzz_corpus tests/fuzz/corpus
# The seeds are checked in, like make_corpus.py's; rerun only to change them.
add_executable(make_fuzz_corpus make_fuzz_corpus.cpp)
target_link_libraries(make_fuzz_corpus PRIVATE fz_commands fz_beacon fz_support)
target_link_options(make_fuzz_corpus PRIVATE -fsanitize=address,undefined)
set_target_properties(make_fuzz_corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The list scripts/run-fuzz runs, one name a line.
string(REPLACE ";" "\n" _targets "${SWARMSAT_FUZZ_TARGETS}")
file(WRITE ${CMAKE_BINARY_DIR}/targets.txt "${_targets}\n")
