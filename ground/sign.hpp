// Signing: the next sequence number from the sequence file (persisted
// first), then comms::encode_command with the key.
#pragma once
#include <optional>
#include <string>

#include "ground/bytes.hpp"
#include "ground/command_spec.hpp"
#include "ground/key_file.hpp"

namespace swarmsat::ground {

struct SignedFrame {
  Bytes bytes;
  uint32_t sequence = 0;
};

// Takes the sequence (take_sequence: written back before this returns) and
// builds the frame. Throws InputError / IoError; the number is used up even
// if the caller then fails to send the frame (gaps are harmless, reuse is not).
SignedFrame sign_command(uint8_t satellite_id, const CommandRequest& cmd, const Key& key,
                         const std::string& seq_file, std::optional<uint32_t> seq = std::nullopt);

}  // namespace swarmsat::ground
