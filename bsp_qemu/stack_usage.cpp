#include "bsp_qemu/stack_usage.hpp"

extern "C" uint32_t __stack_bottom[];  // linker/mps2_an386.ld
extern "C" uint32_t __stack_top[];

namespace swarmsat::bsp_qemu {

size_t stack_reserve_bytes() {
  return static_cast<size_t>(reinterpret_cast<uintptr_t>(__stack_top) -
                             reinterpret_cast<uintptr_t>(__stack_bottom));
}

size_t stack_used_bytes() {
  const volatile uint32_t* p = __stack_bottom;
  const volatile uint32_t* const top = __stack_top;
  while (p < top && *p == kStackPaint) ++p;
  return static_cast<size_t>(reinterpret_cast<uintptr_t>(top) - reinterpret_cast<uintptr_t>(p));
}

}  // namespace swarmsat::bsp_qemu
