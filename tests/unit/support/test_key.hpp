// The test command key: the 32 ASCII bytes "swarmsat-test-key-not-for-flight"
// (tests/keys/test-command.key holds the same bytes as hex for the build).
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "firmware/comms/command_frame.hpp"

namespace swarmsat::test {

inline constexpr uint8_t kTestKey[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't', '-', 't', 'e',
                                       's', 't', '-', 'k', 'e', 'y', '-', 'n', 'o', 't', '-',
                                       'f', 'o', 'r', '-', 'f', 'l', 'i', 'g', 'h', 't'};
inline constexpr comms::KeyRef kTestKeyRef{kTestKey, sizeof(kTestKey)};

// A signed command frame (the encoder must accept it: a test that wants a
// malformed frame builds its bytes itself).
inline std::vector<uint8_t> sign_command(uint8_t sat, uint8_t cmd, uint32_t seq, const std::vector<uint8_t>& args,
                                         comms::KeyRef key = kTestKeyRef) {
  std::vector<uint8_t> out(comms::kCommandMaxFrameSize);
  auto r = comms::encode_command(sat, cmd, seq, args.data(), args.size(), key, out.data(), out.size());
  EXPECT_TRUE(r.ok());
  out.resize(r.value_or(0));
  return out;
}

}  // namespace swarmsat::test
