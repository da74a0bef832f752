#include "firmware/tasks/dosimetry.hpp"

#include <cmath>

namespace swarmsat::tasks {

double threshold_shift_v(const RadfetResponse& r, double dose_gy) {
  if (!(dose_gy > 0)) return 0;
  return r.b == 1.0 ? r.a_v * dose_gy : r.a_v * std::pow(dose_gy, r.b);
}

double dose_from_shift_gy(const RadfetResponse& r, double shift_v) {
  if (!(shift_v > 0) || !(r.a_v > 0) || !(r.b > 0)) return 0;
  const double x = shift_v / r.a_v;
  return r.b == 1.0 ? x : std::pow(x, 1.0 / r.b);
}

double compensated_shift_v(const RadfetResponse& r, double volts, double temperature_c) {
  return volts - r.v0_v - r.tc_v_per_c * (temperature_c - r.t_ref_c);
}

double dose_gy(const RadfetResponse& r, double volts, double temperature_c) {
  return dose_from_shift_gy(r, compensated_shift_v(r, volts, temperature_c));
}

}  // namespace swarmsat::tasks
