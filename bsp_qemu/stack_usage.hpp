// Stack high-water mark. Reset_Handler paints the whole stack reserve with a
// pattern before any code uses it; the deepest word that no longer holds the
// pattern tells how much stack the run has needed so far. Printed at the end
// of every mode so the 16 KiB reserve can be checked against real use.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp_qemu {

inline constexpr uint32_t kStackPaint = 0xA5A5A5A5u;  // also in Reset_Handler's asm

size_t stack_reserve_bytes();
size_t stack_used_bytes();

}  // namespace swarmsat::bsp_qemu
