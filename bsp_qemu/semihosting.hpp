// ARM semihosting: the debugger (here QEMU with
// -semihosting-config enable=on,target=native) services BKPT 0xAB with host
// file I/O, the command line and the process exit code.
//
// Only what the image uses. Every call blocks the core until the host has
// answered, and costs no guest time; there is no semihosting on the flight
// board (BKPT without a debugger faults), so nothing in firmware/ uses this.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp_qemu::semihost {

enum class Op : uint32_t {
  open = 0x01,
  close = 0x02,
  write = 0x05,
  read = 0x06,
  get_cmdline = 0x15,
  exit_extended = 0x20,
};

// fopen()-style mode numbers of SYS_OPEN.
inline constexpr uint32_t kModeReadBinary = 1;   // "rb"
inline constexpr uint32_t kModeWriteBinary = 5;  // "wb"

// Returns a host handle, or -1.
int open(const char* path, uint32_t mode);
bool close(int handle);
// Returns how many bytes the host took (0..len), or -1 on error. One call.
int32_t write(int handle, const void* data, size_t len);
// Returns how many bytes arrived (0 means end of file), or -1 on error. One
// call; on a pipe the host read() may return fewer than len bytes.
int32_t read(int handle, void* out, size_t len);
// The whole command line ("<kernel path> <-append text>"), NUL-terminated.
bool get_cmdline(char* out, size_t cap);
// QEMU exits with `code` (0..255).
[[noreturn]] void exit(int code);

}  // namespace swarmsat::bsp_qemu::semihost
