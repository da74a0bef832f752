// The simulator's power model (issue 5, item 1; docs/power-model.md):
// attitude, solar array, battery, loads, the PowerModel that ties them, the
// scenario's `power` object, and an orbit-average energy balance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "port_host/sim/orbit/sun.hpp"
#include "port_host/sim/orbit/two_body_j2.hpp"
#include "port_host/sim/power/attitude.hpp"
#include "port_host/sim/power/battery.hpp"
#include "port_host/sim/power/loads.hpp"
#include "port_host/sim/power/power_model.hpp"
#include "port_host/sim/power/power_spec.hpp"
#include "port_host/sim/power/solar_array.hpp"

namespace {

namespace orb = swarmsat::sim::orbit;
namespace pw = swarmsat::sim::power;
using orb::kDegToRad;
using orb::Vec3;

constexpr double kA = orb::kWgs84A + 525e3;
constexpr double kEpochJd = 2461406.5;  // 2027-01-01 00:00 UTC
constexpr double kFacePowerW = 1361.0 * 53.2e-4 * 0.28;  // one default face at normal incidence: 2.027 W

// --- attitude ---------------------------------------------------------------

TEST(PowerAttitude, QuaternionRotation) {
  const pw::Quat q = pw::quat_from_axis_angle({0, 0, 1}, orb::kPi / 2);
  const Vec3 v = pw::rotate(q, {1, 0, 0});
  EXPECT_NEAR(v.x, 0, 1e-15);
  EXPECT_NEAR(v.y, 1, 1e-15);
  EXPECT_NEAR(v.z, 0, 1e-15);
  const Vec3 back = pw::rotate(pw::conjugate(q), v);
  EXPECT_NEAR(back.x, 1, 1e-15);
  // Composition: a ⊗ b rotates by b first.
  const pw::Quat qx = pw::quat_from_axis_angle({1, 0, 0}, orb::kPi / 2);
  const Vec3 w = pw::rotate(q * qx, {0, 1, 0});  // qx: y -> z; q: z -> z
  EXPECT_NEAR(w.z, 1, 1e-15);
}

TEST(PowerAttitude, SpinsAboutAFixedAxisAtTheConfiguredRate) {
  pw::AttitudeSpec spec;
  spec.rate_deg_s = 30.0;
  const pw::TumblingAttitude a(spec, 7);
  EXPECT_NEAR(a.rate_rad_s(), 30.0 * kDegToRad, 1e-15);
  // The spin axis is fixed in ECI.
  const Vec3 axis_eci0 = pw::rotate(a.body_to_eci(0), a.axis_body());
  for (double t : {0.3, 5.0, 1234.5, 86400.0}) {
    const Vec3 axis_eci = pw::rotate(a.body_to_eci(t), a.axis_body());
    EXPECT_NEAR(orb::norm(axis_eci - axis_eci0), 0.0, 1e-12) << t;
  }
  // A body vector perpendicular to the axis turns by rate·t: 90° after 3 s,
  // and the attitude repeats after the 12 s period.
  const Vec3 perp = orb::cross(a.axis_body(), Vec3{1, 0, 0});
  const Vec3 p0 = pw::rotate(a.body_to_eci(0), perp);
  const Vec3 p3 = pw::rotate(a.body_to_eci(3.0), perp);
  EXPECT_NEAR(orb::dot(p0, p3) / orb::dot(p0, p0), 0.0, 1e-12);
  const Vec3 p12 = pw::rotate(a.body_to_eci(12.0), perp);
  EXPECT_NEAR(orb::norm(p12 - p0), 0.0, 1e-12);
}

TEST(PowerAttitude, SeededAndOverridable) {
  pw::AttitudeSpec spec;
  const pw::TumblingAttitude a(spec, 1), b(spec, 1), c(spec, 2);
  EXPECT_EQ(a.initial().w, b.initial().w);
  EXPECT_EQ(a.axis_body().x, b.axis_body().x);
  EXPECT_NE(a.initial().w, c.initial().w);
  spec.initial = pw::Quat{1, 0, 0, 0};
  spec.axis_body = Vec3{0, 0, 2};
  const pw::TumblingAttitude d(spec, 1);
  EXPECT_EQ(d.initial().w, 1.0);
  EXPECT_NEAR(d.axis_body().z, 1.0, 1e-15);
  // Inertially fixed at rate 0.
  spec.rate_deg_s = 0;
  const pw::TumblingAttitude e(spec, 1);
  EXPECT_NEAR(e.eci_to_body(1e5, {1, 0, 0}).x, 1.0, 1e-15);
}

// --- solar array ------------------------------------------------------------

TEST(PowerSolarArray, CosineLawPerFace) {
  const pw::SolarArray arr(pw::SolarArraySpec{});
  const double au = orb::kAstronomicalUnit;
  EXPECT_NEAR(arr.cell_power_w({1, 0, 0}, 0.0, au), kFacePowerW, 1e-9);
  EXPECT_NEAR(arr.face_power_w(0, {1, 0, 0}, au), kFacePowerW, 1e-9);
  EXPECT_EQ(arr.face_power_w(1, {1, 0, 0}, au), 0.0);  // -X is dark
  // 60° off the normal: half.
  EXPECT_NEAR(arr.cell_power_w({0.5, std::sqrt(0.75), 0}, 0.0, au) - arr.face_power_w(2, {0.5, std::sqrt(0.75), 0}, au),
              0.5 * kFacePowerW, 1e-9);
  // Along a body diagonal three faces see cos = 1/√3 each: √3 faces' worth.
  EXPECT_NEAR(arr.cell_power_w({1, 1, 1}, 0.0, au), std::sqrt(3.0) * kFacePowerW, 1e-9);
  // Shadow, MPPT, derate and the Sun's distance.
  EXPECT_NEAR(arr.cell_power_w({1, 0, 0}, 0.25, au), 0.75 * kFacePowerW, 1e-9);
  EXPECT_EQ(arr.cell_power_w({1, 0, 0}, 1.0, au), 0.0);
  EXPECT_NEAR(arr.output_power_w({1, 0, 0}, 0.0, au), 0.9 * kFacePowerW, 1e-9);
  EXPECT_NEAR(arr.cell_power_w({1, 0, 0}, 0.0, 0.98 * au), kFacePowerW / (0.98 * 0.98), 1e-9);
  pw::SolarArraySpec s;
  s.derate = 0.1;
  s.faces[0].area_cm2 = 26.6;
  const pw::SolarArray half(s);
  EXPECT_NEAR(half.output_power_w({1, 0, 0}, 0.0, au), 0.5 * kFacePowerW * 0.9 * 0.1, 1e-9);
}

// With the same cells on all six faces, Σ max(0, n_i·s) = |s_x| + |s_y| + |s_z|,
// which lies between 1 (a face on the Sun) and √3 (a corner on the Sun) for
// every attitude, and averages 3/2 over random directions. A tumbling cube
// therefore collects 1-1.73× what a cube holding one face on the Sun does.
TEST(PowerSolarArray, TumblingAveragesTheCosineOverFaces) {
  const pw::SolarArray arr(pw::SolarArraySpec{});
  const Vec3 sun_eci{0.3, -0.8, 0.52};
  const Vec3 s = (1.0 / orb::norm(sun_eci)) * sun_eci;
  double sum_of_means = 0;
  const int seeds = 400;
  for (int seed = 1; seed <= seeds; ++seed) {
    pw::AttitudeSpec spec;
    spec.rate_deg_s = 30.0;
    const pw::TumblingAttitude a(spec, static_cast<uint64_t>(seed));
    double mean = 0;
    const int n = 240;  // one 12 s spin
    for (int k = 0; k < n; ++k) {
      const double p = arr.cell_power_w(a.eci_to_body(12.0 * (k + 0.5) / n, s), 0.0, orb::kAstronomicalUnit);
      EXPECT_GE(p, kFacePowerW * (1 - 1e-12));
      EXPECT_LE(p, std::sqrt(3.0) * kFacePowerW * (1 + 1e-12));
      mean += p / n;
    }
    sum_of_means += mean;
  }
  EXPECT_NEAR(sum_of_means / seeds / kFacePowerW, 1.5, 0.03);
}

// --- battery ----------------------------------------------------------------

TEST(PowerBattery, OcvTableAndInverse) {
  pw::BatterySpec spec;
  pw::Battery b(spec);
  EXPECT_DOUBLE_EQ(b.soc(), pw::kDefaultInitialSoc);
  EXPECT_DOUBLE_EQ(b.ocv_at(0.0), 7.00);
  EXPECT_DOUBLE_EQ(b.ocv_at(1.0), 8.40);
  EXPECT_DOUBLE_EQ(b.ocv_at(0.5), 7.56);
  EXPECT_NEAR(b.ocv_at(0.55), 7.62, 1e-12);  // halfway between 7.56 and 7.68
  EXPECT_DOUBLE_EQ(b.ocv_at(-1), 7.00);
  EXPECT_DOUBLE_EQ(b.ocv_at(2), 8.40);
  for (double soc = 0; soc <= 1.0; soc += 0.037) EXPECT_NEAR(b.soc_for_ocv(b.ocv_at(soc)), soc, 1e-12);
  EXPECT_NEAR(b.soc_for_ocv(7.6), 0.5 + 0.1 * 0.04 / 0.12, 1e-12);
  EXPECT_DOUBLE_EQ(b.charge_voltage(), 8.4);
  EXPECT_THROW(pw::validate_ocv_table({{0, 7}, {0.5, 6.9}, {1, 8.4}}), std::invalid_argument);
  EXPECT_THROW(pw::validate_ocv_table({{0.1, 7}, {1, 8.4}}), std::invalid_argument);
}

TEST(PowerBattery, IrDropAndCoulombCounting) {
  pw::BatterySpec spec;
  spec.initial_soc = 0.5;
  pw::Battery b(spec);
  EXPECT_NEAR(b.terminal_v(1.0), 7.56 - 0.15, 1e-12);
  EXPECT_NEAR(b.terminal_v(-0.2), 7.56 + 0.03, 1e-12);
  EXPECT_NEAR(b.capacity_c(), 2600 * 3.6, 1e-9);
  // 0.5 A for an hour out of 2600 mAh: 500/2600 of the capacity.
  for (int i = 0; i < 3600; ++i) EXPECT_NEAR(b.integrate(0.5, 1.0), 0.5, 1e-12);
  EXPECT_NEAR(b.soc(), 0.5 - 500.0 / 2600.0, 1e-12);
  // And back with a charge current.
  EXPECT_NEAR(b.integrate(-0.25, 7200.0), -0.25, 1e-12);
  EXPECT_NEAR(b.soc(), 0.5, 1e-12);
}

TEST(PowerBattery, ClampsAtFullAndEmptyAndLatchesBrownOut) {
  pw::BatterySpec spec;
  spec.initial_soc = 0.99;
  pw::Battery b(spec);
  // 26 mAh to full; a 1 A charge for 600 s offers 167 mAh.
  const double moved = b.integrate(-1.0, 600.0);
  EXPECT_TRUE(b.full());
  EXPECT_DOUBLE_EQ(b.soc(), 1.0);
  EXPECT_NEAR(moved * 600.0, -0.01 * b.capacity_c(), 1e-9);

  b.set_soc(0.001);
  b.integrate(1.0, 3600.0);
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.soc(), 0.0);
  EXPECT_TRUE(b.exhausted(0.1));
  EXPECT_FALSE(b.exhausted(-0.1));  // charging an empty pack is fine
  EXPECT_DOUBLE_EQ(b.terminal_v(0.1), spec.collapse_v);
  EXPECT_DOUBLE_EQ(b.terminal_v(-0.1), 7.0 + 0.015);
  EXPECT_EQ(b.integrate(1.0, 10.0), 0.0);

