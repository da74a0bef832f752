#include "port_host/sim/plot/png_writer.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

namespace swarmsat::sim::plot {

Image::Image(int width, int height, Rgb fill)
    : w_(std::max(1, width)), h_(std::max(1, height)), px_(static_cast<size_t>(w_) * h_ * 3) {
  for (size_t i = 0; i < px_.size(); i += 3) {
    px_[i] = fill.r;
    px_[i + 1] = fill.g;
    px_[i + 2] = fill.b;
  }
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  const size_t i = (static_cast<size_t>(y) * w_ + x) * 3;
  px_[i] = c.r;
  px_[i + 1] = c.g;
  px_[i + 2] = c.b;
}

Rgb Image::get(int x, int y) const {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return {0, 0, 0};
  const size_t i = (static_cast<size_t>(y) * w_ + x) * 3;
  return {px_[i], px_[i + 1], px_[i + 2]};
}

void Image::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, w_ - 1);
  y1 = std::min(y1, h_ - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) set(x, y, c);
}

// --- checksums --------------------------------------------------------------

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

uint32_t adler32(const uint8_t* data, size_t n, uint32_t adler) {
  uint32_t a = adler & 0xFFFF, b = adler >> 16;
  for (size_t i = 0; i < n; ++i) {
    a = (a + data[i]) % 65521u;
    b = (b + a) % 65521u;
  }
  return (b << 16) | a;
}

// --- deflate ----------------------------------------------------------------

namespace {

// Bits go out least significant first (RFC 1951 §3.1.1).
class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void bits(uint32_t value, int count) {
    for (int i = 0; i < count; ++i) {
      acc_ |= ((value >> i) & 1u) << n_;
      if (++n_ == 8) flush_byte();
    }
  }
  // A Huffman code is sent most significant bit first.
  void code(uint32_t code, int length) {
    for (int i = length - 1; i >= 0; --i) bits((code >> i) & 1u, 1);
  }
  void align() {
    if (n_ > 0) flush_byte();
  }

 private:
  void flush_byte() {
    out_.push_back(static_cast<uint8_t>(acc_));
    acc_ = 0;
    n_ = 0;
  }
  std::vector<uint8_t>& out_;
  uint32_t acc_ = 0;
  int n_ = 0;
};

// The fixed literal/length code (RFC 1951 §3.2.6).
void put_litlen(BitWriter& w, int sym) {
  if (sym <= 143) w.code(0x30 + sym, 8);
  else if (sym <= 255) w.code(0x190 + (sym - 144), 9);
  else if (sym <= 279) w.code(sym - 256, 7);
  else w.code(0xC0 + (sym - 280), 8);
}

