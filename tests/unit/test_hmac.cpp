// firmware/core/hmac: RFC 4231 test cases 1-7, truncation, constant-time
// comparison, streaming, and (host, when OpenSSL was found at configure
// time) agreement with OpenSSL on 1000 random keys and messages.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "support/hex.hpp"

#include "firmware/core/hmac.hpp"

#if SWARMSAT_HAVE_OPENSSL
#include <openssl/evp.h>
#include <openssl/hmac.h>
#endif

namespace {

using swarmsat::kHmacSha256TagSize;
using swarmsat::Status;

using swarmsat::test::hex;

std::vector<uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }
std::vector<uint8_t> repeat(uint8_t b, size_t n) { return std::vector<uint8_t>(n, b); }

std::string hmac_hex(const std::vector<uint8_t>& key, const std::vector<uint8_t>& msg) {
  uint8_t out[kHmacSha256TagSize];
  swarmsat::hmac_sha256(key.data(), key.size(), msg.data(), msg.size(), out);
  return hex(out, sizeof(out));
}

// RFC 4231 §4, HMAC-SHA-256 results.
TEST(HmacRfc4231, Case1) {
  EXPECT_EQ(hmac_hex(repeat(0x0b, 20), bytes("Hi There")),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

TEST(HmacRfc4231, Case2KeyShorterThanOutput) {
  EXPECT_EQ(hmac_hex(bytes("Jefe"), bytes("what do ya want for nothing?")),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(HmacRfc4231, Case3) {
  EXPECT_EQ(hmac_hex(repeat(0xaa, 20), repeat(0xdd, 50)),
            "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
}

TEST(HmacRfc4231, Case4) {
  std::vector<uint8_t> key;
  for (uint8_t i = 1; i <= 25; ++i) key.push_back(i);
  EXPECT_EQ(hmac_hex(key, repeat(0xcd, 50)),
            "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
}

TEST(HmacRfc4231, Case5TruncatedTo128Bits) {
  const auto key = repeat(0x0c, 20);
  const auto msg = bytes("Test With Truncation");
  uint8_t tag[16];
  ASSERT_EQ(swarmsat::hmac_sha256_truncated(key.data(), key.size(), msg.data(), msg.size(), tag,
                                            sizeof(tag)),
            Status::ok);
  EXPECT_EQ(hex(tag, 16), "a3b6167473100ee06e0c796c2955552b");
  EXPECT_TRUE(swarmsat::hmac_sha256_verify(key.data(), key.size(), msg.data(), msg.size(), tag, 16));
  tag[15] ^= 1;
  EXPECT_FALSE(
      swarmsat::hmac_sha256_verify(key.data(), key.size(), msg.data(), msg.size(), tag, 16));
}

TEST(HmacRfc4231, Case6KeyLargerThanBlock) {
  EXPECT_EQ(hmac_hex(repeat(0xaa, 131), bytes("Test Using Larger Than Block-Size Key - Hash Key First")),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

TEST(HmacRfc4231, Case7KeyAndDataLargerThanBlock) {
  EXPECT_EQ(hmac_hex(repeat(0xaa, 131),
                     bytes("This is a test using a larger than block-size key and a larger than "
                           "block-size data. The key needs to be hashed before being used by the "
                           "HMAC algorithm.")),
            "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

TEST(Hmac, TruncationLengths) {
  const auto key = bytes("key");
  const auto msg = bytes("message");
  uint8_t full[32];
  swarmsat::hmac_sha256(key.data(), key.size(), msg.data(), msg.size(), full);
  for (size_t n = 1; n <= 32; ++n) {
    uint8_t tag[32] = {};
    ASSERT_EQ(swarmsat::hmac_sha256_truncated(key.data(), key.size(), msg.data(), msg.size(), tag, n),
              Status::ok);
    EXPECT_EQ(hex(tag, n), hex(full, n));
    EXPECT_TRUE(swarmsat::hmac_sha256_verify(key.data(), key.size(), msg.data(), msg.size(), tag, n));
  }
  uint8_t sentinel[33];
  std::memset(sentinel, 0x5a, sizeof(sentinel));
  EXPECT_EQ(swarmsat::hmac_sha256_truncated(key.data(), key.size(), msg.data(), msg.size(),
                                            sentinel, 0),
            Status::invalid_argument);
  EXPECT_EQ(swarmsat::hmac_sha256_truncated(key.data(), key.size(), msg.data(), msg.size(),
                                            sentinel, 33),
            Status::invalid_argument);
  for (uint8_t b : sentinel) EXPECT_EQ(b, 0x5a);  // untouched on error
  EXPECT_FALSE(swarmsat::hmac_sha256_verify(key.data(), key.size(), msg.data(), msg.size(), full, 0));
  EXPECT_FALSE(swarmsat::hmac_sha256_verify(key.data(), key.size(), msg.data(), msg.size(), full, 33));
}

TEST(Hmac, KeyLengthsAroundTheBlockSize) {
  // 64-byte key is used as is, 65-byte key is hashed: all distinct, and a
  // key of exactly SHA-256(long key) equals the long key (RFC 2104 §2).
  const auto msg = bytes("m");
  std::vector<std::string> seen;
  for (size_t n : {0u, 1u, 32u, 63u, 64u, 65u, 128u}) seen.push_back(hmac_hex(repeat(0x11, n), msg));
  for (size_t i = 0; i < seen.size(); ++i)
    for (size_t j = i + 1; j < seen.size(); ++j) EXPECT_NE(seen[i], seen[j]);
  const auto long_key = repeat(0x42, 100);
  std::vector<uint8_t> hashed(32);
  swarmsat::sha256(long_key.data(), long_key.size(), hashed.data());
  EXPECT_EQ(hmac_hex(long_key, msg), hmac_hex(hashed, msg));
  // Null key of length zero is allowed.
  uint8_t a[32];
  swarmsat::hmac_sha256(nullptr, 0, msg.data(), msg.size(), a);
  EXPECT_EQ(hex(a, 32), seen[0]);
}

TEST(Hmac, StreamingEveryResplitEqualsOneShot) {
  const auto key = repeat(0x0b, 20);
  std::vector<uint8_t> msg(150);
  for (size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<uint8_t>(i * 17u);
  const std::string ref = hmac_hex(key, msg);
  for (size_t i = 0; i <= msg.size(); ++i) {
    swarmsat::HmacSha256 h(key.data(), key.size());
    h.update(msg.data(), i);
    h.update(msg.data() + i, msg.size() - i);
    uint8_t out[32];
    h.final(out);
    ASSERT_EQ(hex(out, 32), ref) << "split at " << i;
  }
}

TEST(ConstantTimeEqual, Results) {
  uint8_t a[16], b[16];
  for (int i = 0; i < 16; ++i) a[i] = b[i] = static_cast<uint8_t>(i);
  EXPECT_TRUE(swarmsat::constant_time_equal(a, b, 16));
  EXPECT_TRUE(swarmsat::constant_time_equal(a, b, 0));
  for (int i = 0; i < 16; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      b[i] ^= static_cast<uint8_t>(1u << bit);
      EXPECT_FALSE(swarmsat::constant_time_equal(a, b, 16)) << i << " " << bit;
      EXPECT_EQ(swarmsat::constant_time_equal(a, b, static_cast<size_t>(i)), true);  // prefix still equal
      b[i] ^= static_cast<uint8_t>(1u << bit);
    }
  }
}

TEST(Hmac, AgreesWithOpenSslOnRandomInputs) {
#if !SWARMSAT_HAVE_OPENSSL
  GTEST_SKIP() << "OpenSSL was not found at configure time (install libssl-dev); "
                  "comparison against OpenSSL skipped";
#else
  std::mt19937 rng(0x5A7E111Eu);  // fixed seed: the same 1000 cases every run
  for (int i = 0; i < 1000; ++i) {
    std::vector<uint8_t> key(rng() % 200);  // 0..199: below, at and above the block size
    std::vector<uint8_t> msg(rng() % 1025);
    for (auto& b : key) b = static_cast<uint8_t>(rng());
    for (auto& b : msg) b = static_cast<uint8_t>(rng());
    uint8_t ours[32];
    swarmsat::hmac_sha256(key.data(), key.size(), msg.data(), msg.size(), ours);
    uint8_t theirs[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    static const uint8_t kDummy = 0;  // OpenSSL wants a non-null key pointer
    ASSERT_NE(HMAC(EVP_sha256(), key.empty() ? &kDummy : key.data(), static_cast<int>(key.size()),
                   msg.data(), msg.size(), theirs, &len),
              nullptr);
    ASSERT_EQ(len, 32u);
    ASSERT_EQ(hex(ours, 32), hex(theirs, 32))
        << "case " << i << " key " << key.size() << " msg " << msg.size();
    const size_t tag_len = 1 + rng() % 32;
    EXPECT_TRUE(swarmsat::hmac_sha256_verify(key.data(), key.size(), msg.data(), msg.size(),
                                             theirs, tag_len));
  }
#endif
}

}  // namespace