  // Brown-out: set below 6.0 V, cleared only at 7.2 V.
  EXPECT_FALSE(b.brown_out());
  b.update_brownout(5.9);
  EXPECT_TRUE(b.brown_out());
  b.update_brownout(7.1);
  EXPECT_TRUE(b.brown_out());
  b.update_brownout(7.2);
  EXPECT_FALSE(b.brown_out());
}

// --- loads ------------------------------------------------------------------

TEST(PowerLoads, StatesToCurrentsAndBatteryPower) {
  pw::LoadSet l;
  // Power-on defaults: MCU 12 + SX1276 standby 1.6 + IMU power-down 0.006 + baseline 2.
  EXPECT_NEAR(l.rail_current_ma(), 12 + 1.6 + 0.006 + 2, 1e-9);
  l.set_sx1276(pw::RadioState::rx);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kSx1276), 11.5, 1e-12);
  l.set_sx1276(pw::RadioState::tx, 20);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kSx1276), 120, 1e-12);
  l.set_sx1276(pw::RadioState::tx, 18.5);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kSx1276), 105, 1e-12);
  l.set_sx1276(pw::RadioState::tx, 2);  // below the table: clamped
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kSx1276), 20, 1e-12);
  EXPECT_EQ(l.device_ma(pw::LoadSet::kUhfPa), 0.0);
  l.set_sx1276(pw::RadioState::sleep);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kSx1276), 0.0002, 1e-12);
  l.set_sx1280(pw::RadioState::tx, 12.5);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kSx1280), 24, 1e-12);
  l.set_gps(pw::GpsState::acquisition);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kGps), 30, 1e-12);
  l.set_gps(pw::GpsState::tracking);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kGps), 25, 1e-12);
  l.set_imu(pw::ImuState::normal);
  l.set_mcu(pw::McuState::standby);
  l.set_extra_ma(3);
  EXPECT_NEAR(l.rail_current_ma(), 0.015 + 0.0002 + 24 + 25 + 5 + 2 + 3, 1e-9);

  // Rail to battery: 100 mA at 3.3 V through 85 % = 0.388 W = 51.1 mA at 7.6 V.
  pw::LoadSpec spec;
  spec.baseline_ma = 100;
  pw::LoadSet b(spec);
  b.power_off();
  EXPECT_EQ(b.rail_current_ma(), 0.0);
  b.power_on_defaults();
  b.set_mcu(pw::McuState::off);
  b.set_sx1276(pw::RadioState::off);
  b.set_imu(pw::ImuState::off);
  EXPECT_NEAR(b.rail_power_w(), 0.33, 1e-12);
  EXPECT_NEAR(b.battery_power_w(), 0.33 / 0.85, 1e-12);
  EXPECT_NEAR(b.battery_current_a(7.6) * 1000, 330.0 / 0.85 / 7.6, 1e-9);
}

