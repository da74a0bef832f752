// The uplink command frame and the signed acknowledgement (issue 4 item 5,
// DESIGN.md §7). Pure codecs: no state, no allocation. Layout, byte by byte:
// docs/formats/commands.md. Tests: tests/unit/test_command_frame.cpp.
//
// Command frame (7 + n + 16 bytes, n <= 64; multi-byte fields big-endian, the
// beacon's byte order):
//   0      satellite id
//   1      command id
//   2..5   sequence number (u32 BE), must exceed the last accepted one
//   6      argument length n
//   7..    n argument bytes
//   7+n..  tag: HMAC-SHA-256(key, bytes 0 .. 7+n-1), leftmost 16 bytes
//
// Reply frame (7 + n + 16 bytes, n <= 64): satellite id, command id, accepted
// sequence (u32 BE), result code, n data bytes, tag = leftmost 16 bytes of
// HMAC-SHA-256(ack_key, every byte before the tag), where ack_key =
// HMAC-SHA-256(key, "swarmsat ack v1"), so that a reply can never be passed
// off as a command signed with the same key. n is implied by the frame length
// (the tag is always the last 16 bytes). A reply without data is the 23-byte
// ack.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"

namespace swarmsat::comms {

inline constexpr size_t kCommandHeaderSize = 7;
inline constexpr size_t kCommandMaxArgs = 64;
inline constexpr size_t kCommandTagSize = 16;
inline constexpr size_t kCommandMinFrameSize = kCommandHeaderSize + kCommandTagSize;  // 23
inline constexpr size_t kCommandMaxFrameSize = kCommandMinFrameSize + kCommandMaxArgs;  // 87
inline constexpr size_t kAckSize = 7 + kCommandTagSize;                                  // 23
inline constexpr size_t kReplyHeaderSize = 7;
inline constexpr size_t kReplyMaxData = 64;
inline constexpr size_t kReplyMinSize = kAckSize;                                         // 23
inline constexpr size_t kReplyMaxSize = kReplyMinSize + kReplyMaxData;                    // 87
// Keys shorter than this are refused by encode/verify (DESIGN.md §7: the tag
// is only as strong as the key).
inline constexpr size_t kCommandMinKeySize = 16;

// A reference to key bytes owned elsewhere (the build-time key, a test key).
struct KeyRef {
  const uint8_t* data = nullptr;
  size_t len = 0;
};

struct CommandFrame {
  uint8_t satellite_id = 0;
  uint8_t command_id = 0;
  uint32_t sequence = 0;
  uint8_t arg_len = 0;
  uint8_t args[kCommandMaxArgs] = {};
  uint8_t tag[kCommandTagSize] = {};
};

// Why a byte string is not a command frame (before any authentication).
enum class FrameError : uint8_t {
  none = 0,
  too_short,          // fewer than 23 bytes: no room for header and tag
  too_long,           // more than 87 bytes: longer than any frame
  args_over_limit,    // argument length field > 64
  args_exceed_frame,  // argument length field claims more bytes than the frame has
  trailing_bytes,     // bytes left over after the tag
};
const char* to_string(FrameError e);

// The structural check alone, with its distinct reason.
FrameError check_command_frame(const uint8_t* bytes, size_t len);

// Splits a frame into its fields. Does NOT verify the tag (the authenticator
// does). Status on failure: invalid_argument for a frame whose overall length
// is wrong (too_short, too_long, trailing_bytes), overflow for an argument
// length that does not fit (args_over_limit, args_exceed_frame); `why`, when
// given, receives the exact reason.
Result<CommandFrame> parse_command(const uint8_t* bytes, size_t len, FrameError* why = nullptr);

// Builds and signs a frame into out[0..cap). Returns the frame length, or
// invalid_argument (arg_len > 64, args null with arg_len > 0, key shorter
// than 16 bytes) or overflow (cap too small); out is untouched on failure.
Result<size_t> encode_command(uint8_t satellite_id, uint8_t command_id, uint32_t sequence,
                              const uint8_t* args, size_t arg_len, KeyRef key, uint8_t* out,
                              size_t cap);

// The number of bytes the tag covers: everything before it.
constexpr size_t command_signed_length(uint8_t arg_len) { return kCommandHeaderSize + arg_len; }

// --------------------------------------------------------------------- acks

// Result codes carried by an ack or reply.
enum class AckResult : uint8_t {
  executed = 0,  // the command was accepted and acted on
  refused = 1,   // accepted (sequence consumed) but the action was refused,
                 // e.g. a mode transition not allowed or a stale reboot confirm
  armed = 2,     // reboot armed; send the confirm
};

struct AckFrame {
  uint8_t satellite_id = 0;
  uint8_t command_id = 0;
  uint32_t sequence = 0;  // the accepted command's sequence
  uint8_t result = 0;     // an AckResult
};

// Derives the ack key: HMAC-SHA-256(key, "swarmsat ack v1"), 32 bytes.
void derive_ack_key(KeyRef key, uint8_t out[32]);

// Writes the 23-byte signed ack (a reply without data). invalid_argument for
// a key shorter than 16 bytes, overflow when cap < 23.
Result<size_t> encode_ack(const AckFrame& ack, KeyRef key, uint8_t* out, size_t cap);

// Checks length (exactly 23) and tag (constant time). invalid_argument for a
// wrong length or short key, crc_error for a tag that does not match.
Result<AckFrame> verify_ack(const uint8_t* bytes, size_t len, KeyRef key);

// -------------------------------------------------------------------- replies

// A reply: the ack fields plus what the command returns (a telemetry
// snapshot), 0..64 bytes.
struct ReplyFrame {
  AckFrame ack;
  uint8_t data_len = 0;
  uint8_t data[kReplyMaxData] = {};
};

// Writes the signed reply, 23 + n bytes; n == 0 gives exactly encode_ack's
// bytes. invalid_argument for n > 64, data null with n > 0, or a key shorter
// than 16 bytes; overflow when cap < 23 + n. out is untouched on failure.
Result<size_t> encode_reply(const AckFrame& ack, const uint8_t* data, size_t n, KeyRef key,
                            uint8_t* out, size_t cap);

// Checks length (23..87) and tag (constant time); the data is everything
// between byte 7 and the tag. invalid_argument for a wrong length or short
// key, crc_error for a tag that does not match.
Result<ReplyFrame> verify_reply(const uint8_t* bytes, size_t len, KeyRef key);

}  // namespace swarmsat::comms
