// The event log: one line per event, "<seconds.micros> <node> <kind> <text>".
// It holds only virtual time and what the nodes and models did, so two runs
// with the same seed and builds produce it byte for byte. Nodes may run ahead
// of the lockstep clock within their horizon, so events are buffered and
// written in (time, node, arrival) order once no earlier event can come.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace swarmsat::sim {

class EventLog {
 public:
  EventLog() = default;
  ~EventLog() { close(); }
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  bool open(const std::string& path);
  void add(uint64_t t_us, size_t order, const std::string& node, const std::string& kind,
           const std::string& text);
  // Writes every buffered event earlier than t_us.
  void flush_before(uint64_t t_us);
  void close();  // writes the rest
  uint64_t lines() const { return lines_; }

 private:
  struct Entry {
    uint64_t t_us;
    size_t order;
    std::string line;
  };
  std::FILE* f_ = nullptr;
  uint64_t lines_ = 0;
  std::vector<Entry> pending_;
};

}  // namespace swarmsat::sim