TEST(PowerLoads, ExternalPaDrawsItsOutputOverItsEfficiency) {
  pw::LoadSpec spec;
  spec.uhf_external_pa_db = 10;  // V-R3x: ~1 W from +20 dBm
  pw::LoadSet l(spec);
  l.set_sx1276(pw::RadioState::tx, 20);
  EXPECT_NEAR(l.device_ma(pw::LoadSet::kUhfPa), 1000.0 / (0.45 * 3.3), 1e-9);  // 673 mA
  l.set_sx1276(pw::RadioState::rx);
  EXPECT_EQ(l.device_ma(pw::LoadSet::kUhfPa), 0.0);
}

// --- the model ----------------------------------------------------------------

pw::PowerSpec quiet_spec() {
  pw::PowerSpec s;
  s.battery.initial_soc = 0.5;
  return s;
}

TEST(PowerModel, CoulombCountingOverAKnownLoadInTheDark) {
  pw::PowerSpec spec = quiet_spec();
  spec.loads.baseline_ma = 200;  // + MCU 12, SX1276 standby 1.6, IMU 0.006
  pw::PowerModel m(spec, 1);
  const double p_bat = m.loads().battery_power_w();
  EXPECT_NEAR(p_bat, 3.3 * 0.213606 / 0.85, 1e-9);
  const double v0 = m.battery_v();
  EXPECT_NEAR(v0, 7.56 - p_bat / v0 * 0.15, 1e-6);  // the I·R drop at once
  EXPECT_EQ(m.solar_current_ma(), 0.0);

  // An hour: the charge drawn is ∫ P/V dt, about 0.83 W / 7.5 V = 110 mAh.
  double expect_c = 0;
  for (int k = 1; k <= 360; ++k) {
    expect_c += p_bat / m.battery_v() * 10.0;
    m.advance_unlit(10.0 * k);
  }
  EXPECT_NEAR((0.5 - m.soc()) * m.battery().capacity_c(), expect_c, expect_c * 2e-3);
  EXPECT_NEAR(m.totals().load_energy_j, p_bat * 3600, 1e-6);
  EXPECT_NEAR(m.time_s(), 3600.0, 1e-9);
  EXPECT_FALSE(m.brown_out());
}

