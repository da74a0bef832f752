// One satellite's electrical power system for the simulator (issue 5,
// item 1; docs/power-model.md): a tumbling 1U cube with body-mounted cells,
// the Earth's shadow, an LTC4121-style MPPT charger, a 2S Li-ion pack and
// the loads the Simulator switches as the firmware drives its devices.
//
// Time: seconds since the scenario's t = 0 (the model starts there).
// `advance(t, ...)` integrates from the previous call's time to t with the
// loads that were set since then (piecewise constant), in equal sub-steps of
// at most `PowerSpec::max_substep_s` (1 s): at each sub-step's midpoint the
// attitude, the Sun and the shadow are evaluated, the charger's and the
// loads' currents solved against the battery's terminal voltage, and the
// charge counted. So: advance to the moment a load changes, then change it.
//
// Electrical balance per sub-step (battery node; I > 0 discharges):
//   P_load = LoadSet::battery_power_w()              (rail power / η_dcdc)
//   P_sol  = SolarArray::output_power_w()            (cells · η_mppt · derate)
//   I_chg  = min(P_sol / V, I_limit)                 (I_limit from R_PROG)
//   I      = P_load / V − I_chg,   V = OCV(SoC) − I·R  (solved by iteration)
// then the clamps: the reading never exceeds the charge voltage (8.4 V; the
// CV taper is not modelled), full (no charging: the charger delivers exactly
// the load, the rest is shed) and empty (the loads are not served, V
// collapses).
//
// Readings (battery_v, solar_current_ma, the ADC values) are computed on
// demand from the present state of charge, the loads now in force and the
// solar power at the last evaluated instant, so a load switched on shows its
// I·R drop at once. The brown-out latch is updated in advance().
#pragma once
#include <cstdint>
#include <functional>
#include <optional>

#include "port_host/sim/orbit/frames.hpp"
#include "port_host/sim/power/attitude.hpp"
#include "port_host/sim/power/battery.hpp"
#include "port_host/sim/power/loads.hpp"
#include "port_host/sim/power/power_spec.hpp"
#include "port_host/sim/power/solar_array.hpp"

namespace swarmsat::sim::power {

// Running sums since t = 0 (energies in joules at the battery node unless
// named otherwise).
struct PowerTotals {
  double time_s = 0;
  double sunlit_s = 0;          // ∫ (1 − eclipse) dt
  double cell_energy_j = 0;     // what the cells produced (before MPPT)
  double available_energy_j = 0;  // after MPPT and derate: what the charger could deliver
  double charger_energy_j = 0;  // what it did deliver (V · I_chg)
  double shed_energy_j = 0;     // available − delivered (full, charger limit, exhausted)
  double load_energy_j = 0;     // taken by the loads (served)
  double unserved_energy_j = 0; // asked for while the pack was exhausted
  double brownout_s = 0;        // time with the brown-out latch set
};

// The battery node at one instant.
struct Electrical {
  double v = 0;            // terminal voltage
  double i_batt_a = 0;     // into the loads from the pack (+) or into the pack (−)
  double i_charger_a = 0;  // delivered by the charger (what PROG measures)
  double i_load_a = 0;     // asked for by the loads at V
  double p_available_w = 0;
  double shed_w = 0;
  bool exhausted = false;  // empty and asked to discharge: loads not served
};

class PowerModel {
 public:
  PowerModel(const PowerSpec& spec, uint64_t seed);

  // Integrates to t_s with the satellite at `sat_eci` (metres) at t_s and
  // `jd` the Julian date of t_s. Positions between the previous call's and
  // this one are interpolated on the great circle between them (radius
  // linear): exact for a circular orbit, good for steps up to minutes of
  // a LEO orbit. The first call holds its position over [0, t_s]: call
  // advance(0, r(0), jd(0)) first. A t_s before the model's time is ignored.
  void advance(double t_s, orbit::Vec3 sat_eci, double jd);
  // The same with the trajectory as a function (e.g. Ephemeris::position_at)
  // and the Julian date of t = 0: any step length.
  void advance(double t_s, const std::function<orbit::Vec3(double t_s)>& sat_eci_at, double epoch_jd);
  // No Sun at all (a bench node): the loads against the battery alone.
  void advance_unlit(double t_s);

  LoadSet& loads() { return loads_; }
  const LoadSet& loads() const { return loads_; }

  double time_s() const { return t_; }
  double battery_v() const { return electrical().v; }
  double soc() const { return battery_.soc(); }
  bool brown_out() const { return battery_.brown_out(); }
  // The charger's output current, mA: what PyCubed's L1PROG shows.
  double solar_current_ma() const { return electrical().i_charger_a * 1000.0; }
  // The LTC4121's CHRG output (active low): charging current flows.
  bool charging() const { return electrical().i_charger_a > 0; }

  // The ADC pins (millivolts at the pin, clipped to the reference):
  // PA06 through the 316k/110k divider, PA07 the PROG pin
  // (V = I_chg · R_PROG / h_PROG, the inverse of I[mA] = V·988/6040·1000).
  uint32_t battery_adc_mv() const;
  uint32_t solar_adc_mv() const;

  // The battery node now (loads in force, Sun at the last instant).
  Electrical electrical() const { return solve(last_p_available_w_); }
  // Geometry at the last evaluated instant.
  double eclipse() const { return last_eclipse_; }
  orbit::Vec3 sun_body() const { return last_sun_body_; }  // unit, or zero (unlit)
  double cell_power_w() const { return last_cell_power_w_; }
  double charge_limit_ma() const { return spec_.charger.limit_ma(); }

  const PowerTotals& totals() const { return totals_; }
  Battery& battery() { return battery_; }  // e.g. set_soc() before t = 0
  const Battery& battery() const { return battery_; }
  const TumblingAttitude& attitude() const { return attitude_; }
  const SolarArray& solar_array() const { return array_; }
  const PowerSpec& spec() const { return spec_; }

 private:
  struct Geometry {
    double eclipse = 1;
    orbit::Vec3 sun_body;  // unit; zero when there is no Sun
    double cell_power_w = 0;
    double available_w = 0;
  };
  Geometry geometry(double t_s, orbit::Vec3 sat_eci, double jd) const;
  Electrical solve(double p_available_w) const;
  void integrate(double t_end, const std::function<Geometry(double t_mid)>& geom);
  void remember(const Geometry& g);

  PowerSpec spec_;
  TumblingAttitude attitude_;
  SolarArray array_;
  Battery battery_;
  LoadSet loads_;
  double t_ = 0;
  std::optional<orbit::Vec3> last_r_;  // the position at t_ (brief-signature advance)
  double last_p_available_w_ = 0;
  double last_eclipse_ = 1;
  orbit::Vec3 last_sun_body_;
  double last_cell_power_w_ = 0;
  PowerTotals totals_;
};

}  // namespace swarmsat::sim::power
