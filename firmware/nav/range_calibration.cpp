#include "firmware/nav/range_calibration.hpp"

#include <cmath>

namespace swarmsat::nav {
namespace {

bool finite(double v) { return std::isfinite(v); }

}  // namespace

RangeCalibrator::RangeCalibrator(const RangeCalibrationConfig& cfg) : cfg_(cfg) { reset(); }

void RangeCalibrator::open_covariance() {
  fit_.var_a = cfg_.sigma0_a * cfg_.sigma0_a;
  fit_.var_b = cfg_.sigma0_b_m * cfg_.sigma0_b_m;
  fit_.cov_ab = 0;
  since_open_ = 0;
  rejected_in_a_row_ = 0;
}

void RangeCalibrator::reset() {
  fit_ = RangeFit{};
  open_covariance();
  residual_sq_sum_ = 0;
  residual_n_ = 0;
}

double RangeCalibrator::calibrated_variance(double raw_m) const {
  return raw_m * raw_m * fit_.var_a + 2 * raw_m * fit_.cov_ab + fit_.var_b;
}

bool RangeCalibrator::add(double raw_m, double reference_m, double reference_var_m2) {
  if (!finite(raw_m) || !finite(reference_m) || !finite(reference_var_m2) || reference_var_m2 < 0 || raw_m < 0 ||
      reference_m < 0) {
    ++stats_.invalid;
    return false;
  }
  // Forgetting inflates the covariance before the pair is weighed.
  const double lambda = cfg_.forgetting > 0 && cfg_.forgetting <= 1 ? cfg_.forgetting : 1.0;
  double paa = fit_.var_a / lambda, pab = fit_.cov_ab / lambda, pbb = fit_.var_b / lambda;
  // P h, with h = [raw, 1].
  const double ca = paa * raw_m + pab, cb = pab * raw_m + pbb;
  const double r = cfg_.sigma_raw_m * cfg_.sigma_raw_m + reference_var_m2;
  const double s = raw_m * ca + cb + r;
  const double y = reference_m - calibrated(raw_m);
  if (!(s > 0)) {
    ++stats_.invalid;
    return false;
  }
  if (since_open_ >= cfg_.gate_after && y * y > cfg_.gate_sigma * cfg_.gate_sigma * s) {
    ++stats_.rejected;
    if (++rejected_in_a_row_ >= cfg_.reopen_after) {
      open_covariance();  // the next pairs re-establish the fit from here
      ++stats_.reopened;
    }
    return false;
  }
  rejected_in_a_row_ = 0;
  if (since_open_ >= cfg_.gate_after) {
    residual_sq_sum_ += y * y;
    ++residual_n_;
  }
  const double ka = ca / s, kb = cb / s;
  fit_.a += ka * y;
  fit_.b += kb * y;
  // P - K S K^T, in the symmetric form.
  paa -= ka * ca;
  pab -= ka * cb;
  pbb -= kb * cb;
  fit_.var_a = paa > 0 ? paa : 0;
  fit_.cov_ab = pab;
  fit_.var_b = pbb > 0 ? pbb : 0;
  ++stats_.accepted;
  ++since_open_;
  return true;
}

bool RangeCalibrator::set(const RangeFit& fit) {
  const bool ok = finite(fit.a) && finite(fit.b) && finite(fit.var_a) && finite(fit.var_b) && finite(fit.cov_ab) &&
                  fit.a > 0.5 && fit.a < 2.0 && fit.var_a > 0 && fit.var_b > 0 &&
                  fit.cov_ab * fit.cov_ab < fit.var_a * fit.var_b;  // positive definite
  if (!ok) {
    ++stats_.invalid;
    return false;
  }
  fit_ = fit;
  since_open_ = cfg_.gate_after;  // a given fit is an established one
  rejected_in_a_row_ = 0;
  ++stats_.set_by_command;
  return true;
}

double RangeCalibrator::residual_rms_m() const {
  return residual_n_ ? std::sqrt(residual_sq_sum_ / static_cast<double>(residual_n_)) : 0.0;
}

}  // namespace swarmsat::nav