// The node's ADC pins: the battery through 316k/110k, the PROG pin at
// I·6040/988.
TEST(PowerModel, AdcReadings) {
  pw::PowerModel m(quiet_spec(), 1);
  const double v = m.battery_v();
  EXPECT_EQ(m.battery_adc_mv(), static_cast<uint32_t>(v * 1000 * 110 / 426 + 0.5));
  EXPECT_EQ(m.solar_adc_mv(), 0u);
}

// A dawn-dusk orbit (normal on the Sun, no eclipse) holding +X on the Sun:
// 2.03 W of cells, 1.82 W after the MPPT: more than the charger's 200 mA
// limit at ~7.6 V, so the charge current sits at the limit.
TEST(PowerModel, ChargerLimitAndFullClamp) {
  const Vec3 s = orb::sun_direction_eci(kEpochJd);
  orb::ClassicalElements el{kA, 0.0, std::acos(s.z), std::atan2(s.x, -s.y), 0.0, 0.0};
  orb::TwoBodyJ2Propagator prop(el, {5.0, false});
  auto r_at = [&](double t) { return prop.position_at(t); };

  pw::PowerSpec spec = quiet_spec();
  spec.attitude.mode = pw::AttitudeSpec::Mode::sun_pointing;
  spec.battery.initial_soc = 0.98;
  pw::PowerModel m(spec, 3);
  m.advance(0.0, r_at, kEpochJd);
  EXPECT_EQ(m.eclipse(), 0.0);
  EXPECT_NEAR(m.cell_power_w(), kFacePowerW, kFacePowerW * 0.04);  // ±3.4 % with the Sun's distance
  const double limit_ma = 1.22 * 988 / 6040 * 1000;  // 199.6 mA
  EXPECT_NEAR(m.charge_limit_ma(), limit_ma, 1e-9);
  EXPECT_NEAR(m.solar_current_ma(), limit_ma, 1e-9);
  EXPECT_TRUE(m.charging());
  EXPECT_EQ(m.solar_adc_mv(), static_cast<uint32_t>(limit_ma * 6040 / 988 + 0.5));  // 1220 mV
  const pw::Electrical e = m.electrical();
  EXPECT_NEAR(e.v, m.battery().ocv() - e.i_batt_a * 0.15, 1e-9);
  EXPECT_LT(e.i_batt_a, 0);  // charging
  EXPECT_GT(e.shed_w, 0.15);  // the limit sheds ~0.2 W

  // 2 % of 2600 mAh at ~170 mA net: ~18 min to full; then it stays there.
  m.advance(3600.0, r_at, kEpochJd);
  EXPECT_DOUBLE_EQ(m.soc(), 1.0);
  EXPECT_DOUBLE_EQ(m.battery_v(), 8.4);
  // Full: the charger carries the load exactly; the rest is shed.
  EXPECT_NEAR(m.electrical().i_charger_a, m.loads().battery_current_a(8.4), 1e-12);
  EXPECT_NEAR(m.solar_current_ma(), m.loads().battery_power_w() / 8.4 * 1000, 1e-9);
  EXPECT_GT(m.totals().shed_energy_j, 0.5 * 1.5 * 3600 * 0.5);
}

