// A property that must hold for every input. On violation it names itself and
// traps, so libFuzzer records the input as a crash. Always on (no NDEBUG).
#pragma once
#include <cstdio>

#define FUZZ_CHECK(cond)                                                           \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::fprintf(stderr, "fuzz: check failed at %s:%d: %s\n", __FILE__, __LINE__, \
                   #cond);                                                         \
      __builtin_trap();                                                            \
    }                                                                              \
  } while (0)
