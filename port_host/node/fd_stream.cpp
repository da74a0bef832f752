#include "port_host/node/fd_stream.hpp"

#include <unistd.h>

#include <cerrno>

namespace swarmsat::host {

bool FdStream::write_all(const uint8_t* data, size_t len) {
  while (len > 0) {
    const ssize_t n = ::write(fd_, data, len);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    len -= static_cast<size_t>(n);
  }
  return true;
}

size_t FdStream::read_some(uint8_t* out, size_t cap) {
  while (true) {
    const ssize_t n = ::read(fd_, out, cap);
    if (n < 0 && errno == EINTR) continue;
    return n > 0 ? static_cast<size_t>(n) : 0;
  }
}

}  // namespace swarmsat::host
