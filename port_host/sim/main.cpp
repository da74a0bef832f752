// swarmsat-sim: flies a scenario (docs/scenarios.md) of simulated satellites
// in lockstep virtual time and writes an event log and a summary.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "port_host/node/node_entry.hpp"
#include "port_host/sim/scenario.hpp"
#include "port_host/sim/simulator.hpp"
#include "port_host/sim/summary.hpp"

namespace {

const char* kUsage =
    "usage: swarmsat-sim SCENARIO.json [options]\n"
    "  --out DIR          output folder (default out/<scenario name>)\n"
    "  --launch MODE      process | thread: how host nodes run (default: the scenario's)\n"
    "  --duration-s S     override the scenario's duration\n"
    "  --seed N           override the scenario's seed\n"
    "  --node-exe PATH    swarmsat-node to start (default: next to swarmsat-sim)\n"
    "  --qemu-elf PATH    image for nodes of kind qemu (default: the scenario's elf)\n"
    "  --quantum-s S      how far a node may run ahead of the common clock (default 10;\n"
    "                     0 = strict lockstep, one round trip per wait)\n"
    "  --max-speed X      never run faster than X times real time (e.g. 20 to operate a\n"
    "                     pass by hand with swarmsat-ground station; default: as fast as it can)\n"
    "  --quiet            no progress lines\n"
    "Writes DIR/events.log and DIR/summary.json; exits 0 when every node ran and\n"
    "shut down cleanly, 1 when one did not, 2 on bad usage or a bad scenario.\n";

std::string self_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path;
  swarmsat::sim::SimOptions opt;
  std::string out, seed, duration;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "swarmsat-sim: %s needs a value\n%s", what, kUsage);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out") {
      out = value("--out");
    } else if (a == "--launch") {
      opt.launch = value("--launch");
    } else if (a == "--duration-s") {
      duration = value("--duration-s");
    } else if (a == "--seed") {
      seed = value("--seed");
    } else if (a == "--node-exe") {
      opt.node_exe = value("--node-exe");
    } else if (a == "--qemu-elf") {
      opt.qemu_elf = value("--qemu-elf");
    } else if (a == "--quantum-s") {
      const double q = std::stod(value("--quantum-s"));
      if (q < 0) {
        std::fprintf(stderr, "swarmsat-sim: --quantum-s must be >= 0\n");
        return 2;
      }
      opt.quantum_us = static_cast<uint64_t>(q * 1e6);
    } else if (a == "--max-speed") {
      opt.max_speed = std::stod(value("--max-speed"));
      if (!(opt.max_speed > 0)) {
        std::fprintf(stderr, "swarmsat-sim: --max-speed must be > 0 (times real time)\n");
        return 2;
      }
    } else if (a == "--quiet") {
      opt.progress = false;
    } else if (!a.empty() && a[0] != '-' && scenario_path.empty()) {
      scenario_path = a;
    } else {
      std::fprintf(stderr, "swarmsat-sim: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (scenario_path.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  if (!opt.launch.empty() && opt.launch != "process" && opt.launch != "thread") {
    std::fprintf(stderr, "swarmsat-sim: --launch must be process or thread\n");
    return 2;
  }
  try {
    swarmsat::sim::Scenario sc = swarmsat::sim::load_scenario(scenario_path);
    if (!seed.empty()) sc.seed = std::stoull(seed);
    if (!duration.empty()) {
      sc.duration_s = std::stod(duration);
      if (sc.duration_s <= 0) throw std::runtime_error("--duration-s must be positive");
    }
    opt.out_dir = out.empty() ? "out/" + sc.name : out;
    if (opt.node_exe.empty()) opt.node_exe = self_dir() + "/swarmsat-node";
    opt.thread_entry = &swarmsat::host::run_node_on_fd;
    swarmsat::sim::Simulator sim(sc, opt);
    const swarmsat::sim::SimSummary& s = sim.run();
    std::ofstream(opt.out_dir + "/summary.json") << swarmsat::sim::summary_json(s);
    std::cout << swarmsat::sim::format_summary(s);
    std::cout << "event log: " << opt.out_dir << "/events.log\n";
    return s.ok() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmsat-sim: %s\n", e.what());
    return 2;
  }
}