// Emptying the pack: the voltage collapses, brown-out latches; with the
// satellite off and the Sun back, it charges and clears at 7.2 V.
TEST(PowerModel, EmptyCollapsesAndBrownsOutThenRecovers) {
  pw::PowerSpec spec = quiet_spec();
  spec.battery.initial_soc = 0.002;   // 5.2 mAh
  spec.loads.baseline_ma = 500;       // ~0.23 A at the battery
  spec.attitude.mode = pw::AttitudeSpec::Mode::sun_pointing;
  pw::PowerModel m(spec, 1);
  m.advance_unlit(30.0);  // 18.7 C at ~0.285 A lasts ~66 s
  EXPECT_FALSE(m.brown_out());
  m.advance_unlit(600.0);
  EXPECT_EQ(m.soc(), 0.0);
  EXPECT_TRUE(m.brown_out());
  EXPECT_DOUBLE_EQ(m.battery_v(), 5.0);
  EXPECT_TRUE(m.electrical().exhausted);
  EXPECT_GT(m.totals().unserved_energy_j, 0.0);
  EXPECT_LT(m.battery_adc_mv(), 1300u);

  // The Simulator powers the node off; in sunlight the pack recovers: 10 %
  // (260 mAh) at ~200 mA takes ~80 min.
  m.loads().power_off();
  const Vec3 s = orb::sun_direction_eci(kEpochJd);
  orb::ClassicalElements el{kA, 0.0, std::acos(s.z), std::atan2(s.x, -s.y), 0.0, 0.0};
  orb::TwoBodyJ2Propagator prop(el, {5.0, false});
  auto r_at = [&](double t) { return prop.position_at(t); };
  m.advance(1800.0, r_at, kEpochJd);
  EXPECT_TRUE(m.brown_out());
  EXPECT_GT(m.soc(), 0.02);  // 1140 s at 200 mA: 2.4 %
  m.advance(7200.0, r_at, kEpochJd);
  EXPECT_FALSE(m.brown_out());
  EXPECT_GT(m.battery_v(), 7.2);
}

// The brief-signature advance (a position per call, great-circle
// interpolation between calls) against the trajectory function.
TEST(PowerModel, PositionInterpolationMatchesTheTrajectory) {
  const orb::SunEphemeris sun = orb::sun_ephemeris(kEpochJd);
  orb::ClassicalElements el{kA, 0.0, 97.5 * kDegToRad, sun.right_ascension_rad, 0.0, 0.0};
  orb::TwoBodyJ2Propagator prop_a(el, {5.0, false}), prop_b(el, {5.0, false});
  pw::PowerSpec spec = quiet_spec();
  pw::PowerModel a(spec, 5), b(spec, 5);
  const double period = orb::orbital_period_s(kA);
  for (double t = 0; t <= period; t += 10.0) {
    a.advance(t, prop_a.position_at(t), orb::julian_date_after(kEpochJd, t));
    b.advance(t, [&](double tt) { return prop_b.position_at(tt); }, kEpochJd);
  }
  EXPECT_NEAR(a.totals().cell_energy_j, b.totals().cell_energy_j, 1e-4 * b.totals().cell_energy_j);
  EXPECT_NEAR(a.totals().sunlit_s, b.totals().sunlit_s, 0.5);
  EXPECT_NEAR(a.soc(), b.soc(), 1e-6);
}

