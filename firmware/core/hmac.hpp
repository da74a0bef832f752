// HMAC-SHA-256 (RFC 2104 / FIPS 198-1) with keys of any length, truncated
// tags, and a constant-time tag comparison. Checked against RFC 4231 and, on
// the host, OpenSSL (tests/unit/test_hmac.cpp). Used by the command
// authenticator (DESIGN.md §7): tags of at least 16 bytes.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "firmware/core/sha256.hpp"

namespace swarmsat {

inline constexpr size_t kHmacSha256TagSize = kSha256DigestSize;

// Streaming HMAC. The object keeps the inner hash and the outer padded key
// (not the key itself); both are wiped by final().
class HmacSha256 {
 public:
  HmacSha256() = default;
  HmacSha256(const uint8_t* key, size_t key_len) { init(key, key_len); }

  // Keys longer than the 64-byte block are first hashed (RFC 2104 §2);
  // shorter ones are zero-padded. key may be null only when key_len is 0.
  void init(const uint8_t* key, size_t key_len);
  void update(const uint8_t* data, size_t len);
  // Writes the full 32-byte tag; init() again before the next message.
  void final(uint8_t out[kHmacSha256TagSize]);

 private:
  Sha256 inner_;
  uint8_t opad_key_[kSha256BlockSize] = {};
};

// One-shot, full 32-byte tag.
void hmac_sha256(const uint8_t* key, size_t key_len, const uint8_t* msg, size_t msg_len,
                 uint8_t out[kHmacSha256TagSize]);

// One-shot, tag truncated to its leftmost tag_len bytes (RFC 2104 §5,
// RFC 4231 test case 5). invalid_argument unless 1 <= tag_len <= 32; out is
// then untouched.
Status hmac_sha256_truncated(const uint8_t* key, size_t key_len, const uint8_t* msg,
                             size_t msg_len, uint8_t* out, size_t tag_len);

// True when a[0..n) == b[0..n). The time taken depends only on n, never on
// the contents: every byte pair is compared and the differences are OR-ed
// into one accumulator, with no branch and no early exit. A comparison that
// stopped at the first mismatching byte would let an attacker who can time
// our rejections (e.g. how soon the ack/no-ack or the receiver's return to
// listening comes) learn how many leading bytes of a forged tag are right,
// and so forge a tag one byte at a time in about 256 x 16 tries instead of
// 2^128. The accumulator is volatile so the optimiser cannot turn the loop
// back into an early-exit compare. n == 0 compares equal.
bool constant_time_equal(const uint8_t* a, const uint8_t* b, size_t n);

// Computes the tag of msg and compares its leftmost tag_len bytes with
// `tag` in constant time. False also when tag_len is not in 1..32.
bool hmac_sha256_verify(const uint8_t* key, size_t key_len, const uint8_t* msg, size_t msg_len,
                        const uint8_t* tag, size_t tag_len);

}  // namespace swarmsat
