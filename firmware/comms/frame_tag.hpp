// The signed-frame tag, in one place: a key derived from a master key by a
// label, a truncated HMAC-SHA-256 tag appended after the bytes it covers, and
// its constant-time check (DESIGN.md §7: HMAC-SHA-256, at least 16 bytes,
// over header and payload). Written for the crosslink frames
// (firmware/comms/crosslink_frame); the command, reply and downlink-ack codecs
// (command_frame.cpp, command_auth.cpp, downlink_frame.cpp) do the same three
// steps inline and could call these instead, byte for byte the same tags.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/comms/command_frame.hpp"
#include "firmware/core/result.hpp"

namespace swarmsat::comms {

// Every signed frame's tag: the leftmost 16 bytes of the HMAC.
inline constexpr size_t kFrameTagSize = kCommandTagSize;
// A key shorter than this signs nothing and verifies nothing.
inline constexpr size_t kFrameMinKeySize = kCommandMinKeySize;
inline constexpr size_t kDerivedKeySize = 32;

constexpr bool frame_key_ok(KeyRef key) { return key.data != nullptr && key.len >= kFrameMinKeySize; }

// out = HMAC-SHA-256(master, label), the full 32 bytes. invalid_argument (out
// zeroed) for a master key shorter than kFrameMinKeySize: a derived key is
// always 32 bytes long, so a short master would otherwise pass every later
// key-length check unnoticed.
Status derive_frame_key(KeyRef master, const uint8_t* label, size_t label_len, uint8_t out[kDerivedKeySize]);

// Writes the tag of frame[0 .. signed_len) at frame + signed_len (the caller
// has room for kFrameTagSize more bytes). invalid_argument for a short key.
Status append_frame_tag(KeyRef key, uint8_t* frame, size_t signed_len);

// True when the last kFrameTagSize bytes of frame[0 .. len) are the tag of
// the bytes before them, compared in constant time. False for a short key or
// a frame shorter than a tag.
bool frame_tag_ok(KeyRef key, const uint8_t* frame, size_t len);

}  // namespace swarmsat::comms
