// The firmware's invariant handler for the fuzz targets: a broken invariant is
// a bug the fuzzer found, so say where and trap (libFuzzer then saves the
// input as a crash).
#include <cstdio>

#include "firmware/core/invariant.hpp"

namespace swarmsat {
void invariant_failed(const char* file, int line) {
  std::fprintf(stderr, "fuzz: invariant failed at %s:%d\n", file, line);
  __builtin_trap();
}
}  // namespace swarmsat
