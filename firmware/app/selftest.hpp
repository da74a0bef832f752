// Power-on self-test: CRC check vectors and a fixed-size float matrix solve on
// the FPU. Any failure sends the App to safe mode.
#pragma once
#include <cstdint>

namespace swarmsat::app {

enum SelfTestCheck : uint32_t {
  kCheckCrc16 = 1u << 0,
  kCheckCrc32 = 1u << 1,
  kCheckMatrixSolve = 1u << 2,
};

struct SelfTestResult {
  uint32_t failed = 0;  // SelfTestCheck bits that did not pass
  float solve_error = 0;  // max |x - x_true| of the matrix check
  bool passed() const { return failed == 0; }
};

// `inject_fault` corrupts the CRC input, for the test that proves a failing
// self-test is noticed end to end.
SelfTestResult run_selftest(bool inject_fault);

}  // namespace swarmsat::app
