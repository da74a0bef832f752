// The subcommands, callable from tests with their own streams. Each returns
// the process exit code (ground/error.hpp: 0 ok, 1 failure, 2 bad input).
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

namespace swarmsat::ground {

struct Streams {
  std::istream& in;
  std::ostream& out;
  std::ostream& err;
  int stdin_fd = 0;  // station reads operator lines from it without blocking
};

int run_cli(const std::vector<std::string>& args, Streams io);  // args without argv[0]
std::string usage();

}  // namespace swarmsat::ground
