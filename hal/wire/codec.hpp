// Framing of the simulator bus, freestanding (no heap, no std library
// containers) so the QEMU image links it as the host node does.
//
//   0xA5 | type u8 | len u16 LE | payload[len] | crc16 LE
//
// The CRC is CRC-16/CCITT-FALSE over type, len and payload. Frames longer
// than kMaxPayload are refused by the encoder and rejected by the decoder.
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/wire/protocol.hpp"

namespace hal::wire {

inline constexpr uint8_t kSync = 0xA5;
inline constexpr size_t kHeaderSize = 4;
inline constexpr size_t kTrailerSize = 2;
inline constexpr size_t kMaxPayload = 1024;
inline constexpr size_t kMaxFrame = kHeaderSize + kMaxPayload + kTrailerSize;

// Little-endian payload writer into a caller's buffer. Writing past the end
// sets failed() and writes nothing more.
class Writer {
 public:
  Writer(uint8_t* buf, size_t cap) : buf_(buf), cap_(cap) {}
  void u8(uint8_t v) { put(&v, 1); }
  void u16(uint16_t v) {
    const uint8_t b[2] = {uint8_t(v), uint8_t(v >> 8)};
    put(b, 2);
  }
  void u32(uint32_t v) {
    const uint8_t b[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
    put(b, 4);
  }
  void u64(uint64_t v) {
    u32(uint32_t(v));
    u32(uint32_t(v >> 32));
  }
  void bytes(const uint8_t* p, size_t n) { put(p, n); }
  size_t size() const { return len_; }
  bool failed() const { return failed_; }
  const uint8_t* data() const { return buf_; }

 private:
  void put(const uint8_t* p, size_t n) {
    if (failed_ || n > cap_ - len_) {
      failed_ = true;
      return;
    }
    for (size_t i = 0; i < n; ++i) buf_[len_ + i] = p ? p[i] : 0;
    len_ += n;
  }
  uint8_t* buf_;
  size_t cap_;
  size_t len_ = 0;
  bool failed_ = false;
};

// Little-endian payload reader. Reading past the end yields zeros and sets
// failed(); it never reads outside [buf, buf+len).
class Reader {
 public:
  Reader(const uint8_t* buf, size_t len) : buf_(buf), len_(len) {}
  uint8_t u8() {
    uint8_t v = 0;
    get(&v, 1);
    return v;
  }
  uint16_t u16() {
    uint8_t b[2] = {};
    get(b, 2);
    return uint16_t(b[0] | (b[1] << 8));
  }
  uint32_t u32() {
    uint8_t b[4] = {};
    get(b, 4);
    return uint32_t(b[0]) | (uint32_t(b[1]) << 8) | (uint32_t(b[2]) << 16) | (uint32_t(b[3]) << 24);
  }
  uint64_t u64() {
    const uint64_t lo = u32();
    return lo | (uint64_t(u32()) << 32);
  }
  // Points at the next n bytes and skips them; null (and failed) if fewer remain.
  const uint8_t* bytes(size_t n) {
    if (failed_ || n > len_ - pos_) {
      failed_ = true;
      return nullptr;
    }
    const uint8_t* p = buf_ + pos_;
    pos_ += n;
    return p;
  }
  size_t remaining() const { return len_ - pos_; }
  const uint8_t* rest() const { return buf_ + pos_; }
  bool failed() const { return failed_; }

 private:
  void get(uint8_t* out, size_t n) {
    if (failed_ || n > len_ - pos_) {
      failed_ = true;
      return;
    }
    for (size_t i = 0; i < n; ++i) out[i] = buf_[pos_ + i];
    pos_ += n;
  }
  const uint8_t* buf_;
  size_t len_;
  size_t pos_ = 0;
  bool failed_ = false;
};

// Writes one whole frame into out; returns its length, or 0 when the payload
// is oversized or out is too small.
size_t encode_frame(Type type, const uint8_t* payload, size_t len, uint8_t* out, size_t cap);

struct FrameView {
  Type type;
  const uint8_t* payload;
  uint16_t len;
};

struct DecoderStats {
  uint32_t frames = 0;
  uint32_t bad_crc = 0;
  uint32_t oversized = 0;
  uint32_t skipped_bytes = 0;  // bytes discarded while hunting for a sync
};

enum class DecodeResult : uint8_t { ok, need_more, bad_sync, oversized, bad_crc };

// Decodes one frame from the start of buf without copying. On ok, *used is
// the frame's length. Never reads past buf+len.
DecodeResult decode_frame(const uint8_t* buf, size_t len, FrameView& out, size_t* used);

// Stream decoder: push bytes as they arrive, take frames out one at a time.
// A corrupt frame is dropped and counted; decoding resumes at the next sync.
class FrameDecoder {
 public:
  // Appends up to len bytes; returns how many were taken (buffer space).
  size_t push(const uint8_t* data, size_t len);
  // Space for a direct read into the buffer, then commit(n) what was read.
  uint8_t* write_ptr() { return buf_ + fill_; }
  size_t write_space() const { return sizeof(buf_) - fill_; }
  void commit(size_t n) { fill_ += n; }
  // The next complete frame, valid until the next call to next() or push().
  bool next(FrameView& out);
  const DecoderStats& stats() const { return stats_; }

 private:
  uint8_t buf_[2 * kMaxFrame];
  size_t fill_ = 0;
  size_t consumed_ = 0;  // bytes of the last returned frame still in buf_
  DecoderStats stats_;
};

}  // namespace hal::wire
