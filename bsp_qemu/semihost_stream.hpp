// The simulator bus under QEMU: a hal::wire::ByteStream over two named pipes
// that the simulator creates, opened on the host through semihosting.
//   <prefix>.g2s  guest -> simulator (we write)
//   <prefix>.s2g  simulator -> guest (we read)
// Semihosting file I/O runs at ~10 MB/s each way and is lock-step (the core
// stops while the host reads or writes), where QEMU's CMSDK UART takes only
// ~8 KB/s from the host (toolchain-facts §4).
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/wire/link.hpp"

namespace swarmsat::bsp_qemu {

class SemihostFifoStream final : public hal::wire::ByteStream {
 public:
  static constexpr size_t kMaxPrefix = 400;  // paths of CI build trees get long

  SemihostFifoStream() = default;
  SemihostFifoStream(const SemihostFifoStream&) = delete;
  SemihostFifoStream& operator=(const SemihostFifoStream&) = delete;

  // Opens <prefix>.g2s for writing FIRST, then <prefix>.s2g for reading: each
  // open of a FIFO blocks on the host until the other end opens it, so both
  // sides must take them in this order. False if either fails (nothing stays
  // open then).
  bool open(const char* prefix);
  void close();
  bool is_open() const { return tx_ >= 0 && rx_ >= 0; }

  bool write_all(const uint8_t* data, size_t len) override;
  // Blocks (on the host) until at least one byte arrives; 0 on end of file
  // (the simulator closed its end) or a persistent error.
  size_t read_some(uint8_t* out, size_t cap) override;

  uint32_t write_calls() const { return write_calls_; }
  uint32_t read_calls() const { return read_calls_; }

 private:
  int tx_ = -1;
  int rx_ = -1;
  uint32_t write_calls_ = 0;
  uint32_t read_calls_ = 0;
};

}  // namespace swarmsat::bsp_qemu
