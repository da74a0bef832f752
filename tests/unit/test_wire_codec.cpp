// hal/wire/codec.hpp: framing of the simulator bus. Built with ASan/UBSan
// (codec.cpp is compiled into this test), and every truncated input is handed
// over in a heap block of exactly its size, so a read past the end fails.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "hal/crc.hpp"
#include "hal/wire/codec.hpp"

namespace {

using hal::wire::decode_frame;
using hal::wire::DecodeResult;
using hal::wire::encode_frame;
using hal::wire::FrameDecoder;
using hal::wire::FrameView;
using hal::wire::kMaxFrame;
using hal::wire::kMaxPayload;
using hal::wire::Reader;
using hal::wire::Type;
using hal::wire::Writer;
using Bytes = std::vector<uint8_t>;

// WAIT(until = 0x0000000100000002, mask = 0x80000001), derived by hand:
// sync, type 0x52, len 12 LE, u64 LE, u32 LE, then CRC-16/CCITT-FALSE over
// type..payload (0xD752, computed once with an independent implementation).
const Bytes kWaitFrame = {0xA5, 0x52, 0x0C, 0x00,                          // header
                          0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00,  // until
                          0x01, 0x00, 0x00, 0x80,                          // mask
                          0x52, 0xD7};                                     // crc LE
// WDT_KICK: no payload. Its CRC (0xA562) happens to contain the sync byte.
const Bytes kKickFrame = {0xA5, 0x51, 0x00, 0x00, 0x62, 0xA5};

Bytes encode(Type t, const Bytes& payload) {
  Bytes out(kMaxFrame + 8);
  const size_t n = encode_frame(t, payload.data(), payload.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

Bytes wait_payload(uint64_t until, uint32_t mask) {
  uint8_t buf[12];
  Writer w(buf, sizeof(buf));
  w.u64(until);
  w.u32(mask);
  EXPECT_FALSE(w.failed());
  return Bytes(buf, buf + w.size());
}

// Decodes `len` bytes held in a heap block of exactly that size.
DecodeResult decode_exact(const uint8_t* src, size_t len, FrameView& out, size_t* used) {
  std::unique_ptr<uint8_t[]> block(new uint8_t[len == 0 ? 1 : len]);
  std::copy(src, src + len, block.get());
  const uint8_t* p = len == 0 ? block.get() + 1 : block.get();  // len 0: one past the end
  const DecodeResult r = decode_frame(p, len, out, used);
  return r;
}

std::vector<Bytes> drain(FrameDecoder& d, std::vector<Type>* types = nullptr) {
  std::vector<Bytes> out;
  FrameView f{};
  while (d.next(f)) {
    out.emplace_back(f.payload, f.payload + f.len);
    if (types) types->push_back(f.type);
  }
  return out;
}

// ------------------------------------------------------------ golden vectors

TEST(WireCodec, WaitFrameGoldenVector) {
  EXPECT_EQ(encode(Type::wait, wait_payload(0x0000000100000002ull, 0x80000001u)), kWaitFrame);
  // The pinned CRC is the CRC of the bytes it covers.
  const uint16_t crc = hal::crc16_ccitt(kWaitFrame.data() + 1, 3 + 12);
  EXPECT_EQ(crc, 0xD752);
}

TEST(WireCodec, EmptyPayloadGoldenVector) {
  EXPECT_EQ(encode(Type::wdt_kick, {}), kKickFrame);
  EXPECT_EQ(hal::crc16_ccitt(kKickFrame.data() + 1, 3), 0xA562);
}

TEST(WireCodec, GoldenFramesDecode) {
  FrameView f{};
  size_t used = 0;
  ASSERT_EQ(decode_exact(kWaitFrame.data(), kWaitFrame.size(), f, &used), DecodeResult::ok);
  EXPECT_EQ(used, kWaitFrame.size());
  ASSERT_EQ(decode_frame(kWaitFrame.data(), kWaitFrame.size(), f, &used), DecodeResult::ok);
  EXPECT_EQ(f.type, Type::wait);
  ASSERT_EQ(f.len, 12);
  Reader r(f.payload, f.len);
  EXPECT_EQ(r.u64(), 0x0000000100000002ull);
  EXPECT_EQ(r.u32(), 0x80000001u);
  EXPECT_FALSE(r.failed());
  EXPECT_EQ(r.remaining(), 0u);
  ASSERT_EQ(decode_frame(kKickFrame.data(), kKickFrame.size(), f, &used), DecodeResult::ok);
  EXPECT_EQ(f.type, Type::wdt_kick);
  EXPECT_EQ(f.len, 0);
  EXPECT_EQ(used, 6u);
}

// ----------------------------------------------------------------- round trip

TEST(WireCodec, RoundTripsPayloadSizesUpToTheMaximum) {
  for (size_t len : {size_t{0}, size_t{1}, size_t{2}, size_t{255}, size_t{256}, size_t{1000},
                     kMaxPayload}) {
    Bytes payload(len);
    for (size_t i = 0; i < len; ++i) payload[i] = static_cast<uint8_t>(i * 31 + len);
    const Bytes frame = encode(Type::store_data, payload);
    ASSERT_EQ(frame.size(), len + 6) << len;
    FrameView f{};
    size_t used = 0;
    ASSERT_EQ(decode_exact(frame.data(), frame.size(), f, &used), DecodeResult::ok) << len;
    EXPECT_EQ(used, frame.size());
    FrameDecoder d;
    ASSERT_EQ(d.push(frame.data(), frame.size()), frame.size());
    std::vector<Type> types;
    const auto got = drain(d, &types);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(types[0], Type::store_data);
    EXPECT_EQ(got[0], payload);
  }
}

TEST(WireCodec, EncoderRefusesOversizedPayloadsAndSmallBuffers) {
  Bytes payload(kMaxPayload + 1, 0x11);
  Bytes out(kMaxFrame + 16, 0xEE);
  EXPECT_EQ(encode_frame(Type::uart_write, payload.data(), payload.size(), out.data(), out.size()), 0u);
  EXPECT_EQ(out[0], 0xEE);  // nothing written
  // One byte short of the frame.
  EXPECT_EQ(encode_frame(Type::uart_write, payload.data(), 10, out.data(), 15), 0u);
  EXPECT_EQ(out[0], 0xEE);
  EXPECT_EQ(encode_frame(Type::uart_write, payload.data(), 10, out.data(), 16), 16u);
}

// --------------------------------------------------------------- rejections

TEST(WireCodec, EverySingleBitFlipIsRejected) {
  const Bytes good = kWaitFrame;
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {
    SCOPED_TRACE(testing::Message() << "bit " << bit << " (byte " << bit / 8 << ")");
    Bytes bad = good;
    bad[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    FrameView f{};
    size_t used = 0;
    EXPECT_NE(decode_exact(bad.data(), bad.size(), f, &used), DecodeResult::ok);

    // The stream decoder drops it, counts it, and finds the good frames after
    // it (a flipped length may first make it wait for more bytes).
    FrameDecoder d;
    ASSERT_EQ(d.push(bad.data(), bad.size()), bad.size());
    EXPECT_TRUE(drain(d).empty());
    constexpr int kGood = 70;  // more bytes than the longest frame a bad length can claim
    for (int i = 0; i < kGood; ++i) ASSERT_EQ(d.push(good.data(), good.size()), good.size());
    std::vector<Type> types;
    const auto got = drain(d, &types);
    EXPECT_EQ(got.size(), static_cast<size_t>(kGood));
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(types[i], Type::wait);
      EXPECT_EQ(got[i], Bytes(good.begin() + 4, good.end() - 2));
    }
    const auto& s = d.stats();
    EXPECT_EQ(s.frames, static_cast<uint32_t>(kGood));
    if (bit / 8 == 0) {
      EXPECT_GE(s.skipped_bytes, 1u);  // no sync: junk
    } else {
      EXPECT_EQ(s.bad_crc + s.oversized, 1u);
      EXPECT_GE(s.skipped_bytes, 1u);
    }
  }
}

TEST(WireCodec, OversizedLengthIsRejectedFromTheHeaderAlone) {
  const Bytes header = {0xA5, 0x21, 0x01, 0x04};  // len 0x0401 = 1025
  FrameView f{};
  EXPECT_EQ(decode_exact(header.data(), header.size(), f, nullptr), DecodeResult::oversized);
  const Bytes max_header = {0xA5, 0x21, 0xFF, 0xFF};
  EXPECT_EQ(decode_exact(max_header.data(), max_header.size(), f, nullptr), DecodeResult::oversized);
  const Bytes ok_header = {0xA5, 0x21, 0x00, 0x04};  // exactly kMaxPayload: wait for it
  EXPECT_EQ(decode_exact(ok_header.data(), ok_header.size(), f, nullptr), DecodeResult::need_more);

  FrameDecoder d;
  d.push(header.data(), header.size());
  d.push(kKickFrame.data(), kKickFrame.size());
  std::vector<Type> types;
  EXPECT_EQ(drain(d, &types).size(), 1u);
  ASSERT_EQ(types.size(), 1u);
  EXPECT_EQ(types[0], Type::wdt_kick);
  EXPECT_EQ(d.stats().oversized, 1u);
  EXPECT_EQ(d.stats().skipped_bytes, 4u);
}

TEST(WireCodec, TruncatedFramesNeedMoreAndAreNeverReadPastTheirEnd) {
  Bytes big(300);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i);
  for (const Bytes& frame : {kWaitFrame, kKickFrame, encode(Type::spi_data, big)}) {
    for (size_t n = 0; n < frame.size(); ++n) {
      FrameView f{};
      size_t used = 12345;
      EXPECT_EQ(decode_exact(frame.data(), n, f, &used), DecodeResult::need_more) << "prefix " << n;
      EXPECT_EQ(used, 12345u);
    }
    FrameView f{};
    EXPECT_EQ(decode_exact(frame.data(), frame.size(), f, nullptr), DecodeResult::ok);
  }
}

TEST(WireCodec, JunkBeforeAFrameIsSkippedAndCounted) {
  const Bytes junk = {0x00, 0x11, 0x22, 0xFF, 0x5A};
  FrameView f{};
  EXPECT_EQ(decode_exact(junk.data(), junk.size(), f, nullptr), DecodeResult::bad_sync);
  FrameDecoder d;
  Bytes stream = junk;
  stream.insert(stream.end(), kWaitFrame.begin(), kWaitFrame.end());
  d.push(stream.data(), stream.size());
  const auto got = drain(d);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], Bytes(kWaitFrame.begin() + 4, kWaitFrame.end() - 2));
  EXPECT_EQ(d.stats().skipped_bytes, junk.size());
  EXPECT_EQ(d.stats().bad_crc, 0u);
  EXPECT_EQ(d.stats().frames, 1u);
}

