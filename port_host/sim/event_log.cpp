#include "port_host/sim/event_log.hpp"

#include <algorithm>
#include <cinttypes>

namespace swarmsat::sim {

bool EventLog::open(const std::string& path) {
  close();
  f_ = std::fopen(path.c_str(), "w");
  return f_ != nullptr;
}

void EventLog::add(uint64_t t_us, size_t order, const std::string& node, const std::string& kind,
                   const std::string& text) {
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "%10" PRIu64 ".%06" PRIu64, t_us / 1000000, t_us % 1000000);
  pending_.push_back(Entry{t_us, order, std::string(stamp) + " " + node + " " + kind + " " + text});
}

void EventLog::flush_before(uint64_t t_us) {
  if (pending_.empty()) return;
  // Stable: one node's events keep the order they happened in.
  std::stable_sort(pending_.begin(), pending_.end(), [](const Entry& a, const Entry& b) {
    return a.t_us != b.t_us ? a.t_us < b.t_us : a.order < b.order;
  });
  size_t n = 0;
  while (n < pending_.size() && pending_[n].t_us < t_us) {
    if (f_) std::fprintf(f_, "%s\n", pending_[n].line.c_str());
    ++lines_;
    ++n;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(n));
}

void EventLog::close() {
  flush_before(~uint64_t{0});
  if (f_) std::fclose(f_);
  f_ = nullptr;
}

}  // namespace swarmsat::sim
