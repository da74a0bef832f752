// swarmsat-node: one satellite as a Linux process, talking to the simulator
// over an inherited socket (--fd N, as swarmsat-sim starts it) or a Unix
// socket path (--socket PATH).
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "port_host/node/node_entry.hpp"

int main(int argc, char** argv) {
  // A simulator that ends the run (or cuts the power) closes the socket: the
  // node sees a broken link and stops, instead of dying of SIGPIPE.
  ::signal(SIGPIPE, SIG_IGN);
  int fd = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--fd" && i + 1 < argc) {
      fd = std::atoi(argv[++i]);
    } else if (a == "--socket" && i + 1 < argc) {
      const char* path = argv[++i];
      fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      std::strncpy(addr.sun_path, path, sizeof(addr.sun_path) - 1);
      if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
        std::fprintf(stderr, "swarmsat-node: cannot connect to %s: %s\n", path,
                     std::strerror(errno));
        return 2;
      }
    } else {
      std::fprintf(stderr,
                   "usage: swarmsat-node --fd N | --socket PATH\n"
                   "  One satellite of a simulated swarm; normally started by swarmsat-sim.\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  if (fd < 0) {
    std::fprintf(stderr, "swarmsat-node: give --fd N or --socket PATH (see --help)\n");
    return 2;
  }
  const int rc = swarmsat::host::run_node_on_fd(fd);
  ::close(fd);
  return rc;
}
