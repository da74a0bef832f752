// Fuzz target: hal/wire/codec.{hpp,cpp}, the framing of the simulator bus.
//
// Input: 4 chunk-size bytes, then the byte stream. Bit 7 of the fourth byte
// asks for every frame-shaped run in the stream to get its right CRC first
// (support/fix_crcs.hpp), so mutated frames get past the CRC check. The
// stream is fed to a
// FrameDecoder in chunks whose sizes cycle through those bytes (alternating
// push() and the write_ptr()/commit() direct-read path), and decode_frame()
// scans the whole stream in one buffer as a reference. Checked:
//  - every frame has len <= kMaxPayload and lies inside the buffer it came
//    from, and its CRC is the CRC of its bytes;
//  - the decoder always makes progress (takes bytes or yields a frame);
//  - chunking changes nothing: the streaming decoder returns exactly the
//    frames of the one-buffer scan, in order.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "hal/crc.hpp"
#include "hal/wire/codec.hpp"
#include "tests/fuzz/support/fix_crcs.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace hal::wire;

namespace {

struct Got {
  Type type;
  std::vector<uint8_t> payload;
};

void check_frame(const FrameView& f, const uint8_t* lo, const uint8_t* hi) {
  FUZZ_CHECK(f.len <= kMaxPayload);
  FUZZ_CHECK(f.payload != nullptr);
  // The whole frame, header and trailer included, lies inside [lo, hi).
  FUZZ_CHECK(f.payload - kHeaderSize >= lo);
  FUZZ_CHECK(f.payload + f.len + kTrailerSize <= hi);
  const uint8_t* h = f.payload - kHeaderSize;
  FUZZ_CHECK(h[0] == kSync);
  FUZZ_CHECK(static_cast<uint8_t>(f.type) == h[1]);
  FUZZ_CHECK(f.len == (h[2] | (h[3] << 8)));
  const uint16_t crc = hal::crc16_ccitt(h + 1, kHeaderSize - 1 + f.len);
  FUZZ_CHECK(crc == (f.payload[f.len] | (f.payload[f.len + 1] << 8)));
}

// The reference: decode_frame() over one buffer holding the whole stream,
// with the decoder's documented recovery (drop a byte, hunt for the next sync).
std::vector<Got> scan(const uint8_t* buf, size_t len) {
  std::vector<Got> out;
  size_t pos = 0;
  while (pos < len) {
    FrameView f{};
    size_t used = 0;
    const DecodeResult r = decode_frame(buf + pos, len - pos, f, &used);
    if (r == DecodeResult::ok) {
      check_frame(f, buf, buf + len);
      FUZZ_CHECK(used == kHeaderSize + f.len + kTrailerSize);
      FUZZ_CHECK(used <= len - pos);
      out.push_back({f.type, std::vector<uint8_t>(f.payload, f.payload + f.len)});
      pos += used;
      continue;
    }
    if (r == DecodeResult::need_more) break;
    ++pos;
    while (pos < len && buf[pos] != kSync) ++pos;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  uint8_t sizes[4];
  std::memcpy(sizes, data, 4);
  // A heap block of exactly the stream's size: any read past it is caught.
  const size_t len = size - 4;
  std::vector<uint8_t> stream(data + 4, data + size);
  if (sizes[3] & 0x80) fuzz::fix_crcs(stream.data(), len);
  sizes[3] &= 0x7F;
  const uint8_t* s = stream.data();

  // The whole input in one call, too (the header bytes included).
  {
    FrameView f{};
    size_t used = 0;
    if (decode_frame(data, size, f, &used) == DecodeResult::ok) {
      check_frame(f, data, data + size);
      FUZZ_CHECK(used <= size);
    }
  }

  const std::vector<Got> want = scan(s, len);

  static FrameDecoder* dec = new FrameDecoder;  // big: keep it off the stack
  *dec = FrameDecoder{};
  const uint8_t* lo = reinterpret_cast<const uint8_t*>(dec);
  const uint8_t* hi = lo + sizeof(FrameDecoder);
  std::vector<Got> got;
  auto drain = [&] {
    bool any = false;
    FrameView f{};
    while (dec->next(f)) {
      check_frame(f, lo, hi);
      got.push_back({f.type, std::vector<uint8_t>(f.payload, f.payload + f.len)});
      any = true;
      FUZZ_CHECK(got.size() <= len / (kHeaderSize + kTrailerSize) + 1);
    }
    return any;
  };

  size_t pos = 0, chunk_no = 0;
  while (pos < len) {
    // Chunk sizes 1..255 from the input; 0 means "as much as fits".
    const size_t want_n = sizes[chunk_no % 4] ? sizes[chunk_no % 4] : 2 * kMaxFrame;
    size_t n = want_n < len - pos ? want_n : len - pos;
    size_t took = 0;
    if (chunk_no % 2 == 0) {
      took = dec->push(s + pos, n);
    } else {
      const size_t space = dec->write_space();
      FUZZ_CHECK(space <= 2 * kMaxFrame);
      took = n < space ? n : space;
      std::memcpy(dec->write_ptr(), s + pos, took);
      dec->commit(took);
    }
    FUZZ_CHECK(took <= n);
    pos += took;
    ++chunk_no;
    const bool yielded = drain();
    // Progress: a full buffer must yield frames or be cleared by next().
    FUZZ_CHECK(took > 0 || yielded || dec->write_space() > 0);
  }
  drain();

  const DecoderStats& st = dec->stats();
  FUZZ_CHECK(st.frames == got.size());
  FUZZ_CHECK(st.skipped_bytes <= len);
  FUZZ_CHECK(got.size() == want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    FUZZ_CHECK(got[i].type == want[i].type);
    FUZZ_CHECK(got[i].payload == want[i].payload);
  }
  return 0;
}
