// A dependency-free PNG writer for the simulator's summary plots.
//
// Output: 8-bit RGB (colour type 2), no interlace, filter type 0 on every
// row; one IHDR, one IDAT, one IEND chunk, each with its CRC-32 (ISO 3309 /
// ITU-T V.42, polynomial 0xEDB88320 reflected, as PNG specifies). The IDAT
// holds a zlib stream (RFC 1950: CMF 0x78, FLG 0x01, Adler-32 trailer) of
// deflate data (RFC 1951) in one of two forms:
// - stored: uncompressed blocks of at most 65535 bytes (BTYPE 00);
// - fixed_huffman (default): one block with the fixed Huffman code
//   (BTYPE 01) and greedy LZ77 matching through a hash of the next three
//   bytes (one candidate per hash, 32 KiB window). Plots are mostly flat
//   colour, so this shrinks them ~50-100×; it is not meant to rival zlib.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace swarmsat::sim::plot {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

class Image {
 public:
  Image(int width, int height, Rgb fill = {255, 255, 255});
  int width() const { return w_; }
  int height() const { return h_; }
  // Out-of-range coordinates are ignored / read as black.
  void set(int x, int y, Rgb c);
  Rgb get(int x, int y) const;
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);  // inclusive corners
  const std::vector<uint8_t>& rgb() const { return px_; }  // row-major, 3 bytes per pixel

 private:
  int w_, h_;
  std::vector<uint8_t> px_;
};

// CRC-32 as PNG and zlib's crc32() define it; `crc` chains calls (start at 0).
uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);
// Adler-32 (RFC 1950); `adler` chains calls (start at 1).
uint32_t adler32(const uint8_t* data, size_t n, uint32_t adler = 1);

enum class Deflate { stored, fixed_huffman };

// A complete zlib stream of `data`.
std::vector<uint8_t> zlib_compress(const std::vector<uint8_t>& data, Deflate mode = Deflate::fixed_huffman);
// The PNG file's bytes.
std::vector<uint8_t> encode_png(const Image& img, Deflate mode = Deflate::fixed_huffman);
// Writes the PNG; false when the file cannot be written.
bool write_png(const std::string& path, const Image& img, Deflate mode = Deflate::fixed_huffman);

}  // namespace swarmsat::sim::plot
