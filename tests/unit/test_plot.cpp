// The simulator's PNG writer and line plots (issue 5): checksums, the PNG
// chunk layout, the zlib stream decoded by a tiny inflater written here
// (stored and fixed-Huffman blocks only: what the writer produces), and a
// plot written to a file and read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "port_host/sim/plot/font5x7.hpp"
#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/plot/png_writer.hpp"

namespace {

namespace plot = swarmsat::sim::plot;
using Bytes = std::vector<uint8_t>;

uint32_t be32(const Bytes& b, size_t i) {
  return (uint32_t{b[i]} << 24) | (uint32_t{b[i + 1]} << 16) | (uint32_t{b[i + 2]} << 8) | b[i + 3];
}

// --- a tiny inflater (RFC 1951 BTYPE 00 and 01) --------------------------------

class BitReader {
 public:
  BitReader(const Bytes& d, size_t pos, size_t end) : d_(d), pos_(pos), end_(end) {}
  uint32_t bits(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v |= bit() << i;
    return v;
  }
  uint32_t bit() {
    if (pos_ >= end_) throw std::runtime_error("inflate: out of data");
    const uint32_t b = (d_[pos_] >> nbit_) & 1u;
    if (++nbit_ == 8) {
      nbit_ = 0;
      ++pos_;
    }
    return b;
  }
  void align() {
    if (nbit_) {
      nbit_ = 0;
      ++pos_;
    }
  }
  uint8_t byte() {
    if (pos_ >= end_) throw std::runtime_error("inflate: out of data");
    return d_[pos_++];
  }
  size_t pos() const { return pos_; }

