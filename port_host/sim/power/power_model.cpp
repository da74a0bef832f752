#include "port_host/sim/power/power_model.hpp"

#include <algorithm>
#include <cmath>

#include "port_host/sim/orbit/sun.hpp"

namespace swarmsat::sim::power {

using orbit::Vec3;

PowerModel::PowerModel(const PowerSpec& spec, uint64_t seed)
    : spec_(spec), attitude_(spec.attitude, seed), array_(spec.solar), battery_(spec.battery), loads_(spec.loads) {
  battery_.update_brownout(battery_v());
}

PowerModel::Geometry PowerModel::geometry(double t_s, Vec3 r, double jd) const {
  Geometry g;
  const orbit::SunEphemeris sun = orbit::sun_ephemeris(jd);
  const Vec3 sun_pos = sun.distance_m * sun.direction;
  g.eclipse = orbit::eclipse_fraction(r, sun_pos);
  const Vec3 rel = sun_pos - r;
  const double dist = orbit::norm(rel);
  const Vec3 s_eci = (1.0 / dist) * rel;
  g.sun_body = spec_.attitude.mode == AttitudeSpec::Mode::sun_pointing ? Vec3{1, 0, 0}
                                                                        : attitude_.eci_to_body(t_s, s_eci);
  g.cell_power_w = array_.cell_power_w(g.sun_body, g.eclipse, dist);
  g.available_w = g.cell_power_w * spec_.solar.mppt_efficiency * spec_.solar.derate;
  return g;
}

Electrical PowerModel::solve(double p_available_w) const {
  Electrical e;
  e.p_available_w = p_available_w;
  const double p_load = loads_.battery_power_w();
  const double ocv = battery_.ocv();
  const double r = battery_.resistance();
  const double v_charge = battery_.charge_voltage();
  const double i_limit = spec_.charger.limit_ma() * 1e-3;

  // V = OCV − (P_load/V − min(P_sol/V, I_limit))·R: a contraction for
  // any realistic power (I·R ≪ V), converged to < 1 µV in a few rounds.
  double v = ocv;
  for (int k = 0; k < 8; ++k) {
    const double i_load = p_load / v;
    const double i_chg = std::min(p_available_w / v, i_limit);
    v = std::max(0.1, ocv - (i_load - i_chg) * r);
  }
  e.v = v;
  e.i_load_a = p_load / v;
  e.i_charger_a = std::min(p_available_w / v, i_limit);
  e.i_batt_a = e.i_load_a - e.i_charger_a;

  // The charger regulates the terminal voltage at the charge voltage; the
  // constant-voltage taper itself is not modelled (the pack charges at the
  // full current up to 100 %), so only the reading is capped.
  e.v = std::min(e.v, v_charge);
  if (battery_.full() && e.i_batt_a < 0) {
    // Full: the charger stops charging; it carries the load, the rest is shed.
    e.i_batt_a = 0;
    e.v = ocv;
    e.i_load_a = p_load / e.v;
    e.i_charger_a = e.i_load_a;
  }
  if (battery_.exhausted(e.i_batt_a)) {
    // Empty and asked to discharge: the pack's voltage collapses and the
    // loads are not served (the satellite browns out); the charger has no
    // battery to regulate against and delivers nothing.
    e.exhausted = true;
    e.v = battery_.terminal_v(e.i_batt_a);
    e.i_batt_a = 0;
    e.i_charger_a = 0;
  }
  e.shed_w = std::max(0.0, p_available_w - e.i_charger_a * e.v);
  return e;
}

void PowerModel::remember(const Geometry& g) {
  last_p_available_w_ = g.available_w;
  last_eclipse_ = g.eclipse;
  last_sun_body_ = g.sun_body;
  last_cell_power_w_ = g.cell_power_w;
}

void PowerModel::integrate(double t_end, const std::function<Geometry(double)>& geom) {
  if (t_end < t_) return;
  const double span = t_end - t_;
  const double max_h = spec_.max_substep_s > 0 ? spec_.max_substep_s : 1.0;
  const long n = span > 0 ? std::max(1L, static_cast<long>(std::ceil(span / max_h - 1e-9))) : 0;
  const double t0 = t_;
  for (long k = 0; k < n; ++k) {
    const double a = t0 + span * static_cast<double>(k) / static_cast<double>(n);
    const double b = k + 1 == n ? t_end : t0 + span * static_cast<double>(k + 1) / static_cast<double>(n);
    const double h = b - a;
    const Geometry g = geom(0.5 * (a + b));
    remember(g);
    const Electrical e = solve(g.available_w);
    battery_.integrate(e.i_batt_a, h);

    totals_.time_s += h;
    totals_.sunlit_s += (1.0 - g.eclipse) * h;
    totals_.cell_energy_j += g.cell_power_w * h;
    totals_.available_energy_j += g.available_w * h;
    totals_.charger_energy_j += e.i_charger_a * e.v * h;
    totals_.shed_energy_j += e.shed_w * h;
    const double p_load = loads_.battery_power_w();
    if (e.exhausted) totals_.unserved_energy_j += p_load * h;
    else totals_.load_energy_j += p_load * h;
    if (battery_.brown_out()) totals_.brownout_s += h;

    battery_.update_brownout(solve(g.available_w).v);
  }
  t_ = t_end;
  // The instant t_end itself (also for a zero-length call after a load change).
  const Geometry g = geom(t_end);
  remember(g);
  battery_.update_brownout(solve(g.available_w).v);
}

void PowerModel::advance(double t_s, Vec3 r1, double jd1) {
  if (t_s < t_) return;
  const double t0 = t_;
  const Vec3 r0 = last_r_.value_or(r1);
  const double n0 = orbit::norm(r0), n1 = orbit::norm(r1);
  const double cos_th = (n0 > 0 && n1 > 0) ? std::clamp(orbit::dot(r0, r1) / (n0 * n1), -1.0, 1.0) : 1.0;
  const double th = std::acos(cos_th);
  auto position = [&](double t) -> Vec3 {
    if (t_s <= t0) return r1;
    const double u = std::clamp((t - t0) / (t_s - t0), 0.0, 1.0);
    if (th < 1e-9 || n0 <= 0 || n1 <= 0) return r0 + u * (r1 - r0);
    const double s = std::sin(th);
    const Vec3 d = (std::sin((1.0 - u) * th) / s / n0) * r0 + (std::sin(u * th) / s / n1) * r1;
    return (n0 + u * (n1 - n0)) * d;
  };
  integrate(t_s, [&](double t) { return geometry(t, position(t), jd1 - (t_s - t) / 86400.0); });
  last_r_ = r1;
}

void PowerModel::advance(double t_s, const std::function<Vec3(double)>& r_at, double epoch_jd) {
  if (t_s < t_) return;
  integrate(t_s, [&](double t) { return geometry(t, r_at(t), epoch_jd + t / 86400.0); });
  last_r_ = r_at(t_s);
}

void PowerModel::advance_unlit(double t_s) {
  integrate(t_s, [](double) { return Geometry{}; });
}

uint32_t PowerModel::battery_adc_mv() const {
  const AdcSpec& a = spec_.adc;
  const double mv = battery_v() * 1000.0 * a.battery_divider_bottom_ohm /
                    (a.battery_divider_top_ohm + a.battery_divider_bottom_ohm);
  return static_cast<uint32_t>(std::clamp(mv, 0.0, a.reference_mv) + 0.5);
}

uint32_t PowerModel::solar_adc_mv() const {
  const double mv = solar_current_ma() * spec_.charger.rprog_ohm / spec_.charger.hprog;
  return static_cast<uint32_t>(std::clamp(mv, 0.0, spec_.adc.reference_mv) + 0.5);
}

}  // namespace swarmsat::sim::power
