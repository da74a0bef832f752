// A simulation scenario, read from JSON (docs/scenarios.md describes the
// format). Bad input is reported with the file, the field and why.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace swarmsat::sim {

struct NodeSpec {
  std::string name;
  std::string kind = "host";  // host | qemu
  std::string elf;            // qemu: the image (default: --qemu-elf)
  std::map<std::string, std::string> config;  // passed to the node in HELLO_ACK
  double battery_v = 7.6;     // fixed for now; the power model arrives later
  std::vector<std::string> devices;  // models on the node's buses: "sx1276"
};

// Something done to a node at a time: power removed (and restored after
// off_s), or its reset line pulled.
struct Fault {
  double at_s = 0;
  std::string node;
  std::string kind;  // power_cut | reset
  double off_s = 10;
};

struct Scenario {
  std::string name = "unnamed";
  uint64_t seed = 1;
  double duration_s = 3600;
  std::string launch = "process";  // process | thread: how host nodes run
  std::vector<NodeSpec> nodes;
  std::vector<Fault> faults;  // sorted by time
};

// Throws std::runtime_error with a message naming the file and field.
Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const std::string& json_text, const std::string& origin);

}  // namespace swarmsat::sim
