// Every parameter of a satellite's power model, with its defaults, and the
// parser of a scenario's `nodes[].power` object (docs/power-model.md lists
// the fields, their defaults and sources).
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "port_host/sim/power/attitude.hpp"
#include "port_host/sim/power/battery.hpp"
#include "port_host/sim/power/loads.hpp"
#include "port_host/sim/power/solar_array.hpp"

namespace swarmsat::sim::power {

// PyCubed's solar charger, an LTC4121 (named in PyCubed's pycubed.py,
// `charge_current()`): a buck CC/CV charger with input-voltage MPPT. Its
// PROG pin sits at V_PROG = I_chg · R_PROG / h_PROG, and servos to ~1.22 V
// in constant-current mode, so the charge current is limited to
// 1.22 V · h_PROG / R_PROG [ds?]. hardware-facts §7.1 gives
// I[mA] = V·988/6040·1000 (h_PROG 988, R_PROG 6040 Ω: ≈ 200 mA limit); the
// v05 example code divides by 3010 Ω instead (≈ 400 mA, the part's maximum).
struct ChargerSpec {
  double rprog_ohm = 6040.0;
  double hprog = 988.0;
  double prog_servo_v = 1.22;  // [ds?]
  double limit_ma() const { return prog_servo_v * hprog / rprog_ohm * 1000.0; }
};

// The ADC pins the firmware reads (hardware-facts §7.1): the battery through
// 316 kΩ / 110 kΩ on PA06 and the charger's PROG pin on PA07, against a
// 3.3 V reference (readings clip there).
struct AdcSpec {
  double battery_divider_top_ohm = 316e3;
  double battery_divider_bottom_ohm = 110e3;
  double reference_mv = 3300.0;
};

struct PowerSpec {
  BatterySpec battery;
  SolarArraySpec solar;
  ChargerSpec charger;
  AttitudeSpec attitude;
  LoadSpec loads;
  AdcSpec adc;
  double max_substep_s = 1.0;  // sub-steps of advance() for the attitude/Sun geometry
};

// Reads a `nodes[].power` object (strict: an unknown field, a wrong type or
// a value out of range throws std::runtime_error "<origin>: <where>.<field>
// ..."). `where` names the object in messages, e.g. "nodes[0].power".
// Fields (all optional):
//   battery:  capacity_mah, internal_resistance_ohm, initial_soc, brownout_v,
//             recover_v, collapse_v, ocv_table ([[soc, volts], ...])
//   solar:    cell_area_cm2, efficiency (a number for every face or an array
//             of six: +X −X +Y −Y +Z −Z), solar_constant_w_m2,
//             scale_with_sun_distance, mppt_efficiency, derate
//   charger:  rprog_ohm, hprog, prog_servo_v
//   attitude: mode ("tumble" | "sun_pointing"), rate_deg_s,
//             axis_body ([x, y, z]), initial_quaternion ([w, x, y, z])
//   loads:    rail_v, dcdc_efficiency, baseline_ma, mcu_active_ma,
//             mcu_idle_ma, mcu_standby_ma, sx1276_standby_ma, sx1276_rx_ma,
//             uhf_pa_efficiency, sx1280_rx_ma, gps_acquisition_ma,
//             gps_tracking_ma, imu_normal_ma
//   adc:      battery_divider_top_ohm, battery_divider_bottom_ohm, reference_mv
//   max_substep_s
PowerSpec parse_power_spec(const nlohmann::json& j, const std::string& origin,
                           const std::string& where = "power");

}  // namespace swarmsat::sim::power
