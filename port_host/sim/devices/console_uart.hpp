// The console UART's far end: collects bytes into lines and hands each
// complete line to a callback (the simulator logs it as an event).
#pragma once
#include <cstdint>
#include <functional>
#include <string>

namespace swarmsat::sim {

class ConsoleUart {
 public:
  using LineFn = std::function<void(const std::string&)>;
  explicit ConsoleUart(LineFn on_line) : on_line_(std::move(on_line)) {}
  void receive(const uint8_t* data, size_t len) {
    bytes_ += len;
    for (size_t i = 0; i < len; ++i) {
      const char c = static_cast<char>(data[i]);
      if (c == '\n') {
        on_line_(line_);
        line_.clear();
      } else if (c != '\r' && line_.size() < kMaxLine) {
        line_.push_back(c);
      }
    }
  }
  // Emits a last line that was never terminated.
  void flush() {
    if (!line_.empty()) on_line_(line_);
    line_.clear();
  }
  uint64_t bytes() const { return bytes_; }
  static constexpr size_t kMaxLine = 512;

 private:
  LineFn on_line_;
  std::string line_;
  uint64_t bytes_ = 0;
};

}  // namespace swarmsat::sim
