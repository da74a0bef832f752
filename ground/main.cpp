// swarmsat-ground: decode beacons and replies, sign commands, and operate a
// simulated ground station. Usage: swarmsat-ground --help.
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "firmware/core/invariant.hpp"
#include "ground/cli.hpp"

namespace swarmsat {
// The codecs' invariant handler: a broken invariant is a bug, never input.
void invariant_failed(const char* file, int line) {
  std::fprintf(stderr, "swarmsat-ground: internal error: invariant failed at %s:%d\n", file, line);
  std::abort();
}
}  // namespace swarmsat

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return swarmsat::ground::run_cli(args, {std::cin, std::cout, std::cerr, 0});
}
