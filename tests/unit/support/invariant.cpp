// The firmware's invariant handler for the unit tests: a broken invariant is a
// bug in the code under test, so say where and abort (the test then fails).
#include <cstdio>
#include <cstdlib>

#include "firmware/core/invariant.hpp"

namespace swarmsat {
void invariant_failed(const char* file, int line) {
  std::fprintf(stderr, "unit test: invariant failed at %s:%d\n", file, line);
  std::abort();
}
}  // namespace swarmsat
