// The test command key: the 32 ASCII bytes "swarmsat-test-key-not-for-flight"
// (tests/keys/test-command.key holds the same bytes as hex for the build).
#pragma once
#include <cstdint>

#include "firmware/comms/command_frame.hpp"

namespace swarmsat::test {

inline constexpr uint8_t kTestKey[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't', '-', 't', 'e',
                                       's', 't', '-', 'k', 'e', 'y', '-', 'n', 'o', 't', '-',
                                       'f', 'o', 'r', '-', 'f', 'l', 'i', 'g', 'h', 't'};
inline constexpr comms::KeyRef kTestKeyRef{kTestKey, sizeof(kTestKey)};

}  // namespace swarmsat::test
