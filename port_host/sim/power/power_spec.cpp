#include "port_host/sim/power/power_spec.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

namespace swarmsat::sim::power {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw std::runtime_error(origin + ": " + what);
}

void only_keys(const json& obj, const std::set<std::string>& keys, const std::string& origin,
               const std::string& where) {
  if (!obj.is_object()) fail(origin, where + " must be an object");
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!keys.count(it.key())) fail(origin, where + ": unknown field '" + it.key() + "'");
}

std::string range_text(double lo, double hi) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%g .. %g", lo, hi);
  return buf;
}

double number_value(const json& v, double lo, double hi, const std::string& origin, const std::string& name) {
  if (!v.is_number()) fail(origin, name + " must be a number");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) fail(origin, name + " must be within " + range_text(lo, hi));
  return x;
}

// Sets `out` from obj[key] when present, checked against [lo, hi].
void number(const json& obj, const char* key, double& out, double lo, double hi, const std::string& origin,
            const std::string& where) {
  if (obj.contains(key)) out = number_value(obj.at(key), lo, hi, origin, where + "." + key);
}

void boolean(const json& obj, const char* key, bool& out, const std::string& origin, const std::string& where) {
  if (!obj.contains(key)) return;
  if (!obj.at(key).is_boolean()) fail(origin, where + "." + key + " must be true or false");
  out = obj.at(key).get<bool>();
}

std::vector<double> number_array(const json& v, size_t n, const std::string& origin, const std::string& name) {
  if (!v.is_array() || v.size() != n) fail(origin, name + " must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    if (!v[i].is_number()) fail(origin, name + "[" + std::to_string(i) + "] must be a number");
    out.push_back(v[i].get<double>());
  }
  return out;
}

// A per-face value: one number for all six faces or an array of six.
void per_face(const json& obj, const char* key, double lo, double hi, SolarArraySpec& s, bool area,
              const std::string& origin, const std::string& where) {
  if (!obj.contains(key)) return;
  const json& v = obj.at(key);
  const std::string name = where + "." + key;
  std::vector<double> vals;
  if (v.is_number()) vals.assign(6, number_value(v, lo, hi, origin, name));
  else {
    if (!v.is_array() || v.size() != 6)
      fail(origin, name + " must be a number or an array of six (+X -X +Y -Y +Z -Z)");
    vals = number_array(v, 6, origin, name);
    for (size_t i = 0; i < 6; ++i) number_value(vals[i], lo, hi, origin, name + "[" + std::to_string(i) + "]");
  }
  for (size_t i = 0; i < 6; ++i) (area ? s.faces[i].area_cm2 : s.faces[i].efficiency) = vals[i];
}

void parse_battery(const json& o, BatterySpec& b, const std::string& origin, const std::string& w) {
  only_keys(o, {"capacity_mah", "internal_resistance_ohm", "initial_soc", "brownout_v", "recover_v",
                "collapse_v", "ocv_table"},
            origin, w);
  number(o, "capacity_mah", b.capacity_mah, 1, 1e6, origin, w);
  number(o, "internal_resistance_ohm", b.internal_resistance_ohm, 0, 10, origin, w);
  if (o.contains("initial_soc")) b.initial_soc = number_value(o.at("initial_soc"), 0, 1, origin, w + ".initial_soc");
  number(o, "brownout_v", b.brownout_v, 0, 20, origin, w);
  number(o, "recover_v", b.recover_v, 0, 20, origin, w);
  number(o, "collapse_v", b.collapse_v, 0, 20, origin, w);
  if (b.recover_v < b.brownout_v) fail(origin, w + ".recover_v must be >= brownout_v");
  if (o.contains("ocv_table")) {
    const json& t = o.at("ocv_table");
    if (!t.is_array()) fail(origin, w + ".ocv_table must be an array of [soc, volts] pairs");
    std::vector<OcvPoint> table;
    for (size_t i = 0; i < t.size(); ++i) {
      const auto p = number_array(t[i], 2, origin, w + ".ocv_table[" + std::to_string(i) + "]");
      table.push_back({p[0], p[1]});
    }
    try {
      validate_ocv_table(table);
    } catch (const std::invalid_argument& e) {
      fail(origin, w + ".ocv_table: " + e.what());
    }
    b.ocv_table = table;
  }
}

void parse_solar(const json& o, SolarArraySpec& s, const std::string& origin, const std::string& w) {
  only_keys(o, {"cell_area_cm2", "efficiency", "solar_constant_w_m2", "scale_with_sun_distance",
                "mppt_efficiency", "derate"},
            origin, w);
  per_face(o, "cell_area_cm2", 0, 100, s, true, origin, w);  // a 1U face is 100 cm²
  per_face(o, "efficiency", 0, 1, s, false, origin, w);
  number(o, "solar_constant_w_m2", s.solar_constant_w_m2, 0, 2000, origin, w);
  boolean(o, "scale_with_sun_distance", s.scale_with_sun_distance, origin, w);
  number(o, "mppt_efficiency", s.mppt_efficiency, 0, 1, origin, w);
  number(o, "derate", s.derate, 0, 1, origin, w);
}

