// A 2S Li-ion pack for the power model (issue 5, item 1).
//
// State: the charge q in coulombs, 0 ≤ q ≤ Q = capacity_mah · 3.6.
// SoC = q / Q. Open-circuit voltage OCV(SoC) by linear interpolation in a
// table (the default below); terminal voltage
//   V = OCV(SoC) − I · R            (I > 0 discharging, I < 0 charging)
// and dq/dt = −I, integrated by the caller's steps (coulomb counting; no
// rate-capacity (Peukert) effect, no temperature, no ageing, no relaxation
// dynamics: R is a pure series resistance).
//
// Clamps:
// - full (q = Q): charge stops there; whoever charges must shed the excess
//   (PowerModel throttles the charger to the load).
// - empty (q = 0) with a discharge asked for: the pack cannot deliver; the
//   terminal voltage collapses to `collapse_v` (5.0 V = 2.5 V per cell, the
//   cells' discharge cut-off, where a protection circuit would open) and no
//   charge moves.
// - brown-out: a latched flag, set when the terminal voltage falls below
//   `brownout_v` (6.0 V: 3.0 V per cell; also PyCubed's `vlowbatt` in the
//   beepsat example, prior-art.md), cleared when it is back at or above
//   `recover_v` (7.2 V at rest = 10 % SoC in the default table), so the
//   satellite does not flicker on and off at the threshold.
//
// Default OCV table (per cell × 2; a representative NMC/graphite 18650 rest
// curve, shape as in published OCV-SoC curves of such cells, not a measured
// curve of any flight pack [assumption]). 0 % is the rested voltage after
// the rated capacity is drawn (~3.5 V per cell; the cells' 2.5–3.0 V
// cut-off is under load), 100 % is the 4.2 V per cell charge voltage:
//   SoC   0     5     10    20    30    40    50    60    70    80    90    100 %
//   V   7.00  7.12  7.20  7.30  7.38  7.46  7.56  7.68  7.82  7.96  8.14  8.40
#pragma once
#include <optional>
#include <vector>

namespace swarmsat::sim::power {

struct OcvPoint {
  double soc = 0;  // 0..1
  double v = 0;    // pack open-circuit volts
};

std::vector<OcvPoint> default_ocv_table_2s_nmc();

struct BatterySpec {
  double capacity_mah = 2600.0;           // e.g. one string of 2600 mAh 18650 cells
  double internal_resistance_ohm = 0.15;  // pack: 2 × ~75 mΩ
  std::vector<OcvPoint> ocv_table = default_ocv_table_2s_nmc();  // SoC ascending, 0 .. 1
  double brownout_v = 6.0;
  double recover_v = 7.2;
  double collapse_v = 5.0;
  std::optional<double> initial_soc;  // unset: 0.8 (or the Simulator's choice)
};

inline constexpr double kDefaultInitialSoc = 0.8;

// Throws std::invalid_argument when the table is not usable (fewer than two
// points, SoC not strictly ascending from 0 to 1, voltage decreasing).
void validate_ocv_table(const std::vector<OcvPoint>& table);

class Battery {
 public:
  explicit Battery(const BatterySpec& spec);

  double capacity_c() const { return capacity_c_; }
  double charge_c() const { return q_; }
  double soc() const { return q_ / capacity_c_; }
  void set_soc(double soc);

  bool full() const { return q_ >= capacity_c_; }
  bool empty() const { return q_ <= 0; }

  // OCV at a state of charge (clamped to 0..1), and at the present one.
  double ocv_at(double soc) const;
  double ocv() const { return ocv_at(soc()); }
  // The state of charge whose OCV is `v` (the table inverted; clamped).
  double soc_for_ocv(double v) const;
  // The pack's charge voltage: OCV at 100 %.
  double charge_voltage() const { return spec_.ocv_table.back().v; }
  double resistance() const { return spec_.internal_resistance_ohm; }

  // V = OCV − I·R, or collapse_v when empty and asked to discharge.
  double terminal_v(double current_a) const;
  // True when empty and a discharge current is asked for.
  bool exhausted(double current_a) const { return empty() && current_a > 0; }

  // Coulomb counting: moves −current·dt, clamped to [0, Q]. Returns the
  // current that actually flowed on average over dt (0 when clamped all
  // the way).
  double integrate(double current_a, double dt_s);

  // The latched brown-out flag, updated from a terminal voltage.
  void update_brownout(double terminal_v);
  bool brown_out() const { return brown_out_; }

  const BatterySpec& spec() const { return spec_; }

 private:
  BatterySpec spec_;
  double capacity_c_;
  double q_;
  bool brown_out_ = false;
};

}  // namespace swarmsat::sim::power
