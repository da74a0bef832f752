// There is no heap (DESIGN.md §3). These definitions replace newlib's, so
// anything that still allocates reaches a trap instead of a silent _sbrk
// into memory the linker never reserved. --gc-sections drops them when
// nothing calls them, and check_symbols.cmake fails the build if any of them
// (or printf, __assert_func, ...) is linked at all: the trap is the backstop
// for a build with the check switched off.
#include <cstddef>

#include "bsp_qemu/exit_codes.hpp"
#include "bsp_qemu/panic.hpp"

struct _reent;

namespace {
[[noreturn]] void trap(const char* line) {
  swarmsat::bsp_qemu::panic(line, swarmsat::bsp_qemu::kExitInvariant);
}
}  // namespace

extern "C" {

void* malloc(size_t) { trap("HEAP malloc"); }
void* calloc(size_t, size_t) { trap("HEAP calloc"); }
void* realloc(void*, size_t) { trap("HEAP realloc"); }
void free(void*) { trap("HEAP free"); }
void* _malloc_r(_reent*, size_t) { trap("HEAP _malloc_r"); }
void* _calloc_r(_reent*, size_t, size_t) { trap("HEAP _calloc_r"); }
void* _realloc_r(_reent*, void*, size_t) { trap("HEAP _realloc_r"); }
void _free_r(_reent*, void*) { trap("HEAP _free_r"); }
void* _sbrk(ptrdiff_t) { trap("HEAP _sbrk"); }

// A call through a pure virtual slot (an object used during construction or
// after its lifetime) is a broken invariant; libstdc++'s version would pull
// in std::terminate and abort's signal machinery.
void __cxa_pure_virtual() { trap("INVARIANT pure virtual call"); }
void abort() { trap("INVARIANT abort"); }

}  // extern "C"
