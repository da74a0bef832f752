// The ground-command key (DESIGN.md §7), provisioned at build time from a
// file outside the repository: cmake/command_key.cmake turns
// SWARMSAT_COMMAND_KEY_FILE into ${CMAKE_BINARY_DIR}/generated/command_key.cpp,
// which defines these two functions. Without the option, host and QEMU builds
// get the test key tests/keys/test-command.key; a samd51 flight build refuses
// to configure unless SWARMSAT_ALLOW_TEST_KEY=ON. How an operator provisions
// a key: docs/formats/commands.md ("Keys").
#pragma once
#include "firmware/comms/command_frame.hpp"

namespace swarmsat::app {

// The build's key: 16..64 bytes, in flash for the life of the program.
comms::KeyRef command_key();

// True when the build's key is the public test key (the firmware says so on
// its console at boot: a satellite must never fly with it).
bool command_key_is_test_key();

}  // namespace swarmsat::app