// --- orbit-average energy balance ----------------------------------------------
//
// A 1U on a 525 km noon-midnight SSO (β ≈ 3°, 35.6 min of eclipse per
// 95.1 min), 2027-01-01, ten orbits, with the "typical loads" of
// docs/power-model.md: MCU always active (12 mA), IMU on (5 mA), baseline
// 2 mA, UHF radio on V-R3x's beacon cycle every 30 s: one 45-byte beacon at
// SF7/500 kHz/CR4/8 (34 ms) at +20 dBm through a +10 dB PA, then a 10 s
// command window in RX, standby otherwise. ≈ 24.8 mA at 3.3 V on average,
// ≈ 96 mW from the battery.

struct Balance {
  double load_w, charger_w, cell_w, available_w, shed_w, sunlit_fraction, soc_end;
};

// Starts at 20 % so that three orbits never fill the pack (a full pack
// sheds whatever the loads do not take, which would hide the difference).
Balance fly(const pw::PowerSpec& spec_in, uint64_t seed, int orbits) {
  pw::PowerSpec spec = spec_in;
  spec.battery.initial_soc = 0.2;
  spec.loads.uhf_external_pa_db = 10;
  const orb::SunEphemeris sun = orb::sun_ephemeris(kEpochJd);
  orb::ClassicalElements el{kA, 0.0, 97.5 * kDegToRad, sun.right_ascension_rad, 0.0, 0.0};
  orb::TwoBodyJ2Propagator prop(el, {5.0, false});
  auto r_at = [&](double t) { return prop.position_at(t); };
  pw::PowerModel m(spec, seed);
  m.loads().set_imu(pw::ImuState::normal);
  const double end = orbits * orb::orbital_period_s(kA);
  m.advance(0, r_at, kEpochJd);
  for (double t0 = 0; t0 < end; t0 += 30.0) {
    m.loads().set_sx1276(pw::RadioState::tx, 20);
    m.advance(std::min(end, t0 + 0.034), r_at, kEpochJd);
    m.loads().set_sx1276(pw::RadioState::rx);
    m.advance(std::min(end, t0 + 10.0), r_at, kEpochJd);
    m.loads().set_sx1276(pw::RadioState::standby);
    m.advance(std::min(end, t0 + 30.0), r_at, kEpochJd);
  }
  const pw::PowerTotals& t = m.totals();
  return {t.load_energy_j / t.time_s,      t.charger_energy_j / t.time_s, t.cell_energy_j / t.time_s,
          t.available_energy_j / t.time_s, t.shed_energy_j / t.time_s,    t.sunlit_s / t.time_s,
          m.soc()};
}

void print(const char* name, const Balance& b) {
  std::printf("%-34s cells %.3f W  avail %.3f W  charger %.3f W  shed %.3f W  loads %.3f W  "
              "net %+.3f W  sunlit %.3f  SoC 0.2 -> %.3f\n",
              name, b.cell_w, b.available_w, b.charger_w, b.shed_w, b.load_w, b.charger_w - b.load_w,
              b.sunlit_fraction, b.soc_end);
}

