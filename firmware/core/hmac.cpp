// HMAC per RFC 2104 §2: H((K0 ^ opad) || H((K0 ^ ipad) || text)).
#include "firmware/core/hmac.hpp"

namespace swarmsat {
namespace {
constexpr uint8_t kIpad = 0x36;
constexpr uint8_t kOpad = 0x5c;
}  // namespace

void HmacSha256::init(const uint8_t* key, size_t key_len) {
  uint8_t k0[kSha256BlockSize] = {};
  if (key_len > kSha256BlockSize) {
    sha256(key, key_len, k0);  // the remaining 32 bytes stay zero
  } else {
    for (size_t i = 0; i < key_len; ++i) k0[i] = key[i];
  }
  uint8_t ipad_key[kSha256BlockSize];
  for (size_t i = 0; i < kSha256BlockSize; ++i) {
    ipad_key[i] = static_cast<uint8_t>(k0[i] ^ kIpad);
    opad_key_[i] = static_cast<uint8_t>(k0[i] ^ kOpad);
  }
  inner_.init();
  inner_.update(ipad_key, sizeof(ipad_key));
  secure_zero(k0, sizeof(k0));
  secure_zero(ipad_key, sizeof(ipad_key));
}

void HmacSha256::update(const uint8_t* data, size_t len) { inner_.update(data, len); }

void HmacSha256::final(uint8_t out[kHmacSha256TagSize]) {
  uint8_t inner_digest[kSha256DigestSize];
  inner_.final(inner_digest);
  Sha256 outer;
  outer.update(opad_key_, sizeof(opad_key_));
  outer.update(inner_digest, sizeof(inner_digest));
  outer.final(out);
  secure_zero(inner_digest, sizeof(inner_digest));
  secure_zero(opad_key_, sizeof(opad_key_));
}

void hmac_sha256(const uint8_t* key, size_t key_len, const uint8_t* msg, size_t msg_len,
                 uint8_t out[kHmacSha256TagSize]) {
  HmacSha256 h(key, key_len);
  h.update(msg, msg_len);
  h.final(out);
}

Status hmac_sha256_truncated(const uint8_t* key, size_t key_len, const uint8_t* msg,
                             size_t msg_len, uint8_t* out, size_t tag_len) {
  if (tag_len == 0 || tag_len > kHmacSha256TagSize) return Status::invalid_argument;
  uint8_t full[kHmacSha256TagSize];
  hmac_sha256(key, key_len, msg, msg_len, full);
  for (size_t i = 0; i < tag_len; ++i) out[i] = full[i];
  secure_zero(full, sizeof(full));
  return Status::ok;
}

bool constant_time_equal(const uint8_t* a, const uint8_t* b, size_t n) {
  volatile uint8_t diff = 0;
  for (size_t i = 0; i < n; ++i) diff = static_cast<uint8_t>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

bool hmac_sha256_verify(const uint8_t* key, size_t key_len, const uint8_t* msg, size_t msg_len,
                        const uint8_t* tag, size_t tag_len) {
  if (tag_len == 0 || tag_len > kHmacSha256TagSize) return false;
  uint8_t full[kHmacSha256TagSize];
  hmac_sha256(key, key_len, msg, msg_len, full);
  const bool same = constant_time_equal(full, tag, tag_len);
  secure_zero(full, sizeof(full));
  return same;
}

}  // namespace swarmsat
