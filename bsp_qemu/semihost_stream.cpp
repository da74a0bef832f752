#include "bsp_qemu/semihost_stream.hpp"

#include "bsp_qemu/semihosting.hpp"

namespace swarmsat::bsp_qemu {
namespace {

// "<prefix><suffix>" into out; false if it does not fit.
bool join(char* out, size_t cap, const char* prefix, const char* suffix) {
  size_t n = 0;
  for (const char* p = prefix; *p; ++p) {
    if (n + 1 >= cap) return false;
    out[n++] = *p;
  }
  for (const char* p = suffix; *p; ++p) {
    if (n + 1 >= cap) return false;
    out[n++] = *p;
  }
  out[n] = 0;
  return true;
}

// A failed host call may be an interrupted system call; a few retries cost
// nothing, and a real error persists.
constexpr int kErrorRetries = 4;

}  // namespace

bool SemihostFifoStream::open(const char* prefix) {
  close();
  if (!prefix || !*prefix) return false;
  char path[kMaxPrefix + 8];
  if (!join(path, sizeof(path), prefix, ".g2s")) return false;
  tx_ = semihost::open(path, semihost::kModeWriteBinary);
  if (tx_ < 0) return false;
  if (!join(path, sizeof(path), prefix, ".s2g")) {
    close();
    return false;
  }
  rx_ = semihost::open(path, semihost::kModeReadBinary);
  if (rx_ < 0) {
    close();
    return false;
  }
  return true;
}

void SemihostFifoStream::close() {
  if (tx_ >= 0) semihost::close(tx_);
  if (rx_ >= 0) semihost::close(rx_);
  tx_ = rx_ = -1;
}

bool SemihostFifoStream::write_all(const uint8_t* data, size_t len) {
  if (tx_ < 0) return false;
  int errors = 0;
  // Bounded: every pass either moves at least one byte or counts an error.
  while (len > 0) {
    ++write_calls_;
    const int32_t n = semihost::write(tx_, data, len);
    if (n <= 0) {
      if (++errors > kErrorRetries) return false;
      continue;
    }
    errors = 0;
    data += n;
    len -= static_cast<size_t>(n);
  }
  return true;
}

size_t SemihostFifoStream::read_some(uint8_t* out, size_t cap) {
  if (rx_ < 0 || cap == 0) return 0;
  for (int attempt = 0; attempt <= kErrorRetries; ++attempt) {
    ++read_calls_;
    const int32_t n = semihost::read(rx_, out, cap);
    if (n > 0) return static_cast<size_t>(n);  // a pipe may deliver less than cap
    if (n == 0) return 0;                       // end of file: the writer closed
  }
  return 0;
}

}  // namespace swarmsat::bsp_qemu
