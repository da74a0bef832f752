// Replies from a satellite: the signed acknowledgement of a command
// (docs/formats/commands.md), verified with the ack key derived from the
// command key.
#pragma once
#include "ground/bytes.hpp"
#include "ground/decode.hpp"
#include "ground/key_file.hpp"

namespace swarmsat::ground {

// The reply's fields (kind "reply", tag_ok true), or null JSON when the
// bytes are not a reply whose tag verifies with `key`. Never throws.
Json decode_reply_json(const Bytes& b, const Key& key);

// "executed", "refused", "armed", or the number.
std::string reply_result_name(uint8_t result);

}  // namespace swarmsat::ground
