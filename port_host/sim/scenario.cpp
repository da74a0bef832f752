#include "port_host/sim/scenario.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

namespace swarmsat::sim {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw std::runtime_error(origin + ": " + what);
}

std::string config_value(const json& v, const std::string& origin, const std::string& key) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
  if (v.is_number_integer() && v.get<int64_t>() >= 0) return std::to_string(v.get<int64_t>());
  fail(origin, "config." + key + " must be a string, a boolean or a non-negative integer");
}

// A number field of an object, checked against [lo, hi].
double number(const json& obj, const char* key, double def, double lo, double hi,
              const std::string& origin, const std::string& where) {
  if (!obj.contains(key)) return def;
  const json& v = obj.at(key);
  if (!v.is_number()) fail(origin, where + "." + key + " must be a number");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi))
    fail(origin, where + "." + key + " must be within " + std::to_string(lo) + " .. " + std::to_string(hi));
  return x;
}

void only_keys(const json& obj, const std::set<std::string>& keys, const std::string& origin,
               const std::string& where) {
  if (!obj.is_object()) fail(origin, where + " must be an object");
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!keys.count(it.key())) fail(origin, where + ": unknown field '" + it.key() + "'");
}

OrbitSpec parse_orbit(const json& o, const std::string& origin, const std::string& where) {
  only_keys(o, {"altitude_km", "eccentricity", "inclination_deg", "raan_deg", "arg_perigee_deg",
                "true_anomaly_deg", "model", "gravity_degree", "atmosphere", "cd_area_over_mass",
                "cr_area_over_mass", "dispersion_pos_m", "dispersion_vel_mps"},
            origin, where);
  OrbitSpec s;
  s.present = true;
  s.altitude_km = number(o, "altitude_km", s.altitude_km, 150, 40000, origin, where);
  s.eccentricity = number(o, "eccentricity", 0, 0, 0.9, origin, where);
  s.inclination_deg = number(o, "inclination_deg", s.inclination_deg, 0, 180, origin, where);
  s.raan_deg = number(o, "raan_deg", 0, -360, 360, origin, where);
  s.arg_perigee_deg = number(o, "arg_perigee_deg", 0, -360, 360, origin, where);
  s.true_anomaly_deg = number(o, "true_anomaly_deg", 0, -360, 360, origin, where);
  s.dispersion_pos_m = number(o, "dispersion_pos_m", 0, 0, 100000, origin, where);
  s.dispersion_vel_mps = number(o, "dispersion_vel_mps", 0, 0, 100, origin, where);
  if (o.contains("model")) {
    s.model = o.at("model").is_string() ? o.at("model").get<std::string>() : "";
    if (s.model != "two_body_j2" && s.model != "truth")
      fail(origin, where + ".model must be \"two_body_j2\" or \"truth\"");
  }
  if (o.contains("atmosphere")) {
    s.atmosphere = o.at("atmosphere").is_string() ? o.at("atmosphere").get<std::string>() : "";
    if (s.atmosphere != "harris_priester" && s.atmosphere != "exponential")
      fail(origin, where + ".atmosphere must be \"harris_priester\" or \"exponential\"");
  }
  s.gravity_degree = static_cast<int>(number(o, "gravity_degree", s.gravity_degree, 0, 12, origin, where));
  s.cd_area_over_mass = number(o, "cd_area_over_mass", s.cd_area_over_mass, 0, 1, origin, where);
  s.cr_area_over_mass = number(o, "cr_area_over_mass", s.cr_area_over_mass, 0, 1, origin, where);
  const bool truth_only = o.contains("gravity_degree") || o.contains("atmosphere") ||
                          o.contains("cd_area_over_mass") || o.contains("cr_area_over_mass");
  if (truth_only && s.model != "truth") fail(origin, where + ": gravity_degree, atmosphere and the area/mass "
                                                         "coefficients need \"model\": \"truth\"");
  return s;
}