TEST(WireCodec, AStraySyncByteInJunkCostsOnlyItself) {
  // A lone 0xA5 whose "header" fails the CRC must not eat the real frame.
  FrameDecoder d;
  Bytes stream = {0xA5, 0x01};
  stream.insert(stream.end(), kKickFrame.begin(), kKickFrame.end());
  stream.insert(stream.end(), kWaitFrame.begin(), kWaitFrame.end());
  d.push(stream.data(), stream.size());
  std::vector<Type> types;
  drain(d, &types);
  EXPECT_EQ(types, (std::vector<Type>{Type::wdt_kick, Type::wait}));
}

TEST(WireCodec, TwoFramesInOnePush) {
  FrameDecoder d;
  Bytes stream = kWaitFrame;
  stream.insert(stream.end(), kKickFrame.begin(), kKickFrame.end());
  ASSERT_EQ(d.push(stream.data(), stream.size()), stream.size());
  FrameView f{};
  ASSERT_TRUE(d.next(f));
  EXPECT_EQ(f.type, Type::wait);
  EXPECT_EQ(f.len, 12);
  ASSERT_TRUE(d.next(f));
  EXPECT_EQ(f.type, Type::wdt_kick);
  EXPECT_EQ(f.len, 0);
  EXPECT_FALSE(d.next(f));
  EXPECT_EQ(d.stats().frames, 2u);
  EXPECT_EQ(d.stats().skipped_bytes, 0u);
}

