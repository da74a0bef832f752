#include "ground/bytes.hpp"

#include <cstdio>

#include "ground/error.hpp"

namespace swarmsat::ground {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Printable form of one character for an error message.
std::string show(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7F) return std::string("'") + c + "'";
  char buf[8];
  std::snprintf(buf, sizeof(buf), "0x%02x", u);
  return buf;
}

int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// parse_hex's work; returns an empty message on success.
std::string hex_into(std::string_view text, Bytes& out) {
  text = trim(text);
  if (text.size() >= 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X'))
    text.remove_prefix(2);
  out.clear();
  int high = -1;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (is_space(c) || c == ':') {
      // A separator splits bytes, never the two digits of one byte.
      if (high >= 0) return "a separator inside a byte at character " + std::to_string(i + 1);
      continue;
    }
    const int v = hex_value(c);
    if (v < 0) return "not a hex digit: " + show(c) + " at character " + std::to_string(i + 1);
    if (high < 0) {
      high = v;
    } else {
      out.push_back(static_cast<uint8_t>(high << 4 | v));
      high = -1;
    }
  }
  if (high >= 0) return "an odd number of hex digits";
  if (out.empty()) return "no hex digits";
  return {};
}

}  // namespace

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string sat_hex(unsigned id) {
  char b[8];
  std::snprintf(b, sizeof(b), "0x%02x", id & 0xFF);
  return b;
}

std::string to_hex(const uint8_t* p, size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  s.reserve(2 * n);
  for (size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

Bytes parse_hex(std::string_view text) {
  Bytes out;
  const std::string why = hex_into(text, out);
  if (!why.empty()) throw InputError("bad hex: " + why);
  return out;
}

bool is_hex(std::string_view text) {
  Bytes out;
  return hex_into(text, out).empty();
}

Bytes parse_base64(std::string_view text) {
  text = trim(text);
  size_t end = text.size();
  size_t pad = 0;
  while (end > 0 && text[end - 1] == '=' && pad < 2) {
    --end;
    ++pad;
  }
  if (end == 0) throw InputError("bad base64: no data");
  if (pad > 0 && text.size() % 4 != 0)
    throw InputError("bad base64: padding on a length not a multiple of 4");
  Bytes out;
  uint32_t acc = 0;
  int bits = 0;
  for (size_t i = 0; i < end; ++i) {
    const int v = b64_value(text[i]);
    if (v < 0)
      throw InputError("bad base64: not a base64 character: " + show(text[i]) + " at character " +
                       std::to_string(i + 1));
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
      acc &= (1u << bits) - 1;
    }
  }
  // 6 bits left over cannot come from whole bytes; a non-zero remainder
  // means the text was not produced by an encoder (or was cut).
  if (bits >= 6) throw InputError("bad base64: truncated (a lone last character)");
  if (acc != 0) throw InputError("bad base64: non-zero bits after the last byte");
  return out;
}

std::string to_base64(const Bytes& b) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  size_t i = 0;
  for (; i + 3 <= b.size(); i += 3) {
    const uint32_t v = uint32_t(b[i]) << 16 | uint32_t(b[i + 1]) << 8 | b[i + 2];
    s += a[v >> 18];
    s += a[(v >> 12) & 63];
    s += a[(v >> 6) & 63];
    s += a[v & 63];
  }
  if (b.size() - i == 1) {
    const uint32_t v = uint32_t(b[i]) << 16;
    s += a[v >> 18];
    s += a[(v >> 12) & 63];
    s += "==";
  } else if (b.size() - i == 2) {
    const uint32_t v = uint32_t(b[i]) << 16 | uint32_t(b[i + 1]) << 8;
    s += a[v >> 18];
    s += a[(v >> 12) & 63];
    s += a[(v >> 6) & 63];
    s += '=';
  }
  return s;
}

Bytes parse_packet_text(std::string_view text, TextEncoding enc) {
  switch (enc) {
    case TextEncoding::hex: return parse_hex(text);
    case TextEncoding::base64: return parse_base64(text);
    case TextEncoding::automatic: break;
  }
  // Hex first: a string of hex digits only is far more likely hex than
  // base64. Base64 is tried only in the form encoders write (no separators,
  // padded to a multiple of 4), so a mistyped hex string is reported as bad
  // hex rather than silently read as base64; --base64 takes any form.
  Bytes out;
  const std::string hex_why = hex_into(text, out);
  if (hex_why.empty()) return out;
  const std::string_view t = trim(text);
  if (t.find_first_of(" \t:") != std::string_view::npos || t.size() % 4 != 0)
    throw InputError("bad hex: " + hex_why + " (nor padded base64; --base64 reads unpadded)");
  try {
    return parse_base64(t);
  } catch (const InputError& e) {
    throw InputError("neither hex (" + hex_why + ") nor base64 (" +
                     std::string(e.what()).substr(sizeof("bad base64: ") - 1) + ")");
  }
}

uint64_t parse_uint(std::string_view text, uint64_t max, const std::string& what) {
  const std::string shown(text);
  int base = 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    base = 16;
    text.remove_prefix(2);
  }
  if (text.empty()) throw InputError(what + ": expected a number, got '" + shown + "'");
  uint64_t v = 0;
  for (char c : text) {
    const int d = base == 16 ? hex_value(c) : (c >= '0' && c <= '9' ? c - '0' : -1);
    if (d < 0) throw InputError(what + ": not a number: '" + shown + "'");
    if (static_cast<uint64_t>(d) > max ||
        v > (max - static_cast<uint64_t>(d)) / static_cast<uint64_t>(base))
      throw InputError(what + ": " + shown + " is larger than " + std::to_string(max));
    v = v * static_cast<uint64_t>(base) + static_cast<uint64_t>(d);
  }
  return v;
}

}  // namespace swarmsat::ground
