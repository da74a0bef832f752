#include "firmware/app/selftest.hpp"

#include "firmware/core/crc.hpp"
#include "firmware/core/eigen.hpp"

namespace swarmsat::app {

SelfTestResult run_selftest(bool inject_fault) {
  SelfTestResult res;
  uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  if (inject_fault) check[0] ^= 0x01;
  if (crc16_ccitt(check, sizeof(check)) != 0x29B1) res.failed |= kCheckCrc16;
  if (crc32(check, sizeof(check)) != 0xCBF43926u) res.failed |= kCheckCrc32;

  // A symmetric positive definite system A x = b with a known x, solved by
  // LDLT in single precision: exercises FPU, Eigen's fixed-size kernels and
  // the stack the EKF will need.
  using Mat = Eigen::Matrix<float, 6, 6>;
  using Vec = Eigen::Matrix<float, 6, 1>;
  Mat m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = static_cast<float>(((i * 7 + j * 3) % 11) - 5) / 5.0f;
  const Mat a = m * m.transpose() + 6.0f * Mat::Identity();
  Vec x_true;
  x_true << 1.0f, -2.0f, 0.5f, 3.25f, -0.75f, 2.0f;
  const Vec b = a * x_true;
  const Vec x = a.ldlt().solve(b);
  res.solve_error = (x - x_true).cwiseAbs().maxCoeff();
  if (!(res.solve_error < 1e-4f)) res.failed |= kCheckMatrixSolve;
  return res;
}

}  // namespace swarmsat::app
