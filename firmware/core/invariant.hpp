// Broken invariants (never hardware faults or bad input, which are values).
// Each target defines the handler when it composes its board: the board
// resets or records the fault, the host aborts, QEMU exits non-zero.
#pragma once

namespace swarmsat {
[[noreturn]] void invariant_failed(const char* file, int line);
}  // namespace swarmsat

#define SWARMSAT_INVARIANT(cond)                                  \
  do {                                                            \
    if (!(cond)) ::swarmsat::invariant_failed(__FILE__, __LINE__); \
  } while (0)
