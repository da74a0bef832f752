// One satellite as a host process or thread: the App over the simulator bus.
// This header names no firmware type, so the simulator can start nodes as
// threads without knowing anything of the flight software.
#pragma once

namespace swarmsat::host {

// Runs a node on a connected socket until the simulator ends the run or the
// link breaks. Returns the node's exit code (0: self-test passed and the
// boot record was written cleanly). Does not close fd.
int run_node_on_fd(int fd);

}  // namespace swarmsat::host