TEST(WireCodec, FrameSplitByteByByte) {
  Bytes payload(200);
  for (size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<uint8_t>(0xA5 ^ i);
  const Bytes frame = encode(Type::uart_write, payload);
  FrameDecoder d;
  FrameView f{};
  for (int round = 0; round < 3; ++round) {
    for (size_t i = 0; i < frame.size(); ++i) {
      ASSERT_EQ(d.push(&frame[i], 1), 1u);
      const bool got = d.next(f);
      ASSERT_EQ(got, i + 1 == frame.size()) << "after byte " << i;
    }
    EXPECT_EQ(f.type, Type::uart_write);
    EXPECT_EQ(Bytes(f.payload, f.payload + f.len), payload);
  }
  EXPECT_EQ(d.stats().frames, 3u);
  EXPECT_EQ(d.stats().skipped_bytes, 0u);
}

TEST(WireCodec, DirectReadsThroughWritePtrAndCommit) {
  FrameDecoder d;
  Bytes stream = kKickFrame;
  stream.insert(stream.end(), kWaitFrame.begin(), kWaitFrame.end());
  size_t off = 0;
  std::vector<Type> types;
  while (off < stream.size()) {
    const size_t n = std::min<size_t>(5, stream.size() - off);
    ASSERT_GE(d.write_space(), n);
    std::copy_n(stream.begin() + off, n, d.write_ptr());
    d.commit(n);
    off += n;
    drain(d, &types);
  }
  EXPECT_EQ(types, (std::vector<Type>{Type::wdt_kick, Type::wait}));
}

TEST(WireCodec, DecoderTakesOnlyWhatFits) {
  FrameDecoder d;
  Bytes junk(3 * kMaxFrame, 0x00);
  const size_t taken = d.push(junk.data(), junk.size());
  EXPECT_EQ(taken, 2 * kMaxFrame);
  FrameView f{};
  EXPECT_FALSE(d.next(f));  // all junk: dropped, room again
  EXPECT_EQ(d.stats().skipped_bytes, taken);
  EXPECT_EQ(d.push(kKickFrame.data(), kKickFrame.size()), kKickFrame.size());
  EXPECT_TRUE(d.next(f));
}

// ------------------------------------------------------------ Writer, Reader

TEST(WireWriter, LittleEndian) {
  uint8_t buf[15];
  Writer w(buf, sizeof(buf));
  w.u8(0x01);
  w.u16(0x0302);
  w.u32(0x07060504);
  w.u64(0x0F0E0D0C0B0A0908ull);
  ASSERT_FALSE(w.failed());
  ASSERT_EQ(w.size(), 15u);
  for (uint8_t i = 0; i < 15; ++i) EXPECT_EQ(buf[i], i + 1);
  EXPECT_EQ(w.data(), buf);
}

TEST(WireWriter, NullBytesWriteZeros) {
  uint8_t buf[4] = {9, 9, 9, 9};
  Writer w(buf, sizeof(buf));
  w.bytes(nullptr, 3);
  EXPECT_EQ(w.size(), 3u);
  EXPECT_EQ(buf[0], 0);
  EXPECT_EQ(buf[2], 0);
  EXPECT_EQ(buf[3], 9);
}

TEST(WireWriter, OverflowSetsFailedAndWritesNothingMore) {
  uint8_t buf[8];
  std::fill(std::begin(buf), std::end(buf), 0xEE);
  Writer w(buf, 5);
  w.u16(0x1111);
  EXPECT_FALSE(w.failed());
  w.u32(0x22222222);  // 4 > 3 left
  EXPECT_TRUE(w.failed());
  EXPECT_EQ(w.size(), 2u);
  EXPECT_EQ(buf[2], 0xEE);  // not even partly written
  w.u8(0x33);  // would fit, but the writer has failed
  EXPECT_EQ(w.size(), 2u);
  EXPECT_EQ(buf[2], 0xEE);
  EXPECT_EQ(buf[5], 0xEE);
}

TEST(WireReader, LittleEndianAndRemaining) {
  const uint8_t buf[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  Reader r(buf, sizeof(buf));
  EXPECT_EQ(r.u8(), 0x01);
  EXPECT_EQ(r.u16(), 0x0302);
  EXPECT_EQ(r.u32(), 0x07060504u);
  EXPECT_EQ(r.remaining(), 8u);
  EXPECT_EQ(r.rest(), buf + 7);
  EXPECT_EQ(r.u64(), 0x0F0E0D0C0B0A0908ull);
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_FALSE(r.failed());
}

TEST(WireReader, PastTheEndFailsAndReturnsZeros) {
  std::unique_ptr<uint8_t[]> buf(new uint8_t[3]{0xAA, 0xBB, 0xCC});
  Reader r(buf.get(), 3);
  EXPECT_EQ(r.u16(), 0xBBAA);
  EXPECT_EQ(r.u32(), 0u);  // only one byte left
  EXPECT_TRUE(r.failed());
  EXPECT_EQ(r.u8(), 0u);  // sticky, even though a byte remains
  EXPECT_EQ(r.u64(), 0u);
  EXPECT_EQ(r.bytes(1), nullptr);
  Reader e(buf.get(), 0);
  EXPECT_EQ(e.u8(), 0u);
  EXPECT_TRUE(e.failed());
}

TEST(WireReader, BytesPointsIntoTheBuffer) {
  const uint8_t buf[] = {1, 2, 3, 4, 5};
  Reader r(buf, sizeof(buf));
  EXPECT_EQ(r.bytes(2), buf);
  EXPECT_EQ(r.bytes(0), buf + 2);
  EXPECT_EQ(r.bytes(3), buf + 2);
  EXPECT_EQ(r.bytes(1), nullptr);
  EXPECT_TRUE(r.failed());
}

}  // namespace
