// The TID dosimeter's physics as the flight software assumes it
// (docs/dosimeter.md): a RADFET-style p-MOS read at a constant current gives
// a voltage that grows with the absorbed dose D as
//
//     V = v0 + a * D^b + tc * (T - t_ref)
//
// (ΔVth = a * D^b, the usual power law of p-MOS dosimeters; the linear
// temperature term is compensated with the ADC's die temperature). Defaults:
// a = 5 mV/Gy and b = 1, the linear response PW-Sat2 used for its COTS
// p-MOS RadFETs on orbit (PW-Sat2/RadFETExperimentResults, analyze_data.m:
// dose[mGy] = ΔVth[mV] / 5 * 1000), the closest public reference for the
// V-R3x dosimeter, whose own curve is unknown (hardware-facts §7.2). Pure
// functions, tested with golden values.
#pragma once
#include <cstdint>

namespace swarmsat::tasks {

struct RadfetResponse {
  double v0_v = 1.8;            // reading at zero dose and t_ref (per-unit calibration)
  double a_v = 5.0e-3;          // volts per Gy^b
  double b = 1.0;               // power-law exponent (1: linear)
  double tc_v_per_c = -2.5e-3;  // reading change per °C at the read current
  double t_ref_c = 25.0;
};

// The two sensors' assumed calibration (unit-specific on a real satellite).
inline constexpr RadfetResponse kDefaultRadfet[2] = {
    {1.800, 5.0e-3, 1.0, -2.5e-3, 25.0},
    {1.850, 5.0e-3, 1.0, -2.5e-3, 25.0},
};

// ΔVth for a dose: a * D^b (0 for D <= 0).
double threshold_shift_v(const RadfetResponse& r, double dose_gy);
// The inverse: (shift / a)^(1 / b); 0 for a shift <= 0 (no negative doses).
double dose_from_shift_gy(const RadfetResponse& r, double shift_v);
// The shift a reading shows once the temperature term is removed:
// V - v0 - tc * (T - t_ref).
double compensated_shift_v(const RadfetResponse& r, double volts, double temperature_c);
// Reading and temperature to dose.
double dose_gy(const RadfetResponse& r, double volts, double temperature_c);

}  // namespace swarmsat::tasks