UhfFrontEndSpec parse_uhf(const json& o, const std::string& origin, const std::string& where) {
  only_keys(o, {"antenna_gain_dbi", "cable_loss_db", "noise_figure_db", "external_pa_db"}, origin, where);
  UhfFrontEndSpec s;
  s.antenna_gain_dbi = number(o, "antenna_gain_dbi", s.antenna_gain_dbi, -30, 40, origin, where);
  s.cable_loss_db = number(o, "cable_loss_db", s.cable_loss_db, 0, 30, origin, where);
  s.noise_figure_db = number(o, "noise_figure_db", s.noise_figure_db, 0, 30, origin, where);
  s.external_pa_db = number(o, "external_pa_db", s.external_pa_db, 0, 20, origin, where);
  return s;
}

SbandFrontEndSpec parse_sband(const json& o, const std::string& origin, const std::string& where) {
  only_keys(o, {"antenna_gain_dbi", "cable_loss_db", "noise_figure_db", "external_pa_db", "ranging_scale",
                "ranging_offset_m", "ranging_noise_m"},
            origin, where);
  SbandFrontEndSpec s;
  s.antenna_gain_dbi = number(o, "antenna_gain_dbi", s.antenna_gain_dbi, -30, 40, origin, where);
  s.cable_loss_db = number(o, "cable_loss_db", s.cable_loss_db, 0, 30, origin, where);
  s.noise_figure_db = number(o, "noise_figure_db", s.noise_figure_db, 0, 30, origin, where);
  s.external_pa_db = number(o, "external_pa_db", s.external_pa_db, 0, 30, origin, where);
  s.has_ranging_scale = o.contains("ranging_scale");
  s.ranging_scale = number(o, "ranging_scale", s.ranging_scale, 0.9, 1.1, origin, where);
  s.has_ranging_offset = o.contains("ranging_offset_m");
  s.ranging_offset_m = number(o, "ranging_offset_m", s.ranging_offset_m, -1000, 1000, origin, where);
  s.has_ranging_noise = o.contains("ranging_noise_m");
  s.ranging_noise_m = number(o, "ranging_noise_m", s.ranging_noise_m, 0, 1000, origin, where);
  return s;
}

GpsSpec parse_gps(const json& o, const std::string& origin, const std::string& where) {
  only_keys(o, {"pos_sigma_m", "vel_sigma_mps", "ttff_s", "cocom_limits", "latency_s", "outages"}, origin, where);
  GpsSpec g;
  g.pos_sigma_m = number(o, "pos_sigma_m", g.pos_sigma_m, 0, 10000, origin, where);
  g.vel_sigma_mps = number(o, "vel_sigma_mps", g.vel_sigma_mps, 0, 100, origin, where);
  g.ttff_s = number(o, "ttff_s", g.ttff_s, 0, 3600, origin, where);
  g.latency_s = number(o, "latency_s", g.latency_s, 0, 0.5, origin, where);
  if (o.contains("cocom_limits")) {
    if (!o.at("cocom_limits").is_boolean()) fail(origin, where + ".cocom_limits must be true or false");
    g.cocom_limits = o.at("cocom_limits").get<bool>();
  }
  if (o.contains("outages")) {
    const json& a = o.at("outages");
    if (!a.is_array()) fail(origin, where + ".outages must be an array of [from_s, to_s]");
    for (const json& w : a) {
      if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number() ||
          w[0].get<double>() < 0 || w[1].get<double>() <= w[0].get<double>())
        fail(origin, where + ".outages: each must be [from_s, to_s] with 0 <= from_s < to_s");
      g.outages.emplace_back(w[0].get<double>(), w[1].get<double>());
    }
  }
  return g;
}

