// hal::wire::ByteStream over a POSIX file descriptor (a socket to the simulator).
#pragma once
#include "hal/wire/link.hpp"

namespace swarmsat::host {

class FdStream final : public hal::wire::ByteStream {
 public:
  explicit FdStream(int fd) : fd_(fd) {}
  bool write_all(const uint8_t* data, size_t len) override;
  size_t read_some(uint8_t* out, size_t cap) override;

 private:
  int fd_;
};

}  // namespace swarmsat::host