 private:
  const Bytes& d_;
  size_t pos_, end_;
  int nbit_ = 0;
};

// The fixed literal/length code, read MSB first.
int fixed_litlen(BitReader& r) {
  uint32_t code = 0;
  for (int len = 1; len <= 9; ++len) {
    code = (code << 1) | r.bit();
    if (len == 7 && code <= 0x17) return static_cast<int>(256 + code);
    if (len == 8 && code >= 0x30 && code <= 0xBF) return static_cast<int>(code - 0x30);
    if (len == 8 && code >= 0xC0 && code <= 0xC7) return static_cast<int>(280 + code - 0xC0);
    if (len == 9 && code >= 0x190) return static_cast<int>(144 + code - 0x190);
  }
  throw std::runtime_error("inflate: bad literal/length code");
}

Bytes inflate_zlib(const Bytes& z, int* stored_blocks = nullptr, int* fixed_blocks = nullptr) {
  if (z.size() < 6) throw std::runtime_error("zlib: too short");
  if ((z[0] & 0x0F) != 8 || ((z[0] << 8) | z[1]) % 31 != 0 || (z[1] & 0x20))
    throw std::runtime_error("zlib: bad header");
  static const int len_base[] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static const int len_extra[] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  static const int dist_base[] = {1,    2,    3,    4,    5,    7,     9,     13,    17,  25,
                                  33,   49,   65,   97,   129,  193,   257,   385,   513, 769,
                                  1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  static const int dist_extra[] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
  Bytes out;
  BitReader r(z, 2, z.size() - 4);
  bool last = false;
  while (!last) {
    last = r.bits(1) != 0;
    const uint32_t type = r.bits(2);
    if (type == 0) {
      if (stored_blocks) ++*stored_blocks;
      r.align();
      const uint32_t len = r.byte() | (uint32_t{r.byte()} << 8);
      const uint32_t nlen = r.byte() | (uint32_t{r.byte()} << 8);
      if ((len ^ 0xFFFF) != nlen) throw std::runtime_error("inflate: LEN/NLEN mismatch");
      for (uint32_t i = 0; i < len; ++i) out.push_back(r.byte());
    } else if (type == 1) {
      if (fixed_blocks) ++*fixed_blocks;
      for (;;) {
        const int sym = fixed_litlen(r);
        if (sym < 256) {
          out.push_back(static_cast<uint8_t>(sym));
          continue;
        }
        if (sym == 256) break;
        if (sym > 285) throw std::runtime_error("inflate: bad length symbol");
        const int li = sym - 257;
        const int len = len_base[li] + static_cast<int>(r.bits(len_extra[li]));
        uint32_t dcode = 0;
        for (int i = 0; i < 5; ++i) dcode = (dcode << 1) | r.bit();
        if (dcode > 29) throw std::runtime_error("inflate: bad distance code");
        const size_t dist = static_cast<size_t>(dist_base[dcode]) + r.bits(dist_extra[dcode]);
        if (dist > out.size()) throw std::runtime_error("inflate: distance too far back");
        for (int i = 0; i < len; ++i) out.push_back(out[out.size() - dist]);
      }
    } else {
      throw std::runtime_error("inflate: dynamic Huffman blocks are not expected");
    }
  }
  r.align();
  if (r.pos() != z.size() - 4) throw std::runtime_error("zlib: trailing data before the Adler-32");
  if (be32(z, z.size() - 4) != plot::adler32(out.data(), out.size())) throw std::runtime_error("zlib: Adler-32");
  return out;
}

struct Chunk {
  std::string type;
  Bytes data;
};

// Walks the chunks, checking each CRC; throws on any inconsistency.
std::vector<Chunk> read_png_chunks(const Bytes& png) {
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (png.size() < 8 || std::memcmp(png.data(), sig, 8) != 0) throw std::runtime_error("png: signature");
  std::vector<Chunk> out;
  size_t i = 8;
  while (i < png.size()) {
    if (i + 12 > png.size()) throw std::runtime_error("png: truncated chunk");
    const uint32_t len = be32(png, i);
    if (i + 12 + len > png.size()) throw std::runtime_error("png: chunk past the end");
    const uint32_t crc = be32(png, i + 8 + len);
    if (crc != plot::crc32(png.data() + i + 4, 4 + len)) throw std::runtime_error("png: bad CRC");
    out.push_back({std::string(png.begin() + static_cast<long>(i + 4), png.begin() + static_cast<long>(i + 8)),
                   Bytes(png.begin() + static_cast<long>(i + 8), png.begin() + static_cast<long>(i + 8 + len))});
    i += 12 + len;
  }
  return out;
}

// Decodes one of the writer's PNGs back to an image (filter 0 only).
plot::Image decode_png(const Bytes& png) {
  const auto chunks = read_png_chunks(png);
  if (chunks.empty() || chunks.front().type != "IHDR" || chunks.back().type != "IEND")
    throw std::runtime_error("png: chunk order");
  const Bytes& h = chunks.front().data;
  const int w = static_cast<int>(be32(h, 0)), ht = static_cast<int>(be32(h, 4));
  Bytes z;
  for (const Chunk& c : chunks)
    if (c.type == "IDAT") z.insert(z.end(), c.data.begin(), c.data.end());
  const Bytes raw = inflate_zlib(z);
  if (raw.size() != static_cast<size_t>(ht) * (1 + 3 * static_cast<size_t>(w))) throw std::runtime_error("png: size");
  plot::Image img(w, ht);
  size_t k = 0;
  for (int y = 0; y < ht; ++y) {
    if (raw[k++] != 0) throw std::runtime_error("png: filter");
    for (int x = 0; x < w; ++x, k += 3) img.set(x, y, {raw[k], raw[k + 1], raw[k + 2]});
  }
  return img;
}

// --- tests ----------------------------------------------------------------------

TEST(PngWriter, Checksums) {
  const char* check = "123456789";
  EXPECT_EQ(plot::crc32(reinterpret_cast<const uint8_t*>(check), 9), 0xCBF43926u);  // the CRC-32 check value
  const char* wiki = "Wikipedia";
  EXPECT_EQ(plot::adler32(reinterpret_cast<const uint8_t*>(wiki), 9), 0x11E60398u);
  EXPECT_EQ(plot::adler32(nullptr, 0), 1u);
  // Chaining.
  const auto* p = reinterpret_cast<const uint8_t*>(check);
  EXPECT_EQ(plot::crc32(p + 4, 5, plot::crc32(p, 4)), 0xCBF43926u);
  // The IEND chunk's well-known CRC.
  EXPECT_EQ(plot::crc32(reinterpret_cast<const uint8_t*>("IEND"), 4), 0xAE426082u);
}

Bytes test_data(size_t n) {
  Bytes d(n);
  uint32_t x = 12345;
  for (size_t i = 0; i < n; ++i) {
    x = x * 1103515245u + 12345u;
    // Runs and noise, like an image.
    d[i] = (i / 700) % 3 == 0 ? static_cast<uint8_t>(x >> 24) : static_cast<uint8_t>((i / 97) & 0xFF);
  }
  return d;
}

TEST(PngWriter, ZlibRoundTripsStoredAndFixedBlocks) {
  for (size_t n : {size_t{0}, size_t{1}, size_t{65535}, size_t{65536}, size_t{200000}}) {
    const Bytes d = test_data(n);
    int stored = 0, fixed = 0;
    EXPECT_EQ(inflate_zlib(plot::zlib_compress(d, plot::Deflate::stored), &stored, &fixed), d) << n;
    EXPECT_EQ(stored, std::max<int>(1, static_cast<int>((n + 65534) / 65535))) << n;
    EXPECT_EQ(fixed, 0);
    stored = fixed = 0;
    const Bytes z = plot::zlib_compress(d, plot::Deflate::fixed_huffman);
    EXPECT_EQ(inflate_zlib(z, &stored, &fixed), d) << n;
    EXPECT_EQ(fixed, 1);
    if (n >= 65536) {
      EXPECT_LT(z.size(), n * 3 / 4) << n;
    }
  }
  // Long runs compress to almost nothing.
  const Bytes flat(300000, 0xFF);
  EXPECT_LT(plot::zlib_compress(flat).size(), 3000u);
}

TEST(PngWriter, ChunkLayoutAndCrcs) {
  plot::Image img(3, 2, {10, 20, 30});
  img.set(1, 1, {255, 0, 0});
  for (plot::Deflate mode : {plot::Deflate::stored, plot::Deflate::fixed_huffman}) {
    const Bytes png = plot::encode_png(img, mode);
    const auto chunks = read_png_chunks(png);
    ASSERT_EQ(chunks.size(), 3u);
    EXPECT_EQ(chunks[0].type, "IHDR");
    EXPECT_EQ(chunks[1].type, "IDAT");
    EXPECT_EQ(chunks[2].type, "IEND");
    const Bytes& h = chunks[0].data;
    ASSERT_EQ(h.size(), 13u);
    EXPECT_EQ(be32(h, 0), 3u);
    EXPECT_EQ(be32(h, 4), 2u);
    EXPECT_EQ(h[8], 8);   // bit depth
    EXPECT_EQ(h[9], 2);   // RGB
    EXPECT_EQ(h[10], 0);  // deflate
    EXPECT_EQ(h[11], 0);  // filter method
    EXPECT_EQ(h[12], 0);  // no interlace
    EXPECT_TRUE(chunks[2].data.empty());
    const Bytes raw = inflate_zlib(chunks[1].data);
    const Bytes expect = {0, 10, 20, 30, 10, 20, 30, 10, 20, 30, 0, 10, 20, 30, 255, 0, 0, 10, 20, 30};
    EXPECT_EQ(raw, expect);
  }
  // A corrupted byte is caught by the chunk CRC.
  Bytes png = plot::encode_png(img);
  png[20] ^= 1;
  EXPECT_THROW(read_png_chunks(png), std::runtime_error);
}

TEST(PngWriter, ImageRoundTrip) {
  plot::Image img(300, 200);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 300; ++x)
      if ((x / 10 + y / 10) % 2) img.set(x, y, {static_cast<uint8_t>(x), static_cast<uint8_t>(y), 77});
  const plot::Image back = decode_png(plot::encode_png(img));
  EXPECT_EQ(back.rgb(), img.rgb());
}

TEST(PlotFont, GlyphsAndWidths) {
  // '1': the top row has only the middle-left stroke; the bottom row is full-width serif 0x0E.
  EXPECT_TRUE(plot::glyph_pixel('1', 2, 0));
  EXPECT_FALSE(plot::glyph_pixel('1', 0, 0));
  EXPECT_TRUE(plot::glyph_pixel('1', 1, 6));
  EXPECT_TRUE(plot::glyph_pixel('-', 0, 3));
  EXPECT_FALSE(plot::glyph_pixel('-', 0, 2));
  EXPECT_FALSE(plot::glyph_pixel(' ', 2, 3));
  // An unknown character draws as '?'.
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 5; ++c) EXPECT_EQ(plot::glyph_pixel('~', c, r), plot::glyph_pixel('?', c, r));
  EXPECT_EQ(plot::text_width(""), 0);
  EXPECT_EQ(plot::text_width("A"), 5);
  EXPECT_EQ(plot::text_width("AB"), 11);
  EXPECT_EQ(plot::text_width("AB", 2), 22);
  plot::Image img(20, 10);
  EXPECT_EQ(plot::draw_text(img, 1, 1, "7", {0, 0, 0}), 7);
  EXPECT_EQ(img.get(1, 1), (plot::Rgb{0, 0, 0}));      // '7' top row is full
  EXPECT_EQ(img.get(1, 7), (plot::Rgb{255, 255, 255}));  // and its bottom-left is empty
}

