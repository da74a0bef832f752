// The image's last words: a line on UART0 (QEMU's stdio) and a semihosting
// exit code from exit_codes.hpp. Used by the fault handlers, the invariant
// handler and the heap traps, none of which may rely on any object.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp_qemu {

// Writes `len` bytes and a newline, then exits with `exit_code`.
[[noreturn]] void panic(const uint8_t* line, size_t len, int exit_code);
[[noreturn]] void panic(const char* line, int exit_code);

}  // namespace swarmsat::bsp_qemu
