// Packet bytes as text: hex (with spaces or colons between bytes) and
// base64, both ways. Parsing is strict: anything else is an InputError.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace swarmsat::ground {

using Bytes = std::vector<uint8_t>;

// Lower-case hex, no separators.
std::string to_hex(const uint8_t* p, size_t n);
inline std::string to_hex(const Bytes& b) { return to_hex(b.data(), b.size()); }
// A satellite id as operators write it: "0x3a".
std::string sat_hex(unsigned id);

// Hex digits, optionally separated by spaces, tabs or colons (between bytes
// or anywhere: "ff 3a", "ff:3a", "ff3a"). An optional leading "0x" is
// allowed. Throws InputError naming the first bad character, or an odd
// number of digits.
Bytes parse_hex(std::string_view text);
// True when parse_hex() would accept the text (and it has at least one digit).
bool is_hex(std::string_view text);

// Standard base64 (RFC 4648 §4), padding optional; surrounding whitespace
// ignored. Throws InputError.
Bytes parse_base64(std::string_view text);
std::string to_base64(const Bytes& b);

enum class TextEncoding { automatic, hex, base64 };

// One packet from text: hex when it is hex, else base64 (automatic), or the
// forced encoding. Throws InputError saying which encodings were tried.
Bytes parse_packet_text(std::string_view text, TextEncoding enc = TextEncoding::automatic);

// Strict numbers for command arguments and files: decimal or 0x-hex, the
// whole string, no sign, no overflow. Throws InputError naming `what`.
uint64_t parse_uint(std::string_view text, uint64_t max, const std::string& what);

std::string_view trim(std::string_view s);

}  // namespace swarmsat::ground
