#include "firmware/comms/command_frame.hpp"

#include "firmware/core/hmac.hpp"

namespace swarmsat::comms {
namespace {

void put_be32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}
uint32_t get_be32(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}
bool key_ok(KeyRef key) { return key.data != nullptr && key.len >= kCommandMinKeySize; }

constexpr uint8_t kAckLabel[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't',
                                 ' ', 'a', 'c', 'k', ' ', 'v', '1'};

void wipe(uint8_t* p, size_t n) {
  volatile uint8_t* v = p;
  for (size_t i = 0; i < n; ++i) v[i] = 0;
}

}  // namespace

const char* to_string(FrameError e) {
  switch (e) {
    case FrameError::none: return "none";
    case FrameError::too_short: return "too_short";
    case FrameError::too_long: return "too_long";
    case FrameError::args_over_limit: return "args_over_limit";
    case FrameError::args_exceed_frame: return "args_exceed_frame";
    case FrameError::trailing_bytes: return "trailing_bytes";
  }
  return "unknown";
}

FrameError check_command_frame(const uint8_t* bytes, size_t len) {
  if (bytes == nullptr || len < kCommandMinFrameSize) return FrameError::too_short;
  if (len > kCommandMaxFrameSize) return FrameError::too_long;
  const size_t n = bytes[6];
  if (n > kCommandMaxArgs) return FrameError::args_over_limit;
  const size_t want = kCommandMinFrameSize + n;
  if (want > len) return FrameError::args_exceed_frame;
  if (want < len) return FrameError::trailing_bytes;
  return FrameError::none;
}

Result<CommandFrame> parse_command(const uint8_t* bytes, size_t len, FrameError* why) {
  const FrameError e = check_command_frame(bytes, len);
  if (why != nullptr) *why = e;
  switch (e) {
    case FrameError::none: break;
    case FrameError::args_over_limit:
    case FrameError::args_exceed_frame: return Status::overflow;
    default: return Status::invalid_argument;
  }
  CommandFrame f;
  f.satellite_id = bytes[0];
  f.command_id = bytes[1];
  f.sequence = get_be32(bytes + 2);
  f.arg_len = bytes[6];
  for (size_t i = 0; i < f.arg_len; ++i) f.args[i] = bytes[kCommandHeaderSize + i];
  for (size_t i = 0; i < kCommandTagSize; ++i)
    f.tag[i] = bytes[kCommandHeaderSize + f.arg_len + i];
  return f;
}

Result<size_t> encode_command(uint8_t satellite_id, uint8_t command_id, uint32_t sequence,
                              const uint8_t* args, size_t arg_len, KeyRef key, uint8_t* out,
                              size_t cap) {
  if (arg_len > kCommandMaxArgs || (arg_len > 0 && args == nullptr) || !key_ok(key))
    return Status::invalid_argument;
  const size_t total = kCommandMinFrameSize + arg_len;
  if (out == nullptr || cap < total) return Status::overflow;
  uint8_t frame[kCommandMaxFrameSize];
  frame[0] = satellite_id;
  frame[1] = command_id;
  put_be32(frame + 2, sequence);
  frame[6] = static_cast<uint8_t>(arg_len);
  for (size_t i = 0; i < arg_len; ++i) frame[kCommandHeaderSize + i] = args[i];
  const size_t signed_len = kCommandHeaderSize + arg_len;
  const Status s = hmac_sha256_truncated(key.data, key.len, frame, signed_len,
                                         frame + signed_len, kCommandTagSize);
  if (s != Status::ok) return s;
  for (size_t i = 0; i < total; ++i) out[i] = frame[i];
  return total;
}

void derive_ack_key(KeyRef key, uint8_t out[32]) {
  hmac_sha256(key.data, key.len, kAckLabel, sizeof(kAckLabel), out);
}

Result<size_t> encode_reply(const AckFrame& ack, const uint8_t* data, size_t n, KeyRef key,
                            uint8_t* out, size_t cap) {
  if (n > kReplyMaxData || (n > 0 && data == nullptr) || !key_ok(key))
    return Status::invalid_argument;
  const size_t total = kReplyMinSize + n;
  if (out == nullptr || cap < total) return Status::overflow;
  uint8_t frame[kReplyMaxSize];
  frame[0] = ack.satellite_id;
  frame[1] = ack.command_id;
  put_be32(frame + 2, ack.sequence);
  frame[6] = ack.result;
  for (size_t i = 0; i < n; ++i) frame[kReplyHeaderSize + i] = data[i];
  const size_t signed_len = kReplyHeaderSize + n;
  uint8_t ack_key[kHmacSha256TagSize];
  derive_ack_key(key, ack_key);
  const Status s = hmac_sha256_truncated(ack_key, sizeof(ack_key), frame, signed_len,
                                         frame + signed_len, kCommandTagSize);
  wipe(ack_key, sizeof(ack_key));
  if (s != Status::ok) return s;
  for (size_t i = 0; i < total; ++i) out[i] = frame[i];
  return total;
}

Result<ReplyFrame> verify_reply(const uint8_t* bytes, size_t len, KeyRef key) {
  if (bytes == nullptr || len < kReplyMinSize || len > kReplyMaxSize || !key_ok(key))
    return Status::invalid_argument;
  const size_t signed_len = len - kCommandTagSize;
  uint8_t ack_key[kHmacSha256TagSize];
  derive_ack_key(key, ack_key);
  const bool good = hmac_sha256_verify(ack_key, sizeof(ack_key), bytes, signed_len,
                                       bytes + signed_len, kCommandTagSize);
  wipe(ack_key, sizeof(ack_key));
  if (!good) return Status::crc_error;
  ReplyFrame r;
  r.ack.satellite_id = bytes[0];
  r.ack.command_id = bytes[1];
  r.ack.sequence = get_be32(bytes + 2);
  r.ack.result = bytes[6];
  r.data_len = static_cast<uint8_t>(signed_len - kReplyHeaderSize);
  for (size_t i = 0; i < r.data_len; ++i) r.data[i] = bytes[kReplyHeaderSize + i];
  return r;
}

Result<size_t> encode_ack(const AckFrame& ack, KeyRef key, uint8_t* out, size_t cap) {
  return encode_reply(ack, nullptr, 0, key, out, cap);
}

Result<AckFrame> verify_ack(const uint8_t* bytes, size_t len, KeyRef key) {
  if (bytes == nullptr || len != kAckSize || !key_ok(key)) return Status::invalid_argument;
  const Result<ReplyFrame> r = verify_reply(bytes, len, key);
  if (!r.ok()) return r.status();
  return r.value().ack;
}

}  // namespace swarmsat::comms
