#include "firmware/comms/frame_tag.hpp"

#include "firmware/core/hmac.hpp"
#include "firmware/core/sha256.hpp"

namespace swarmsat::comms {

Status derive_frame_key(KeyRef master, const uint8_t* label, size_t label_len, uint8_t out[kDerivedKeySize]) {
  static_assert(kDerivedKeySize == kHmacSha256TagSize);
  if (!frame_key_ok(master) || (label == nullptr && label_len > 0)) {
    secure_zero(out, kDerivedKeySize);
    return Status::invalid_argument;
  }
  hmac_sha256(master.data, master.len, label, label_len, out);
  return Status::ok;
}

Status append_frame_tag(KeyRef key, uint8_t* frame, size_t signed_len) {
  if (!frame_key_ok(key) || frame == nullptr) return Status::invalid_argument;
  return hmac_sha256_truncated(key.data, key.len, frame, signed_len, frame + signed_len, kFrameTagSize);
}

bool frame_tag_ok(KeyRef key, const uint8_t* frame, size_t len) {
  if (!frame_key_ok(key) || frame == nullptr || len < kFrameTagSize) return false;
  const size_t signed_len = len - kFrameTagSize;
  return hmac_sha256_verify(key.data, key.len, frame, signed_len, frame + signed_len, kFrameTagSize);
}

}  // namespace swarmsat::comms
