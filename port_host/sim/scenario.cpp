#include "port_host/sim/scenario.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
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

}  // namespace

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
  static const std::set<std::string> known = {"name",  "seed",   "duration_s", "launch",
                                              "nodes", "faults", "description"};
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
    if (n.contains("devices")) {
      if (!n.at("devices").is_array()) fail(origin, where + ".devices must be an array");
      for (const json& d : n.at("devices")) {
        const std::string dev = d.get<std::string>();
        if (dev != "sx1276") fail(origin, where + ".devices: unknown device '" + dev + "'");
        spec.devices.push_back(dev);
      }
    }
    for (auto it = n.begin(); it != n.end(); ++it) {
      static const std::set<std::string> node_keys = {"name",   "kind",   "elf", "battery_v",
                                                      "config", "devices"};
      if (!node_keys.count(it.key())) fail(origin, where + ": unknown field '" + it.key() + "'");
    }
    s.nodes.push_back(std::move(spec));
  }
  if (j.contains("faults")) {
    if (!j.at("faults").is_array()) fail(origin, "faults must be an array");
    size_t k = 0;
    for (const json& f : j.at("faults")) {
      const std::string where = "faults[" + std::to_string(k++) + "]";
      if (!f.is_object()) fail(origin, where + " must be an object");
      for (auto it = f.begin(); it != f.end(); ++it) {
        static const std::set<std::string> fault_keys = {"at_s", "node", "kind", "off_s"};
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
      if (fault.kind != "power_cut" && fault.kind != "reset")
        fail(origin, where + ".kind must be \"power_cut\" or \"reset\"");
      if (f.contains("off_s")) {
        if (!f.at("off_s").is_number() || f.at("off_s").get<double>() < 0)
          fail(origin, where + ".off_s must be a non-negative number");
        fault.off_s = f.at("off_s").get<double>();
      }
      s.faults.push_back(fault);
    }
    std::stable_sort(s.faults.begin(), s.faults.end(),
                     [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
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
