// firmware/core/sha256: FIPS 180-4 / NIST vectors, streaming at every split
// point, and (host, when OpenSSL was found at configure time) agreement with
// OpenSSL on random messages.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "support/hex.hpp"

#include "firmware/core/sha256.hpp"

#if SWARMSAT_HAVE_OPENSSL
#include <openssl/evp.h>
#endif

namespace {

using swarmsat::kSha256DigestSize;
using swarmsat::Sha256;

using swarmsat::test::hex;

std::string sha_hex(const std::string& m) {
  uint8_t out[kSha256DigestSize];
  swarmsat::sha256(reinterpret_cast<const uint8_t*>(m.data()), m.size(), out);
  return hex(out, sizeof(out));
}

// FIPS 180-4 examples (NIST CSRC "SHA256.pdf", "SHA2_Additional.pdf").
TEST(Sha256, Abc) {
  EXPECT_EQ(sha_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, EmptyString) {
  EXPECT_EQ(sha_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  uint8_t out[kSha256DigestSize];
  swarmsat::sha256(nullptr, 0, out);
  EXPECT_EQ(hex(out, 32), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, TwoBlockMessage448Bits) {
  EXPECT_EQ(sha_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, Message896Bits) {
  EXPECT_EQ(sha_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                    "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, OneMillionA) {
  const std::string m(1000000, 'a');
  EXPECT_EQ(sha_hex(m), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // The same, streamed in odd-sized pieces.
  Sha256 s;
  const auto* p = reinterpret_cast<const uint8_t*>(m.data());
  size_t done = 0;
  for (size_t piece = 1; done < m.size(); piece = piece * 7 % 1000 + 1) {
    const size_t n = std::min(piece, m.size() - done);
    s.update(p + done, n);
    done += n;
  }
  uint8_t out[kSha256DigestSize];
  s.final(out);
  EXPECT_EQ(hex(out, 32), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

std::vector<uint8_t> pattern(size_t n) {
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(i * 131u + 7u);
  return v;
}

TEST(Sha256, EverySplitPointEqualsOneShot) {
  // 200 bytes: crosses three block boundaries; splits land on every offset
  // inside a block and on the boundaries themselves.
  const auto m = pattern(200);
  uint8_t ref[kSha256DigestSize];
  swarmsat::sha256(m.data(), m.size(), ref);
  for (size_t i = 0; i <= m.size(); ++i) {
    Sha256 s;
    s.update(m.data(), i);
    s.update(m.data() + i, m.size() - i);
    uint8_t out[kSha256DigestSize];
    s.final(out);
    ASSERT_EQ(hex(out, 32), hex(ref, 32)) << "split at " << i;
  }
  // Two split points, all pairs over a shorter message.
  const auto m2 = pattern(130);
  swarmsat::sha256(m2.data(), m2.size(), ref);
  for (size_t i = 0; i <= m2.size(); ++i) {
    for (size_t j = i; j <= m2.size(); ++j) {
      Sha256 s;
      s.update(m2.data(), i);
      s.update(m2.data() + i, j - i);
      s.update(m2.data() + j, m2.size() - j);
      uint8_t out[kSha256DigestSize];
      s.final(out);
      ASSERT_EQ(hex(out, 32), hex(ref, 32)) << "splits at " << i << ", " << j;
    }
  }
}

TEST(Sha256, ByteAtATimeAndReuseAfterInit) {
  const auto m = pattern(300);
  uint8_t ref[kSha256DigestSize];
  swarmsat::sha256(m.data(), m.size(), ref);
  Sha256 s;
  for (int round = 0; round < 2; ++round) {
    s.init();
    for (uint8_t b : m) s.update(&b, 1);
    uint8_t out[kSha256DigestSize];
    s.final(out);
    EXPECT_EQ(hex(out, 32), hex(ref, 32));
  }
}

TEST(Sha256, PaddingBoundaryLengthsDiffer) {
  // Lengths around the 55/56/64-byte padding edges give distinct digests
  // (a padding bug typically collapses two of them).
  std::vector<std::string> seen;
  for (size_t n : {54u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u}) {
    seen.push_back(sha_hex(std::string(n, 'x')));
  }
  for (size_t i = 0; i < seen.size(); ++i)
    for (size_t j = i + 1; j < seen.size(); ++j) EXPECT_NE(seen[i], seen[j]);
}

TEST(Sha256, AgreesWithOpenSsl) {
#if !SWARMSAT_HAVE_OPENSSL
  GTEST_SKIP() << "OpenSSL was not found at configure time (install libssl-dev); "
                  "comparison against OpenSSL skipped";
#else
  std::mt19937 rng(20261214u);
  auto check = [](const std::vector<uint8_t>& m) {
    uint8_t ours[kSha256DigestSize];
    swarmsat::sha256(m.data(), m.size(), ours);
    uint8_t theirs[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    ASSERT_EQ(EVP_Digest(m.data(), m.size(), theirs, &len, EVP_sha256(), nullptr), 1);
    ASSERT_EQ(len, kSha256DigestSize);
    ASSERT_EQ(hex(ours, 32), hex(theirs, 32)) << "length " << m.size();
  };
  // Every length up to four blocks, then 1000 random lengths up to 4 KiB.
  for (size_t n = 0; n <= 256; ++n) {
    std::vector<uint8_t> m(n);
    for (auto& b : m) b = static_cast<uint8_t>(rng());
    check(m);
  }
  for (int i = 0; i < 1000; ++i) {
    std::vector<uint8_t> m(rng() % 4097);
    for (auto& b : m) b = static_cast<uint8_t>(rng());
    check(m);
  }
#endif
}

}  // namespace
