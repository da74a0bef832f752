// The EKF step on the host, for callgrind (bench/run-ekf-insns):
//   ekf_host_bench N   runs nav::run_ekf_benchmark(N) and prints its checksum.
#include <cstdio>
#include <cstdlib>

#include "firmware/nav/ekf_benchmark.hpp"

int main(int argc, char** argv) {
  const unsigned long n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000;
  std::printf("EKF-BENCH steps=%lu checksum=%.3f\n", n, swarmsat::nav::run_ekf_benchmark(static_cast<uint32_t>(n)));
  return 0;
}
