// Fuzz target: port_host/sim/scenario.{hpp,cpp}, parse_scenario() (JSON the
// simulator reads). Built with exceptions: std::runtime_error is the
// documented rejection and is caught; any other exception escapes and
// libFuzzer reports it as a crash (the contract says runtime_error only).
//
// Checked on success: the guarantees the parser documents and the simulator
// relies on (non-empty nodes with unique, well-formed names and known kinds,
// a positive duration, faults sorted by time naming existing nodes).
#include <cstddef>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>

#include "port_host/sim/scenario.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat::sim;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario s;
  try {
    s = parse_scenario(text, "fuzz.json");
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(std::string(e.what()).rfind("fuzz.json: ", 0) == 0);  // names its origin
    return 0;
  }
  FUZZ_CHECK(!s.nodes.empty());
  FUZZ_CHECK(s.duration_s > 0);
  FUZZ_CHECK(s.launch == "process" || s.launch == "thread");
  std::set<std::string> names;
  for (const NodeSpec& n : s.nodes) {
    FUZZ_CHECK(!n.name.empty() && n.name.size() <= 31);
    FUZZ_CHECK(n.name.find_first_of(" =\t\n") == std::string::npos);
    FUZZ_CHECK(names.insert(n.name).second);
    FUZZ_CHECK(n.kind == "host" || n.kind == "qemu");
    FUZZ_CHECK(n.battery_v >= 0 && n.battery_v <= 12);
    FUZZ_CHECK(!n.config.count("name"));
    for (const std::string& d : n.devices) FUZZ_CHECK(d == "sx1276");
  }
  for (size_t i = 0; i < s.faults.size(); ++i) {
    const Fault& f = s.faults[i];
    FUZZ_CHECK(names.count(f.node));
    FUZZ_CHECK(f.kind == "power_cut" || f.kind == "reset");
    FUZZ_CHECK(f.at_s >= 0 && f.off_s >= 0);
    if (i > 0) FUZZ_CHECK(s.faults[i - 1].at_s <= f.at_s);
  }
  return 0;
}