void parse_charger(const json& o, ChargerSpec& c, const std::string& origin, const std::string& w) {
  only_keys(o, {"rprog_ohm", "hprog", "prog_servo_v"}, origin, w);
  number(o, "rprog_ohm", c.rprog_ohm, 100, 1e7, origin, w);
  number(o, "hprog", c.hprog, 1, 1e5, origin, w);
  number(o, "prog_servo_v", c.prog_servo_v, 0.01, 5, origin, w);
}

void parse_attitude(const json& o, AttitudeSpec& a, const std::string& origin, const std::string& w) {
  only_keys(o, {"mode", "rate_deg_s", "axis_body", "initial_quaternion"}, origin, w);
  if (o.contains("mode")) {
    if (!o.at("mode").is_string()) fail(origin, w + ".mode must be \"tumble\" or \"sun_pointing\"");
    const std::string m = o.at("mode").get<std::string>();
    if (m == "tumble") a.mode = AttitudeSpec::Mode::tumble;
    else if (m == "sun_pointing") a.mode = AttitudeSpec::Mode::sun_pointing;
    else fail(origin, w + ".mode must be \"tumble\" or \"sun_pointing\"");
  }
  number(o, "rate_deg_s", a.rate_deg_s, 0, 3600, origin, w);
  if (o.contains("axis_body")) {
    const auto v = number_array(o.at("axis_body"), 3, origin, w + ".axis_body");
    const Vec3 axis{v[0], v[1], v[2]};
    if (!(orbit::norm(axis) > 0)) fail(origin, w + ".axis_body must not be zero");
    a.axis_body = axis;
  }
  if (o.contains("initial_quaternion")) {
    const auto v = number_array(o.at("initial_quaternion"), 4, origin, w + ".initial_quaternion");
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
    if (!(std::fabs(n - 1.0) < 1e-3))
      fail(origin, w + ".initial_quaternion must be a unit quaternion [w, x, y, z]");
    a.initial = Quat{v[0], v[1], v[2], v[3]};
  }
}

void parse_loads(const json& o, LoadSpec& l, const std::string& origin, const std::string& w) {
  only_keys(o, {"rail_v", "dcdc_efficiency", "baseline_ma", "mcu_active_ma", "mcu_idle_ma", "mcu_standby_ma",
                "sx1276_standby_ma", "sx1276_rx_ma", "uhf_pa_efficiency", "sx1280_rx_ma", "gps_acquisition_ma",
                "gps_tracking_ma", "imu_normal_ma"},
            origin, w);
  number(o, "rail_v", l.rail_v, 0.5, 12, origin, w);
  number(o, "dcdc_efficiency", l.dcdc_efficiency, 0.05, 1, origin, w);
  number(o, "baseline_ma", l.baseline_ma, 0, 5000, origin, w);
  number(o, "mcu_active_ma", l.mcu_active_ma, 0, 1000, origin, w);
  number(o, "mcu_idle_ma", l.mcu_idle_ma, 0, 1000, origin, w);
  number(o, "mcu_standby_ma", l.mcu_standby_ma, 0, 1000, origin, w);
  number(o, "sx1276_standby_ma", l.sx1276_standby_ma, 0, 1000, origin, w);
  number(o, "sx1276_rx_ma", l.sx1276_rx_ma, 0, 1000, origin, w);
  number(o, "uhf_pa_efficiency", l.uhf_pa_efficiency, 0.01, 1, origin, w);
  number(o, "sx1280_rx_ma", l.sx1280_rx_ma, 0, 1000, origin, w);
  number(o, "gps_acquisition_ma", l.gps_acquisition_ma, 0, 1000, origin, w);
  number(o, "gps_tracking_ma", l.gps_tracking_ma, 0, 1000, origin, w);
  number(o, "imu_normal_ma", l.imu_normal_ma, 0, 1000, origin, w);
}

void parse_adc(const json& o, AdcSpec& a, const std::string& origin, const std::string& w) {
  only_keys(o, {"battery_divider_top_ohm", "battery_divider_bottom_ohm", "reference_mv"}, origin, w);
  number(o, "battery_divider_top_ohm", a.battery_divider_top_ohm, 0, 1e9, origin, w);
  number(o, "battery_divider_bottom_ohm", a.battery_divider_bottom_ohm, 1, 1e9, origin, w);
  number(o, "reference_mv", a.reference_mv, 100, 10000, origin, w);
}

}  // namespace

PowerSpec parse_power_spec(const json& j, const std::string& origin, const std::string& where) {
  only_keys(j, {"battery", "solar", "charger", "attitude", "loads", "adc", "max_substep_s"}, origin, where);
  PowerSpec s;
  if (j.contains("battery")) parse_battery(j.at("battery"), s.battery, origin, where + ".battery");
  if (j.contains("solar")) parse_solar(j.at("solar"), s.solar, origin, where + ".solar");
  if (j.contains("charger")) parse_charger(j.at("charger"), s.charger, origin, where + ".charger");
  if (j.contains("attitude")) parse_attitude(j.at("attitude"), s.attitude, origin, where + ".attitude");
  if (j.contains("loads")) parse_loads(j.at("loads"), s.loads, origin, where + ".loads");
  if (j.contains("adc")) parse_adc(j.at("adc"), s.adc, origin, where + ".adc");
  number(j, "max_substep_s", s.max_substep_s, 0.001, 60, origin, where);
  return s;
}

}  // namespace swarmsat::sim::power
