// Hex text for test vectors and failure messages.
#pragma once
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace swarmsat::test {

// Lower-case hex of n bytes, `sep` between bytes ("" or " ").
inline std::string hex(const uint8_t* p, size_t n, const char* sep = "") {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
    if (i + 1 < n) s += sep;
  }
  return s;
}

// Bytes of a hex string; anything that is not a hex digit is ignored.
inline std::vector<uint8_t> unhex(const std::string& s) {
  std::vector<uint8_t> v;
  std::string digits;
  for (char c : s)
    if (std::isxdigit(static_cast<unsigned char>(c))) digits += c;
  for (size_t i = 0; i + 1 < digits.size(); i += 2)
    v.push_back(static_cast<uint8_t>(std::stoul(digits.substr(i, 2), nullptr, 16)));
  return v;
}

}  // namespace swarmsat::test
