// The event log: one line per event, "<seconds.micros> <node> <kind> <text>".
// It holds only virtual time and what the nodes and models did, so two runs
// with the same seed and builds produce it byte for byte.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>

namespace swarmsat::sim {

class EventLog {
 public:
  EventLog() = default;
  ~EventLog() { close(); }
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  bool open(const std::string& path);
  void write(uint64_t t_us, const std::string& node, const std::string& kind,
             const std::string& text);
  void close();
  uint64_t lines() const { return lines_; }

 private:
  std::FILE* f_ = nullptr;
  uint64_t lines_ = 0;
};

}  // namespace swarmsat::sim
