// Fuzz target: the ground tool's input parsing (ground/bytes, capture,
// decode, reply): what an operator pastes or a capture file holds. Input:
// one mode byte (0 capture line, 1 forced hex, 2 forced base64, 3 the number
// parser), then the text. Checked: only InputError ever escapes (never
// another exception, a crash or a sanitizer report); hex and base64 that
// parse re-encode to their canonical text; decode_packet() of whatever bytes
// result never throws, names one of the four kinds, and dumps as JSON.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "ground/bytes.hpp"
#include "ground/capture.hpp"
#include "ground/decode.hpp"
#include "ground/error.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat::ground;

namespace {

const Key& test_key() {
  static const std::string k = "swarmsat-test-key-not-for-flight";
  static const Key key(Bytes(k.begin(), k.end()), "test-key");
  return key;
}

std::string canonical_hex(std::string_view t) {
  t = trim(t);
  if (t.size() >= 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) t.remove_prefix(2);
  std::string s;
  for (char c : t)
    if (std::isxdigit(static_cast<unsigned char>(c)))
      s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string without_padding(std::string_view t) {
  t = trim(t);
  while (!t.empty() && t.back() == '=') t.remove_suffix(1);
  return std::string(t);
}

void decode_all_ways(const Bytes& b) {
  for (const Key* k : {static_cast<const Key*>(nullptr), &test_key()}) {
    const Json j = decode_packet(b, k);
    const std::string kind = j.value("kind", std::string());
    FUZZ_CHECK(kind == "beacon" || kind == "reply" || kind == "command" || kind == "unknown");
    if (kind == "beacon") FUZZ_CHECK(b.size() == 45 && b[0] == 0xFF);
    if (kind == "reply") FUZZ_CHECK(k != nullptr);
    FUZZ_CHECK(j.value("hex", std::string()) == to_hex(b));
    (void)j.dump();
    (void)format_text(j);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] & 3) {
      case 0: {
        const auto p = parse_capture_line(text, TextEncoding::automatic);
        if (p) decode_all_ways(p->bytes);
        break;
      }
      case 1: {
        const Bytes b = parse_hex(text);
        FUZZ_CHECK(to_hex(b) == canonical_hex(text));
        decode_all_ways(b);
        break;
      }
      case 2: {
        const Bytes b = parse_base64(text);
        FUZZ_CHECK(without_padding(to_base64(b)) == without_padding(text));
        decode_all_ways(b);
        break;
      }
      case 3: {
        const uint64_t max = size > 1 ? (uint64_t{1} << (data[1] & 63)) : 0;
        const uint64_t v = parse_uint(text, max, "n");
        FUZZ_CHECK(v <= max);
        break;
      }
    }
  } catch (const InputError&) {
    // the one way bad input is reported
  }
  return 0;
}
