#include "hal/wire/codec.hpp"

#include "hal/crc.hpp"

namespace hal::wire {

size_t encode_frame(Type type, const uint8_t* payload, size_t len, uint8_t* out, size_t cap) {
  if (len > kMaxPayload || cap < kHeaderSize + len + kTrailerSize) return 0;
  out[0] = kSync;
  out[1] = static_cast<uint8_t>(type);
  out[2] = static_cast<uint8_t>(len);
  out[3] = static_cast<uint8_t>(len >> 8);
  for (size_t i = 0; i < len; ++i) out[kHeaderSize + i] = payload[i];
  const uint16_t crc = crc16_ccitt(out + 1, kHeaderSize - 1 + len);
  out[kHeaderSize + len] = static_cast<uint8_t>(crc);
  out[kHeaderSize + len + 1] = static_cast<uint8_t>(crc >> 8);
  return kHeaderSize + len + kTrailerSize;
}

DecodeResult decode_frame(const uint8_t* buf, size_t len, FrameView& out, size_t* used) {
  if (len == 0) return DecodeResult::need_more;
  if (buf[0] != kSync) return DecodeResult::bad_sync;
  if (len < kHeaderSize) return DecodeResult::need_more;
  const size_t plen = size_t(buf[2]) | (size_t(buf[3]) << 8);
  if (plen > kMaxPayload) return DecodeResult::oversized;
  const size_t total = kHeaderSize + plen + kTrailerSize;
  if (len < total) return DecodeResult::need_more;
  const uint16_t want = uint16_t(buf[kHeaderSize + plen] | (buf[kHeaderSize + plen + 1] << 8));
  if (crc16_ccitt(buf + 1, kHeaderSize - 1 + plen) != want) return DecodeResult::bad_crc;
  out.type = static_cast<Type>(buf[1]);
  out.payload = buf + kHeaderSize;
  out.len = static_cast<uint16_t>(plen);
  if (used) *used = total;
  return DecodeResult::ok;
}

size_t FrameDecoder::push(const uint8_t* data, size_t len) {
  if (consumed_) {  // the previous frame's bytes are no longer needed
    for (size_t i = consumed_; i < fill_; ++i) buf_[i - consumed_] = buf_[i];
    fill_ -= consumed_;
    consumed_ = 0;
  }
  size_t n = len < write_space() ? len : write_space();
  for (size_t i = 0; i < n; ++i) buf_[fill_ + i] = data[i];
  fill_ += n;
  return n;
}

bool FrameDecoder::next(FrameView& out) {
  if (consumed_) push(nullptr, 0);
  size_t start = 0;
  bool found = false;
  while (start < fill_) {
    size_t used = 0;
    const DecodeResult r = decode_frame(buf_ + start, fill_ - start, out, &used);
    if (r == DecodeResult::ok) {
      ++stats_.frames;
      consumed_ = start + used;
      found = true;
      break;
    }
    if (r == DecodeResult::need_more) break;
    if (r == DecodeResult::bad_crc) ++stats_.bad_crc;
    if (r == DecodeResult::oversized) ++stats_.oversized;
    // Drop this sync byte (or junk byte) and hunt for the next sync.
    ++start;
    ++stats_.skipped_bytes;
    while (start < fill_ && buf_[start] != kSync) {
      ++start;
      ++stats_.skipped_bytes;
    }
  }
  if (!found && start > 0) {
    for (size_t i = start; i < fill_; ++i) buf_[i - start] = buf_[i];
    fill_ -= start;
  }
  if (!found && fill_ == sizeof(buf_)) {
    // Cannot happen with a valid header (a frame fits twice); guard anyway.
    fill_ = 0;
  }
  return found;
}

}  // namespace hal::wire