TEST(PlotAxes, NiceTicksAndLabels) {
  EXPECT_EQ(plot::nice_ticks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(plot::nice_ticks(6.9, 8.45, 5), (std::vector<double>{7.0, 7.5, 8.0}));
  const auto t = plot::nice_ticks(-0.3, 0.3, 5);
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t.front(), -0.3, 1e-12);
  EXPECT_TRUE(std::find(t.begin(), t.end(), 0.0) != t.end());
  EXPECT_TRUE(plot::nice_ticks(1, 1).empty());
  EXPECT_EQ(plot::tick_label(7.5, 0.5), "7.5");
  EXPECT_EQ(plot::tick_label(3600, 1000), "3600");
  EXPECT_EQ(plot::tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(plot::tick_label(-2, 1), "-2");
}

// A two-panel plot like swarmsat-sim's: battery voltage per satellite, and
// mode as a step plot with named ticks.
TEST(LinePlot, SmokeTestWritesAReadablePng) {
  plot::LinePlot p("power: vr3x test");
  p.set_x_label("time [h]");
  std::vector<double> t, v1, v2, mode;
  for (int i = 0; i <= 240; ++i) {
    const double h = i * 0.1;
    t.push_back(h);
    v1.push_back(7.6 + 0.3 * std::sin(h * 2 * 3.14159 / 1.585));
    v2.push_back(7.4 + 0.2 * std::cos(h * 2 * 3.14159 / 1.585));
    mode.push_back(h < 0.5 ? 0 : h < 3 ? 1 : 2);
  }
  auto& pv = p.add_panel("battery [V]");
  pv.add("littlefoot", t, v1);
  pv.add("petrie", t, v2);
  auto& pm = p.add_panel("mode");
  pm.add("littlefoot", t, mode, true);
  pm.y_ticks = {{0, "boot"}, {1, "safe"}, {2, "nominal"}};

  const std::string path = testing::TempDir() + "swarmsat_test_plot.png";
  std::remove(path.c_str());
  ASSERT_TRUE(p.write_png(path));
  std::ifstream f(path, std::ios::binary);
  const Bytes bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 8u);
  const plot::Image img = decode_png(bytes);
  EXPECT_EQ(img.width(), 1000);
  EXPECT_EQ(img.height(), 34 + 2 * (22 + 200) + 40);
  EXPECT_LT(bytes.size(), 100000u);  // compressed, not stored

  // Both series' colours are drawn, the background is white, the title black.
  size_t blue = 0, orange = 0, black = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const plot::Rgb c = img.get(x, y);
      blue += c == plot::palette(0);
      orange += c == plot::palette(1);
      black += c == plot::Rgb{0, 0, 0};
    }
  EXPECT_GT(blue, 1000u);
  EXPECT_GT(orange, 500u);
  EXPECT_GT(black, 1000u);
  EXPECT_EQ(img.get(2, 2), (plot::Rgb{255, 255, 255}));
  std::remove(path.c_str());
  EXPECT_FALSE(p.write_png("/nonexistent-dir/x.png"));
}

TEST(LinePlot, EmptyAndDegenerateInputsStillRender) {
  plot::LinePlot p;
  EXPECT_NO_THROW(p.render());
  p.add_panel("empty");
  auto& one = p.add_panel("one point");
  one.add("x", {5}, {1});
  auto& nan = p.add_panel("with a gap");
  nan.add("y", {0, 1, 2, 3}, {1, NAN, 2, 3});
  const plot::Image img = p.render();
  EXPECT_GT(img.height(), 3 * 200);
}

}  // namespace