TEST(PowerEnergyBalance, OrbitAverageFor1UWithTypicalLoads) {
  pw::PowerSpec pointing;
  pointing.attitude.mode = pw::AttitudeSpec::Mode::sun_pointing;
  const Balance p = fly(pointing, 1, 3);
  print("sun-pointing (+X on the Sun)", p);

  pw::PowerSpec tumble;  // 30 deg/s about a seeded random axis
  const Balance t = fly(tumble, 1, 3);
  print("tumbling 30 deg/s (seed 1)", t);

  pw::PowerSpec derated;
  derated.solar.derate = 0.1;  // V-R3x's reported ~tenfold cut, as a stand-in
  const Balance d = fly(derated, 1, 3);
  print("tumbling 30 deg/s, derate 0.1", d);

  pw::PowerSpec heavy = derated;  // + GPS tracking and the radio listening all the time
  heavy.loads.baseline_ma = 2 + 25 + (11.5 - 1.6) * 20.0 / 30.0;  // GPS, and RX instead of standby
  const Balance h = fly(heavy, 1, 3);
  print("derate 0.1, + GPS + RX always", h);

  // With the v05 code's R_PROG = 3010 Ω (a 400 mA limit) the charger no
  // longer binds and the tumble's extra collection shows.
  pointing.charger.rprog_ohm = 3010;
  tumble.charger.rprog_ohm = 3010;
  const Balance p4 = fly(pointing, 1, 3);
  print("sun-pointing, 400 mA charger", p4);
  const Balance t4 = fly(tumble, 1, 3);
  print("tumbling 30 deg/s, 400 mA charger", t4);
  EXPECT_NEAR(p4.shed_w, 0.0, 1e-9);
  EXPECT_LT(t4.shed_w, 0.01);  // only near a corner: 1.73 faces × 2.09 W × 0.9 > 400 mA
  EXPECT_NEAR(t4.charger_w / p4.charger_w, t.cell_w / p.cell_w, 0.01);

  // The loads: ~96 mW from the battery whatever the attitude.
  EXPECT_NEAR(p.load_w, 0.096, 0.004);
  EXPECT_NEAR(t.load_w, p.load_w, 1e-3);
  EXPECT_NEAR(p.sunlit_fraction, 1.0 - 35.5 / 95.1, 0.005);
  // Sun-pointing: 2.03 W × 62.6 % sunlit = 1.27 W of cells on average.
  EXPECT_NEAR(p.cell_w, kFacePowerW * p.sunlit_fraction, 0.05);
  // Tumbling collects more (1-1.73 faces' worth, 1.5 on average over axes).
  EXPECT_GT(t.cell_w / p.cell_w, 1.0);
  EXPECT_LT(t.cell_w / p.cell_w, std::sqrt(3.0));
  // Both are limited by the charger (≈200 mA), not by the cells: net
  // strongly positive either way, the excess shed once full or at the limit.
  EXPECT_GT(p.charger_w - p.load_w, 0.5);
  EXPECT_GT(t.charger_w - t.load_w, 0.5);
  EXPECT_GT(p.shed_w, 0.1);
  // The tenfold cut leaves ~0.17 W against ~0.10 W: still positive with
  // these loads, but a continuously listening radio and a tracking GPS
  // make it negative.
  EXPECT_GT(d.charger_w - d.load_w, 0.0);
  EXPECT_LT(d.charger_w - d.load_w, 0.15);
  EXPECT_LT(h.charger_w - h.load_w, 0.0);
  EXPECT_LT(h.soc_end, 0.5);
}

// The tumble's orbit average over several seeds (random axes): ~1.5 faces.
TEST(PowerEnergyBalance, TumbleOverSeedsAveragesOneAndAHalfFaces) {
  pw::PowerSpec pointing;
  pointing.attitude.mode = pw::AttitudeSpec::Mode::sun_pointing;
  const double ref = fly(pointing, 1, 1).cell_w;
  double sum = 0;
  const int n = 12;
  for (int seed = 1; seed <= n; ++seed) sum += fly(pw::PowerSpec{}, static_cast<uint64_t>(seed), 1).cell_w / ref;
  std::printf("tumble/pointing cell energy over %d seeds: %.3f\n", n, sum / n);
  EXPECT_NEAR(sum / n, 1.5, 0.1);
}

// --- the scenario's power object ----------------------------------------------

TEST(PowerSpec, DefaultsFromAnEmptyObject) {
  const pw::PowerSpec s = pw::parse_power_spec(nlohmann::json::object(), "x.json");
  EXPECT_EQ(s.battery.capacity_mah, 2600);
  EXPECT_EQ(s.battery.internal_resistance_ohm, 0.15);
  EXPECT_FALSE(s.battery.initial_soc.has_value());
  EXPECT_EQ(s.solar.faces[3].area_cm2, 53.2);
  EXPECT_EQ(s.solar.mppt_efficiency, 0.9);
  EXPECT_EQ(s.charger.rprog_ohm, 6040);
  EXPECT_EQ(s.attitude.rate_deg_s, 30);
  EXPECT_EQ(s.loads.dcdc_efficiency, 0.85);
  EXPECT_EQ(s.max_substep_s, 1.0);
}

