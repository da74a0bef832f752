#include "firmware/core/line_writer.hpp"

namespace swarmsat {

void LineBuffer::put(char c) {
  if (len_ < cap_) {
    buf_[len_++] = c;
  } else {
    truncated_ = true;
  }
}

LineBuffer& LineBuffer::str(const char* s) {
  while (s && *s) put(*s++);
  return *this;
}

LineBuffer& LineBuffer::ch(char c) {
  put(c);
  return *this;
}

LineBuffer& LineBuffer::u64(uint64_t v) {
  char tmp[20];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v);
  while (n) put(tmp[--n]);
  return *this;
}

LineBuffer& LineBuffer::i64(int64_t v) {
  if (v < 0) {
    put('-');
    return u64(static_cast<uint64_t>(-(v + 1)) + 1);
  }
  return u64(static_cast<uint64_t>(v));
}

LineBuffer& LineBuffer::fixed(int64_t value, int decimals) {
  if (decimals < 0) decimals = 0;
  if (decimals > 18) decimals = 18;
  uint64_t scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10;
  const uint64_t mag = value < 0 ? static_cast<uint64_t>(-(value + 1)) + 1 : static_cast<uint64_t>(value);
  if (value < 0) put('-');
  u64(mag / scale);
  if (decimals > 0) {
    put('.');
    const uint64_t frac = mag % scale;
    for (uint64_t d = scale / 10; d > 0; d /= 10) put(static_cast<char>('0' + (frac / d) % 10));
  }
  return *this;
}

LineBuffer& LineBuffer::kv(const char* key, uint64_t v) { return ch(' ').str(key).ch('=').u64(v); }
LineBuffer& LineBuffer::kv(const char* key, const char* v) { return ch(' ').str(key).ch('=').str(v); }

}  // namespace swarmsat
