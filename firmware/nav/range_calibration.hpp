// On-board calibration of the SX1280's ranging (issue 7 item 5): a
// recursive least-squares fit of the affine model
//     true distance = a * raw + b
// against reference distances where both ends know their position (GPS-fed
// orbit filters), as V-R3x did on the ground after the fact (its ridge
// regression). Each pair is one scalar Kalman update of the two-state
// (a, b) with the regressor h = [raw, 1] and the noise of the raw range plus
// the reference's own variance; after a few pairs, pairs whose residual is
// beyond the gate are rejected (a multipath or a wrong peer). An optional
// forgetting factor lets the fit follow a slow drift (temperature). The fit
// and its covariance can be shared with teammates and set by command.
// Double precision: it runs once per exchange (every ~5 s), not per step.
#pragma once
#include <cstdint>

namespace swarmsat::nav {

struct RangeFit {
  double a = 1.0;  // scale
  double b = 0.0;  // offset, m
  // Covariance of (a, b): var_a, cov_ab, var_b.
  double var_a = 0, cov_ab = 0, var_b = 0;
};

struct RangeCalibrationConfig {
  double sigma_raw_m = 0.5;    // the raw range's noise, 1 sigma
  double sigma0_a = 0.05;      // a priori: a = 1 +- 5 %
  double sigma0_b_m = 200.0;   // a priori: b = 0 +- 200 m (AN1200.29 offsets are ~10-100 m)
  double forgetting = 1.0;     // per pair, in (0, 1]; 1 keeps every pair
  double gate_sigma = 5.0;     // residual gate, applied from gate_after pairs on
  uint32_t gate_after = 8;
  // This many rejections in a row mean the unit changed (a step beyond the
  // gate), not outliers: the fit's covariance goes back to the a priori.
  uint32_t reopen_after = 8;
};

struct RangeCalibrationStats {
  uint32_t accepted = 0, rejected = 0, invalid = 0, set_by_command = 0, reopened = 0;
};

class RangeCalibrator {
 public:
  explicit RangeCalibrator(const RangeCalibrationConfig& cfg = {});

  // One exchange: the raw range (m, from the chip) and the reference
  // distance with its variance (m^2). False if gated out or invalid.
  bool add(double raw_m, double reference_m, double reference_var_m2);

  double calibrated(double raw_m) const { return fit_.a * raw_m + fit_.b; }
  // The variance of calibrated(raw) from the fit alone (add the raw noise
  // for a single measurement's).
  double calibrated_variance(double raw_m) const;

  const RangeFit& fit() const { return fit_; }
  // From a command or a teammate's share; refused if not finite or the
  // covariance is not positive definite.
  bool set(const RangeFit& fit);
  // Back to the a priori fit.
  void reset();

  const RangeCalibrationStats& stats() const { return stats_; }
  const RangeCalibrationConfig& config() const { return cfg_; }
  // RMS of the residuals (before their own update) of the pairs accepted
  // once the fit was established (past gate_after), m.
  double residual_rms_m() const;

 private:
  void open_covariance();

  RangeCalibrationConfig cfg_;
  RangeFit fit_;
  RangeCalibrationStats stats_;
  uint32_t since_open_ = 0;  // pairs accepted since the covariance was last opened
  uint32_t rejected_in_a_row_ = 0;
  double residual_sq_sum_ = 0;
  uint32_t residual_n_ = 0;
};

}  // namespace swarmsat::nav
