#include "port_host/sim/orbit/ephemeris.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::orbit {

Ephemeris::Ephemeris(const ClassicalElements& el, double duration_s, double step_s) : step_s_(step_s) {
  TwoBodyJ2Propagator p(el, {std::min(5.0, step_s), true});
  const size_t n = static_cast<size_t>(std::ceil(std::max(0.0, duration_s) / step_s)) + 2;
  rows_.reserve(n);
  for (size_t k = 0; k < n; ++k) rows_.push_back(p.state_at(static_cast<double>(k) * step_s));
}

Ephemeris::Ephemeris(const ClassicalElements& el, double duration_s, const TruthConfig& truth, double step_s)
    : step_s_(step_s) {
  TruthPropagator p(el, truth);
  const size_t n = static_cast<size_t>(std::ceil(std::max(0.0, duration_s) / step_s)) + 2;
  rows_.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * step_s;
    rows_.push_back(p.state_at(t));
    p.forget_before(t);  // rows are read forward only: keep the memory flat
  }
}

StateVector Ephemeris::state_at(double t_s) const {
  const double u = std::clamp(t_s / step_s_, 0.0, static_cast<double>(rows_.size() - 1));
  const size_t k = std::min(static_cast<size_t>(u), rows_.size() - 2);
  const double s = u - static_cast<double>(k);
  const StateVector& a = rows_[k];
  const StateVector& b = rows_[k + 1];
  const double h = step_s_;
  // Cubic Hermite basis on [0, 1].
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1;
  const double d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  StateVector out;
  out.r = h00 * a.r + (h10 * h) * a.v + h01 * b.r + (h11 * h) * b.v;
  out.v = (d00 / h) * a.r + d10 * a.v + (d01 / h) * b.r + d11 * b.v;
  return out;
}

}  // namespace swarmsat::sim::orbit
