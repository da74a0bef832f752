#pragma once
#include <string>

#include "port_host/sim/simulator.hpp"

namespace swarmsat::sim {

// The human summary printed at the end of a run.
std::string format_summary(const SimSummary& s);
// The same as JSON, for scripts and tests (summary.json in the output folder).
std::string summary_json(const SimSummary& s);

}  // namespace swarmsat::sim
