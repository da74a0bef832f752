// Pieces of a test that runs node code as a thread of the simulator
// (SimOptions::launch = "thread"): the node's end of the run, a one-node
// scenario and the event log's text.
#pragma once
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hal/wire/board_map.hpp"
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

// The wire HAL a node thread composes, after its hello, to talk to the
// simulator's SX1280 model with raw commands: its SPI device and pins, a
// chip select with no model behind it, the console, the clock and power.
struct SbandWireHal {
  explicit SbandWireHal(hal::wire::Link& l)
      : link(l),
        clock(l),
        power(l),
        console(l, hal::wire::board::kConsoleUart, 115200, hal::wire::board::kEventConsoleRx),
        spi(l, hal::wire::board::kRadioSpiBus, hal::wire::board::kSbandCs),
        nothing(l, hal::wire::board::kRadioSpiBus, hal::wire::board::kUhfCs),
        reset(l, hal::wire::board::kSbandResetPin, 0),
        busy(l, hal::wire::board::kSbandBusyPin, 0) {
    (void)reset.configure(hal::PinMode::output, hal::Edge::none);
    (void)busy.configure(hal::PinMode::input, hal::Edge::none);
  }
  // Writes the report line, then ends the node's run (finish_node).
  template <typename Line>
  int report_and_finish(Line& w) {
    w.ch('\n');
    console.write(w.data(), w.size());
    return finish_node(link, power);
  }
  hal::wire::Link& link;
  hal::wire::WireClock clock;
  hal::wire::WirePower power;
  hal::wire::WireUart console;
  hal::wire::WireSpiDevice spi, nothing;
  hal::wire::WireGpioPin reset, busy;
};

// The first console line of `log` that starts with `word` and a space, with
// a space appended, so that " key=value " finds one whole field.
inline std::string report_line(const std::string& log, const std::string& word) {
  const auto pos = log.find(word + " ");
  if (pos == std::string::npos) return {};
  return log.substr(pos, log.find('\n', pos) - pos) + " ";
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
