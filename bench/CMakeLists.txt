# Benchmark helpers (host build): the EKF step for callgrind, and the QEMU
# instruction-counting plugin (bench/run-ekf-insns uses both).
add_executable(ekf_host_bench ekf_host_bench.cpp)
target_link_libraries(ekf_host_bench PRIVATE swarmsat_firmware)
set_target_properties(ekf_host_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_library(insncount SHARED insncount.c)
set_target_properties(insncount PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin C_VISIBILITY_PRESET hidden)
