#include "port_host/sim/event_log.hpp"

#include <cinttypes>

namespace swarmsat::sim {

bool EventLog::open(const std::string& path) {
  close();
  f_ = std::fopen(path.c_str(), "w");
  return f_ != nullptr;
}

void EventLog::write(uint64_t t_us, const std::string& node, const std::string& kind,
                     const std::string& text) {
  ++lines_;
  if (!f_) return;
  std::fprintf(f_, "%10" PRIu64 ".%06" PRIu64 " %s %s %s\n", t_us / 1000000, t_us % 1000000,
               node.c_str(), kind.c_str(), text.c_str());
}

void EventLog::close() {
  if (f_) std::fclose(f_);
  f_ = nullptr;
}

}  // namespace swarmsat::sim
