#include "bsp_qemu/semihosting.hpp"

namespace swarmsat::bsp_qemu::semihost {
namespace {

// r0 = operation, r1 = parameter block; the result comes back in r0. The
// "memory" clobber: the host reads and writes guest memory behind our back.
int32_t call(Op op, const void* block) {
  register uint32_t r0 asm("r0") = static_cast<uint32_t>(op);
  register const void* r1 asm("r1") = block;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<int32_t>(r0);
}

size_t length(const char* s) {
  size_t n = 0;
  while (s[n]) ++n;
  return n;
}

}  // namespace

int open(const char* path, uint32_t mode) {
  const uint32_t block[3] = {reinterpret_cast<uint32_t>(path), mode,
                             static_cast<uint32_t>(length(path))};
  return call(Op::open, block);
}

bool close(int handle) {
  const uint32_t block[1] = {static_cast<uint32_t>(handle)};
  return call(Op::close, block) == 0;
}

// SYS_WRITE and SYS_READ answer with the number of bytes NOT transferred.
int32_t write(int handle, const void* data, size_t len) {
  const uint32_t block[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(data),
                             static_cast<uint32_t>(len)};
  const int32_t left = call(Op::write, block);
  if (left < 0 || static_cast<size_t>(left) > len) return -1;
  return static_cast<int32_t>(len - static_cast<size_t>(left));
}

int32_t read(int handle, void* out, size_t len) {
  const uint32_t block[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(out),
                             static_cast<uint32_t>(len)};
  const int32_t left = call(Op::read, block);
  if (left < 0 || static_cast<size_t>(left) > len) return -1;
  return static_cast<int32_t>(len - static_cast<size_t>(left));
}

bool get_cmdline(char* out, size_t cap) {
  if (cap == 0) return false;
  // The host writes the length it used back into the block.
  uint32_t block[2] = {reinterpret_cast<uint32_t>(out), static_cast<uint32_t>(cap)};
  if (call(Op::get_cmdline, block) != 0 || block[1] >= cap) {
    out[0] = 0;
    return false;
  }
  out[block[1]] = 0;
  return true;
}

void exit(int code) {
  constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;
  const uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<uint32_t>(code)};
  call(Op::exit_extended, block);
  // Only reached without a semihosting host: stop here rather than run on.
  for (;;) asm volatile("wfi");
}

}  // namespace swarmsat::bsp_qemu::semihost
