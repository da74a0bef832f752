// Builds short text lines (console, heartbeat) into a fixed buffer without
// printf: a full buffer truncates and remembers it did.
//
// The formatting lives out of line in LineBuffer (line_writer.cpp), so a
// line of twenty fields costs twenty calls, not twenty inlined copies of the
// number formatting: on the M4F that was kilobytes per reporting function.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat {

class LineBuffer {
 public:
  LineBuffer(const LineBuffer&) = delete;
  LineBuffer& operator=(const LineBuffer&) = delete;

  LineBuffer& str(const char* s);
  LineBuffer& ch(char c);
  LineBuffer& u64(uint64_t v);
  LineBuffer& i64(int64_t v);
  // value / 10^decimals printed with that many decimals, e.g. fixed(7605, 3) -> "7.605".
  LineBuffer& fixed(int64_t value, int decimals);
  LineBuffer& kv(const char* key, uint64_t v);
  LineBuffer& kv(const char* key, const char* v);

  const uint8_t* data() const { return reinterpret_cast<const uint8_t*>(buf_); }
  size_t size() const { return len_; }
  bool truncated() const { return truncated_; }
  void clear() {
    len_ = 0;
    truncated_ = false;
  }

 protected:
  LineBuffer(char* buf, size_t cap) : buf_(buf), cap_(cap) {}
  ~LineBuffer() = default;

 private:
  void put(char c);
  char* buf_;
  size_t cap_;
  size_t len_ = 0;
  bool truncated_ = false;
};

template <size_t N>
class LineWriter final : public LineBuffer {
 public:
  LineWriter() : LineBuffer(storage_, N) {}

 private:
  char storage_[N] = {};
};

}  // namespace swarmsat