constexpr std::array<int, 29> kLenBase = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                          31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLenExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                           2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr std::array<int, 30> kDistBase = {1,   2,   3,   4,   5,    7,    9,    13,   17,   25,
                                           33,  49,  65,  97,  129,  193,  257,  385,  513,  769,
                                           1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
constexpr std::array<int, 30> kDistExtra = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6,
                                            6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

void put_match(BitWriter& w, int length, int distance) {
  int li = 28;
  while (kLenBase[li] > length) --li;
  put_litlen(w, 257 + li);
  w.bits(static_cast<uint32_t>(length - kLenBase[li]), kLenExtra[li]);
  int di = 29;
  while (kDistBase[di] > distance) --di;
  w.code(static_cast<uint32_t>(di), 5);  // fixed distance codes: 5 bits
  w.bits(static_cast<uint32_t>(distance - kDistBase[di]), kDistExtra[di]);
}

void deflate_stored(const std::vector<uint8_t>& in, std::vector<uint8_t>& out) {
  size_t pos = 0;
  do {
    const size_t n = std::min<size_t>(65535, in.size() - pos);
    const bool last = pos + n == in.size();
    out.push_back(last ? 0x01 : 0x00);  // BFINAL, BTYPE 00, padding to the byte
    out.push_back(static_cast<uint8_t>(n & 0xFF));
    out.push_back(static_cast<uint8_t>(n >> 8));
    out.push_back(static_cast<uint8_t>(~n & 0xFF));
    out.push_back(static_cast<uint8_t>((~n >> 8) & 0xFF));
    out.insert(out.end(), in.begin() + static_cast<long>(pos), in.begin() + static_cast<long>(pos + n));
    pos += n;
  } while (pos < in.size());
}

void deflate_fixed(const std::vector<uint8_t>& in, std::vector<uint8_t>& out) {
  constexpr int kWindow = 32768, kMaxMatch = 258, kHashBits = 15;
  std::vector<int> head(1u << kHashBits, -1);
  auto hash = [&](size_t i) {
    const uint32_t v = (uint32_t{in[i]} << 16) | (uint32_t{in[i + 1]} << 8) | in[i + 2];
    return (v * 2654435761u) >> (32 - kHashBits);
  };
  BitWriter w(out);
  w.bits(1, 1);  // BFINAL
  w.bits(1, 2);  // BTYPE 01: fixed Huffman
  const size_t n = in.size();
  size_t i = 0;
  while (i < n) {
    int best = 0, dist = 0;
    if (i + 3 <= n) {
      const uint32_t h = hash(i);
      const int cand = head[h];
      head[h] = static_cast<int>(i);
      if (cand >= 0 && static_cast<int>(i) - cand <= kWindow) {
        const size_t limit = std::min<size_t>(kMaxMatch, n - i);
        size_t len = 0;
        while (len < limit && in[cand + len] == in[i + len]) ++len;
        if (len >= 3) {
          best = static_cast<int>(len);
          dist = static_cast<int>(i) - cand;
        }
      }
    }
    if (best >= 3) {
      put_match(w, best, dist);
      // Index the positions inside the match so later data can refer to them.
      for (size_t k = i + 1; k < i + static_cast<size_t>(best) && k + 3 <= n; ++k) head[hash(k)] = static_cast<int>(k);
      i += static_cast<size_t>(best);
    } else {
      put_litlen(w, in[i]);
      ++i;
    }
  }
  put_litlen(w, 256);  // end of block
  w.align();
}

void put_be32(std::vector<uint8_t>& out, uint32_t v) {
  out.push_back(static_cast<uint8_t>(v >> 24));
  out.push_back(static_cast<uint8_t>(v >> 16));
  out.push_back(static_cast<uint8_t>(v >> 8));
  out.push_back(static_cast<uint8_t>(v));
}

void put_chunk(std::vector<uint8_t>& out, const char type[4], const std::vector<uint8_t>& data) {
  put_be32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put_be32(out, crc32(out.data() + start, out.size() - start));
}

}  // namespace

std::vector<uint8_t> zlib_compress(const std::vector<uint8_t>& data, Deflate mode) {
  std::vector<uint8_t> out = {0x78, 0x01};  // deflate, 32 KiB window, no dictionary; (0x7801 % 31 == 0)
  if (mode == Deflate::stored) deflate_stored(data, out);
  else deflate_fixed(data, out);
  put_be32(out, adler32(data.data(), data.size()));
  return out;
}

std::vector<uint8_t> encode_png(const Image& img, Deflate mode) {
  const int w = img.width(), h = img.height();
  std::vector<uint8_t> raw;
  raw.reserve(static_cast<size_t>(h) * (1 + 3 * static_cast<size_t>(w)));
  const auto& px = img.rgb();
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);  // filter type 0 (None)
    const auto row = px.begin() + static_cast<long>(static_cast<size_t>(y) * w * 3);
    raw.insert(raw.end(), row, row + 3L * w);
  }

  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  std::vector<uint8_t> ihdr;
  put_be32(ihdr, static_cast<uint32_t>(w));
  put_be32(ihdr, static_cast<uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, filter set 0, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", zlib_compress(raw, mode));
  put_chunk(png, "IEND", {});
  return png;
}

bool write_png(const std::string& path, const Image& img, Deflate mode) {
  const std::vector<uint8_t> bytes = encode_png(img, mode);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace swarmsat::sim::plot