TEST(PowerSpec, ReadsEveryGroup) {
  const auto j = nlohmann::json::parse(R"({
    "battery": {"capacity_mah": 3400, "internal_resistance_ohm": 0.1, "initial_soc": 0.6,
                "brownout_v": 6.2, "recover_v": 7.0, "collapse_v": 4.0,
                "ocv_table": [[0, 6.0], [0.5, 7.4], [1, 8.4]]},
    "solar": {"cell_area_cm2": [53.2, 53.2, 26.6, 26.6, 0, 0], "efficiency": 0.3,
              "solar_constant_w_m2": 1367, "scale_with_sun_distance": false,
              "mppt_efficiency": 0.85, "derate": 0.1},
    "charger": {"rprog_ohm": 3010},
    "attitude": {"mode": "tumble", "rate_deg_s": 45, "axis_body": [0, 0, 1],
                 "initial_quaternion": [1, 0, 0, 0]},
    "loads": {"dcdc_efficiency": 0.9, "baseline_ma": 3, "mcu_active_ma": 15, "gps_tracking_ma": 22},
    "adc": {"reference_mv": 3000},
    "max_substep_s": 0.5})");
  const pw::PowerSpec s = pw::parse_power_spec(j, "x.json", "nodes[0].power");
  EXPECT_EQ(s.battery.capacity_mah, 3400);
  EXPECT_EQ(*s.battery.initial_soc, 0.6);
  EXPECT_EQ(s.battery.ocv_table.size(), 3u);
  EXPECT_EQ(s.battery.collapse_v, 4.0);
  EXPECT_EQ(s.solar.faces[1].area_cm2, 53.2);
  EXPECT_EQ(s.solar.faces[2].area_cm2, 26.6);
  EXPECT_EQ(s.solar.faces[5].area_cm2, 0.0);
  EXPECT_EQ(s.solar.faces[4].efficiency, 0.3);
  EXPECT_FALSE(s.solar.scale_with_sun_distance);
  EXPECT_EQ(s.solar.derate, 0.1);
  EXPECT_NEAR(s.charger.limit_ma(), 400.5, 0.1);
  EXPECT_EQ(s.attitude.rate_deg_s, 45);
  EXPECT_EQ(s.attitude.axis_body->z, 1.0);
  EXPECT_EQ(s.attitude.initial->w, 1.0);
  EXPECT_EQ(s.loads.mcu_active_ma, 15);
  EXPECT_EQ(s.loads.gps_tracking_ma, 22);
  EXPECT_EQ(s.adc.reference_mv, 3000);
  EXPECT_EQ(s.max_substep_s, 0.5);
  const auto p = pw::parse_power_spec(nlohmann::json::parse(R"({"attitude": {"mode": "sun_pointing"}})"), "x");
  EXPECT_EQ(p.attitude.mode, pw::AttitudeSpec::Mode::sun_pointing);
}

std::string error_of(const char* text) {
  try {
    pw::parse_power_spec(nlohmann::json::parse(text), "s.json", "nodes[1].power");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PowerSpec, RejectsUnknownFieldsWrongTypesAndRanges) {
  EXPECT_EQ(error_of(R"({"batery": {}})"), "s.json: nodes[1].power: unknown field 'batery'");
  EXPECT_EQ(error_of(R"({"battery": {"capacity": 1}})"), "s.json: nodes[1].power.battery: unknown field 'capacity'");
  EXPECT_EQ(error_of(R"({"solar": {"area": 1}})"), "s.json: nodes[1].power.solar: unknown field 'area'");
  EXPECT_EQ(error_of(R"({"loads": {"radio_ma": 1}})"), "s.json: nodes[1].power.loads: unknown field 'radio_ma'");
  EXPECT_EQ(error_of(R"({"attitude": {"spin": 1}})"), "s.json: nodes[1].power.attitude: unknown field 'spin'");
  EXPECT_EQ(error_of(R"({"battery": {"capacity_mah": "big"}})"),
            "s.json: nodes[1].power.battery.capacity_mah must be a number");
  EXPECT_EQ(error_of(R"({"battery": {"initial_soc": 1.5}})"),
            "s.json: nodes[1].power.battery.initial_soc must be within 0 .. 1");
  EXPECT_EQ(error_of(R"({"solar": {"efficiency": [0.3, 0.3]}})"),
            "s.json: nodes[1].power.solar.efficiency must be a number or an array of six (+X -X +Y -Y +Z -Z)");
  EXPECT_EQ(error_of(R"({"solar": {"efficiency": [0.3, 0.3, 0.3, 0.3, 0.3, 1.3]}})"),
            "s.json: nodes[1].power.solar.efficiency[5] must be within 0 .. 1");
  EXPECT_EQ(error_of(R"({"attitude": {"mode": "spin"}})"),
            "s.json: nodes[1].power.attitude.mode must be \"tumble\" or \"sun_pointing\"");
  EXPECT_EQ(error_of(R"({"attitude": {"initial_quaternion": [2, 0, 0, 0]}})"),
            "s.json: nodes[1].power.attitude.initial_quaternion must be a unit quaternion [w, x, y, z]");
  EXPECT_EQ(error_of(R"({"battery": {"ocv_table": [[0, 7], [1, 6]]}})"),
            "s.json: nodes[1].power.battery.ocv_table: the OCV table's voltage must not fall with SoC");
  EXPECT_EQ(error_of(R"({"battery": {"brownout_v": 7.5}})"),
            "s.json: nodes[1].power.battery.recover_v must be >= brownout_v");
  EXPECT_EQ(error_of(R"([1, 2])"), "s.json: nodes[1].power must be an object");
}

}  // namespace