GroundStationSpec parse_station(const json& o, const std::string& origin, const std::string& where) {
  only_keys(o, {"name", "lat_deg", "lon_deg", "alt_m", "min_elevation_deg", "antenna_gain_dbi",
                "cable_loss_db", "noise_figure_db", "tx_power_dbm", "frequency_hz",
                "spreading_factor", "bandwidth_hz", "coding_rate", "preamble_symbols", "tool",
                "connect_timeout_s", "reply_timeout_s", "tick_s"},
            origin, where);
  GroundStationSpec g;
  if (!o.contains("name") || !o.at("name").is_string()) fail(origin, where + ".name is required");
  g.name = o.at("name").get<std::string>();
  if (g.name.empty() || g.name.size() > 31 || g.name.find_first_of(" =/\t\n") != std::string::npos)
    fail(origin, where + ".name must be 1-31 characters without spaces, '=' or '/'");
  if (!o.contains("lat_deg") || !o.contains("lon_deg"))
    fail(origin, where + ": lat_deg and lon_deg are required");
  g.lat_deg = number(o, "lat_deg", 0, -90, 90, origin, where);
  g.lon_deg = number(o, "lon_deg", 0, -180, 360, origin, where);
  g.alt_m = number(o, "alt_m", 0, -500, 9000, origin, where);
  g.min_elevation_deg = number(o, "min_elevation_deg", g.min_elevation_deg, -5, 90, origin, where);
  g.antenna_gain_dbi = number(o, "antenna_gain_dbi", g.antenna_gain_dbi, -30, 40, origin, where);
  g.cable_loss_db = number(o, "cable_loss_db", g.cable_loss_db, 0, 30, origin, where);
  g.noise_figure_db = number(o, "noise_figure_db", g.noise_figure_db, 0, 30, origin, where);
  g.tx_power_dbm = number(o, "tx_power_dbm", g.tx_power_dbm, -10, 60, origin, where);
  g.frequency_hz = number(o, "frequency_hz", g.frequency_hz, 137e6, 1020e6, origin, where);
  g.spreading_factor = static_cast<int>(number(o, "spreading_factor", 7, 6, 12, origin, where));
  g.bandwidth_hz = number(o, "bandwidth_hz", g.bandwidth_hz, 7.8e3, 500e3, origin, where);
  g.coding_rate = static_cast<int>(number(o, "coding_rate", 8, 5, 8, origin, where));
  g.preamble_symbols = static_cast<int>(number(o, "preamble_symbols", 8, 6, 65535, origin, where));
  if (o.contains("tool")) g.tool = o.at("tool").get<std::string>();
  if (g.tool != "required" && g.tool != "optional" && g.tool != "none")
    fail(origin, where + ".tool must be \"required\", \"optional\" or \"none\"");
  g.connect_timeout_s = number(o, "connect_timeout_s", g.connect_timeout_s, 0.1, 3600, origin, where);
  g.reply_timeout_s = number(o, "reply_timeout_s", g.reply_timeout_s, 0.1, 3600, origin, where);
  g.tick_s = number(o, "tick_s", g.tick_s, 1, 86400, origin, where);
  return g;
}

}  // namespace

double julian_date_from_iso8601(const std::string& utc) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double sec = 0;
  char z = 0;
  if (std::sscanf(utc.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%c", &y, &mo, &d, &h, &mi, &sec, &z) != 7 ||
      z != 'Z' || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec < 0 || sec >= 61)
    throw std::runtime_error("'" + utc + "' is not a UTC time like 2027-01-01T00:00:00Z");
  // Days from the civil date (proleptic Gregorian), H. Hinnant's algorithm.
  const int yy = y - (mo <= 2);
  const int era = (yy >= 0 ? yy : yy - 399) / 400;
  const int yoe = yy - era * 400;
  const int doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const double days = era * 146097.0 + doe - 719468.0;
  return 2440587.5 + days + (h * 3600.0 + mi * 60.0 + sec) / 86400.0;
}

Scenario parse_scenario_json(const std::string& text, const std::string& origin);

