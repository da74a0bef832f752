// Pieces of a test that runs node code as a thread of the simulator
// (SimOptions::launch = "thread"): the node's end of the run, a one-node
// scenario and the event log's text.
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hal/wire/wire_hal.hpp"
#include "port_host/sim/simulator.hpp"

namespace swarmsat::test {

// Sleeps until the simulator's shutdown, then says bye: the node's exit code.
inline int finish_node(hal::wire::Link& link, hal::wire::WirePower& power) {
  while (!(power.sleep_until(~uint64_t{0}, 0) & hal::kEventShutdown)) {
  }
  const uint8_t bye[4] = {0, 0, 0, 0};
  link.post(hal::wire::Type::bye, bye, sizeof(bye));
  link.flush();
  return 0;
}

// Runs `entry` as the only node, with `devices`, for duration_s; returns events.log.
inline std::string run_one_node(const std::string& name, std::vector<std::string> devices, double duration_s,
                                swarmsat::sim::NodeThreadEntry entry, const std::string& out_dir) {
  swarmsat::sim::Scenario sc;
  sc.name = name;
  sc.duration_s = duration_s;
  swarmsat::sim::NodeSpec node;
  node.name = "littlefoot";
  node.devices = std::move(devices);
  sc.nodes.push_back(node);
  swarmsat::sim::SimOptions opt;
  opt.out_dir = out_dir;
  opt.launch = "thread";
  opt.thread_entry = entry;
  opt.progress = false;
  swarmsat::sim::Simulator sim(sc, opt);
  sim.run();
  std::ifstream in(out_dir + "/events.log");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace swarmsat::test
