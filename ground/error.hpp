// Errors of the ground tool, by who must act: the operator (bad input: a
// typo, a corrupt file; exit 2) or the environment (I/O, the simulator
// going away; exit 1). The tool is host code, so these are exceptions.
#pragma once
#include <stdexcept>
#include <string>

namespace swarmsat::ground {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // I/O, connection, an action that could not be done
inline constexpr int kExitBadInput =
    2;  // usage, unreadable or corrupt input, out-of-bounds command
inline constexpr int kExitPartial = 3;  // downlink: part of the range still missing

// Something the operator gave us is wrong; the message names it.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The environment failed us (a write, a lock, a socket).
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace swarmsat::ground
