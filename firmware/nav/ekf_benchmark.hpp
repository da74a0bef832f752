// The EKF step the benchmarks count (DESIGN.md §9, issue 6): one 1 Hz GPS
// interval = propagation over 1 s (RK4 through the full force model) plus a
// full position-and-velocity update (six scalar measurements), repeated n
// times on a deterministic trajectory with pseudo-random fix noise. The
// same function runs on the Cortex-M4F under QEMU (bsp_qemu "ekf-bench N",
// counted by bench/insncount.c) and on the host (bench/ekf_host_bench under
// callgrind). Returns a checksum of the final state so nothing is optimised
// away and builds can be compared.
#pragma once
#include <cstdint>

namespace swarmsat::nav {

double run_ekf_benchmark(uint32_t steps);

}  // namespace swarmsat::nav
