// SHA-256 (FIPS 180-4 §6.2), written from the standard: streaming
// init/update/final and a one-shot helper. No heap, no tables beyond the 64
// round constants, usable on the board and on the host. Checked against the
// FIPS/NIST vectors and, on the host, against OpenSSL (tests/unit/test_sha256.cpp).
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat {

inline constexpr size_t kSha256DigestSize = 32;
inline constexpr size_t kSha256BlockSize = 64;

class Sha256 {
 public:
  Sha256() { init(); }

  // Starts a new message (also valid after final()).
  void init();
  // Appends len bytes; data may be null only when len is 0. Messages up to
  // 2^61 - 1 bytes (the standard's 2^64 - 1 bits) hash correctly.
  void update(const uint8_t* data, size_t len);
  // Pads, writes the 32-byte digest and wipes the state; call init() before
  // hashing another message with this object.
  void final(uint8_t out[kSha256DigestSize]);

 private:
  void compress(const uint8_t block[kSha256BlockSize]);

  uint32_t h_[8];
  uint8_t buf_[kSha256BlockSize];
  size_t buf_len_;
  uint64_t total_len_;  // bytes
};

// One-shot: out = SHA-256(data[0..len)).
void sha256(const uint8_t* data, size_t len, uint8_t out[kSha256DigestSize]);

// Overwrites n bytes in a way the optimiser may not drop (key material,
// intermediate hashes).
void secure_zero(void* p, size_t n);

}  // namespace swarmsat