Scenario parse_scenario(const std::string& text, const std::string& origin) {
  try {
    return parse_scenario_json(text, origin);
  } catch (const nlohmann::json::exception& e) {
    fail(origin, std::string("wrong type: ") + e.what());
  }
}

Scenario parse_scenario_json(const std::string& text, const std::string& origin) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    fail(origin, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) fail(origin, "the top level must be an object");
  static const std::set<std::string> known = {"name",   "seed",      "duration_s",     "launch",
                                              "nodes",  "faults",    "description",    "epoch_utc",
                                              "ground_stations", "rf"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) fail(origin, "unknown field '" + it.key() + "'");

  Scenario s;
  if (j.contains("name")) s.name = j.at("name").get<std::string>();
  if (j.contains("seed")) {
    if (!j.at("seed").is_number_unsigned()) fail(origin, "seed must be a non-negative integer");
    s.seed = j.at("seed").get<uint64_t>();
  }
  if (j.contains("duration_s")) {
    if (!j.at("duration_s").is_number() || j.at("duration_s").get<double>() <= 0)
      fail(origin, "duration_s must be a positive number");
    s.duration_s = j.at("duration_s").get<double>();
  }
  if (j.contains("launch")) {
    s.launch = j.at("launch").get<std::string>();
    if (s.launch != "process" && s.launch != "thread")
      fail(origin, "launch must be \"process\" or \"thread\"");
  }
  if (!j.contains("nodes") || !j.at("nodes").is_array() || j.at("nodes").empty())
    fail(origin, "nodes must be a non-empty array");
  std::set<std::string> names;
  size_t i = 0;
  for (const json& n : j.at("nodes")) {
    const std::string where = "nodes[" + std::to_string(i++) + "]";
    if (!n.is_object()) fail(origin, where + " must be an object");
    NodeSpec spec;
    if (!n.contains("name") || !n.at("name").is_string()) fail(origin, where + ".name is required");
    spec.name = n.at("name").get<std::string>();
    if (spec.name.empty() || spec.name.size() > 31 ||
        spec.name.find_first_of(" =\t\n") != std::string::npos)
      fail(origin, where + ".name must be 1-31 characters without spaces or '='");
    if (!names.insert(spec.name).second) fail(origin, where + ".name '" + spec.name + "' repeats");
    if (n.contains("kind")) spec.kind = n.at("kind").get<std::string>();
    if (spec.kind != "host" && spec.kind != "qemu")
      fail(origin, where + ".kind must be \"host\" or \"qemu\"");
    if (n.contains("elf")) spec.elf = n.at("elf").get<std::string>();
    if (n.contains("battery_v")) {
      spec.battery_v = n.at("battery_v").get<double>();
      if (spec.battery_v < 0 || spec.battery_v > 12) fail(origin, where + ".battery_v out of 0..12");
    }
    if (n.contains("config")) {
      if (!n.at("config").is_object()) fail(origin, where + ".config must be an object");
      for (auto it = n.at("config").begin(); it != n.at("config").end(); ++it) {
        if (it.key() == "name") fail(origin, where + ".config.name: use the node's name");
        spec.config[it.key()] = config_value(it.value(), origin, where + ".config." + it.key());
      }
    }
    {  // what the handshake sends must fit the wire's field (hal/wire/link.hpp), or keys are lost
      size_t len = 5 + spec.name.size();  // "name=" + name, then " key=value" each
      for (const auto& [k, v] : spec.config) len += 2 + k.size() + v.size();
      if (len > 127)
        fail(origin, where + ".config: " + std::to_string(len) +
                         " characters with name=, more than the 127 the handshake carries");
    }
    if (n.contains("devices")) {
      if (!n.at("devices").is_array()) fail(origin, where + ".devices must be an array");
      for (const json& d : n.at("devices")) {
        const std::string dev = d.get<std::string>();
        if (dev != "sx1276" && dev != "sx1280" && dev != "dosimeter" && dev != "spi_nor" && dev != "gps")
          fail(origin, where + ".devices: unknown device '" + dev + "' (sx1276, sx1280, dosimeter, spi_nor, gps)");
        if (std::find(spec.devices.begin(), spec.devices.end(), dev) != spec.devices.end())
          fail(origin, where + ".devices: '" + dev + "' repeats");
        spec.devices.push_back(dev);
      }
    }
    if (n.contains("orbit")) spec.orbit = parse_orbit(n.at("orbit"), origin, where + ".orbit");
    if (n.contains("uhf")) spec.uhf = parse_uhf(n.at("uhf"), origin, where + ".uhf");
    if (n.contains("sband")) {
      if (std::find(spec.devices.begin(), spec.devices.end(), "sx1280") == spec.devices.end())
        fail(origin, where + ".sband: the node has no device \"sx1280\"");
      spec.sband = parse_sband(n.at("sband"), origin, where + ".sband");
    }
    if (n.contains("gps")) {
      if (std::find(spec.devices.begin(), spec.devices.end(), "gps") == spec.devices.end())
        fail(origin, where + ".gps: the node has no device \"gps\"");
      spec.gps = parse_gps(n.at("gps"), origin, where + ".gps");
    }
    if (n.contains("rtn_target")) {
      if (!n.at("rtn_target").is_string()) fail(origin, where + ".rtn_target must be a node's name");
      spec.rtn_target = n.at("rtn_target").get<std::string>();
    }
    if (n.contains("power")) {
      spec.has_power = true;
      spec.power = power::parse_power_spec(n.at("power"), origin, where + ".power");
      spec.power.loads.uhf_external_pa_db = spec.uhf.external_pa_db;
      spec.power.loads.sband_external_pa_db = spec.sband.external_pa_db;
      if (!spec.power.battery.initial_soc)  // start where battery_v says
        spec.power.battery.initial_soc = power::Battery(spec.power.battery).soc_for_ocv(spec.battery_v);
    }
    for (auto it = n.begin(); it != n.end(); ++it) {
      static const std::set<std::string> node_keys = {"name",    "kind",  "elf", "battery_v", "config",
                                                      "devices", "orbit", "uhf", "sband", "gps", "power",
                                                      "rtn_target"};
      if (!node_keys.count(it.key())) fail(origin, where + ": unknown field '" + it.key() + "'");
    }
    s.nodes.push_back(std::move(spec));
  }
  for (size_t k = 0; k < s.nodes.size(); ++k) {
    const NodeSpec& n = s.nodes[k];
    if (n.rtn_target.empty()) continue;
    const std::string where = "nodes[" + std::to_string(k) + "].rtn_target";
    if (!names.count(n.rtn_target) || n.rtn_target == n.name)
      fail(origin, where + " must name another node of the scenario");
    for (const NodeSpec& t : s.nodes)
      if (t.name == n.rtn_target && (!t.orbit.present || !n.orbit.present))
        fail(origin, where + ": both nodes need an orbit");
  }
  if (j.contains("faults")) {
    if (!j.at("faults").is_array()) fail(origin, "faults must be an array");
    size_t k = 0;
    for (const json& f : j.at("faults")) {
      const std::string where = "faults[" + std::to_string(k++) + "]";
      if (!f.is_object()) fail(origin, where + " must be an object");
      for (auto it = f.begin(); it != f.end(); ++it) {
        static const std::set<std::string> fault_keys = {"at_s", "node",  "kind",  "off_s",
                                                         "bus",  "sda",   "pulses", "clear_after_s"};
        if (!fault_keys.count(it.key())) fail(origin, where + ": unknown field '" + it.key() + "'");
      }
      Fault fault;
      if (!f.contains("at_s") || !f.at("at_s").is_number() || f.at("at_s").get<double>() < 0)
        fail(origin, where + ".at_s must be a non-negative number");
      fault.at_s = f.at("at_s").get<double>();
      if (!f.contains("node") || !names.count(f.at("node").get<std::string>()))
        fail(origin, where + ".node must name a node of the scenario");
      fault.node = f.at("node").get<std::string>();
      fault.kind = f.contains("kind") ? f.at("kind").get<std::string>() : "";
      if (fault.kind != "power_cut" && fault.kind != "reset" && fault.kind != "i2c_sda_low")
        fail(origin, where + ".kind must be \"power_cut\", \"reset\" or \"i2c_sda_low\"");
      if (f.contains("off_s")) {
        if (!f.at("off_s").is_number() || f.at("off_s").get<double>() < 0)
          fail(origin, where + ".off_s must be a non-negative number");
        fault.off_s = f.at("off_s").get<double>();
      }
      const bool i2c = fault.kind == "i2c_sda_low";
      for (const char* field : {"bus", "sda", "pulses", "clear_after_s"})
        if (!i2c && f.contains(field)) fail(origin, where + "." + field + " applies only to kind i2c_sda_low");
      if (f.contains("bus")) {
        if (!f.at("bus").is_number_unsigned() || f.at("bus").get<uint32_t>() > 7)
          fail(origin, where + ".bus must be 0..7");
        fault.bus = f.at("bus").get<uint32_t>();
      }
      if (f.contains("sda")) {
        fault.sda = f.at("sda").is_string() ? f.at("sda").get<std::string>() : "";
        if (fault.sda != "latched" && fault.sda != "releasable")
          fail(origin, where + ".sda must be \"latched\" or \"releasable\"");
      }
      if (f.contains("pulses")) {
        if (!f.at("pulses").is_number_unsigned() || f.at("pulses").get<uint32_t>() < 1 ||
            f.at("pulses").get<uint32_t>() > 64)
          fail(origin, where + ".pulses must be 1..64");
        fault.pulses = f.at("pulses").get<uint32_t>();
      }
      s.faults.push_back(fault);
      if (f.contains("clear_after_s")) {
        if (!f.at("clear_after_s").is_number() || f.at("clear_after_s").get<double>() <= 0)
          fail(origin, where + ".clear_after_s must be a positive number");
        Fault release = fault;
        release.kind = "i2c_sda_release";
        release.at_s = fault.at_s + f.at("clear_after_s").get<double>();
        s.faults.push_back(release);
      }
    }
    std::stable_sort(s.faults.begin(), s.faults.end(),
                     [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
  }
  if (j.contains("epoch_utc")) {
    s.epoch_utc = j.at("epoch_utc").get<std::string>();
    try {
      s.epoch_jd = julian_date_from_iso8601(s.epoch_utc);
    } catch (const std::runtime_error& e) {
      fail(origin, std::string("epoch_utc: ") + e.what());
    }
  }
  if (j.contains("rf")) {
    const json& r = j.at("rf");
    if (!r.is_object()) fail(origin, "rf must be an object");
    for (auto it = r.begin(); it != r.end(); ++it)
      if (it.key() != "injected_loss") fail(origin, "rf: unknown field '" + it.key() + "'");
    if (r.contains("injected_loss")) {
      const json& v = r.at("injected_loss");
      if (!v.is_number() || v.get<double>() < 0 || v.get<double>() > 1)
        fail(origin, "rf.injected_loss must be a number in [0, 1]");
      s.rf_injected_loss = v.get<double>();
    }
  }
  if (j.contains("ground_stations")) {
    if (!j.at("ground_stations").is_array()) fail(origin, "ground_stations must be an array");
    size_t k = 0;
    for (const json& g : j.at("ground_stations")) {
      const std::string where = "ground_stations[" + std::to_string(k++) + "]";
      GroundStationSpec st = parse_station(g, origin, where);
      if (!names.insert(st.name).second) fail(origin, where + ".name '" + st.name + "' repeats a name");
      s.ground_stations.push_back(std::move(st));
    }
  }
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path);
}

}  // namespace swarmsat::sim
