// firmware/log/log_record: the flight log's byte formats against the golden
// vectors of docs/formats/log-records.md (derived there with Python's
// zlib.crc32), both ways, and the rejection of anything that is not a
// record.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/log/log_record.hpp"
#include "hal/crc.hpp"
#include "support/hex.hpp"

namespace {

namespace fl = swarmsat::flight_log;
using swarmsat::test::hex;
using swarmsat::test::unhex;
using Bytes = std::vector<uint8_t>;

// --- the golden vectors of docs/formats/log-records.md ---------------------------
const char* const kPowerRecord =
    "a5 0e 01 00 00 00 87 d6 12 00 00 00 7a 30 d3 2a"
    "b5 1d b4 00 a4 1f a4 01 e4 0c 66 08 01 03";
const char* const kEventRecord =
    "a6 0f 04 03 02 01 00 5c 26 05 00 00 31 c3 e8 66"
    "02 01 02 07 ef be ad de 2a 00 00 00 77 64 74";
const char* const kDosimeterRecord =
    "a4 0c 07 00 00 00 00 00 00 00 00 00 7b fe ec 21"
    "00 00 d2 04 f0 49 02 00 da fd 0c 00";
const char* const kEmptyGpsRecord = "a1 00 ff ff ff ff ff ff ff ff ff ff 32 e5 e8 74";
const char* const kSectorHeader = "53 57 4c 47 01 0c ff ff 05 00 00 00 4c f9 b4 4d";

fl::PowerSample golden_power() {
  fl::PowerSample p;
  p.battery_mv = 7605;
  p.battery_ma = 180;
  p.solar_mv = 8100;
  p.solar_ma = 420;
  p.bus_mv = 3300;
  p.battery_temp_cc = 2150;
  p.mode = 1;
  p.flags = fl::kPowerCharging | fl::kPowerSunlit;
  return p;
}

fl::EventRecord golden_event() {
  fl::EventRecord e;
  e.code = 0x0102;
  e.severity = fl::EventSeverity::warning;
  e.source = 7;
  e.arg0 = 0xDEADBEEF;
  e.arg1 = 42;
  e.text_len = 3;
  std::memcpy(e.text, "wdt", 3);
  return e;
}

fl::DosimeterSample golden_dose() {
  fl::DosimeterSample d;
  d.channel = 0;
  d.flags = 0;
  d.raw_mv = 1234;
  d.dose_ugy = 150000;
  d.sensor_temp_cc = -550;
  d.rate_ugy_per_h = 12;
  return d;
}

Bytes encode(uint8_t type, uint32_t seq, uint64_t ts, const Bytes& payload) {
  Bytes out(fl::kMaxRecordSize + 8, 0xEE);
  const size_t n = fl::encode_record(type, seq, ts, payload.data(), payload.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

TEST(LogRecordGolden, PowerSampleEncodesToTheDocumentedBytes) {
  Bytes payload(fl::kPowerSampleSize);
  fl::encode_power_sample(golden_power(), payload.data());
  EXPECT_EQ(hex(payload.data(), payload.size(), " "), "b5 1d b4 00 a4 1f a4 01 e4 0c 66 08 01 03");
  const Bytes rec = encode(static_cast<uint8_t>(fl::RecordType::power_sample), 1, 1234567, payload);
  EXPECT_EQ(rec, unhex(kPowerRecord));
}

TEST(LogRecordGolden, PowerSampleDecodesFromTheDocumentedBytes) {
  const Bytes rec = unhex(kPowerRecord);
  fl::RecordHeader h;
  const uint8_t* payload = nullptr;
  ASSERT_TRUE(fl::decode_record(rec.data(), rec.size(), h, &payload));
  EXPECT_EQ(h.type, static_cast<uint8_t>(fl::RecordType::power_sample));
  EXPECT_EQ(h.length, 14);
  EXPECT_EQ(h.seq, 1u);
  EXPECT_EQ(h.timestamp_ms, 1234567u);
  EXPECT_EQ(h.crc, 0x2AD3307Au);
  EXPECT_EQ(h.size(), rec.size());
  fl::PowerSample p;
  ASSERT_TRUE(fl::decode_power_sample(payload, h.length, p));
  const fl::PowerSample want = golden_power();
  EXPECT_EQ(p.battery_mv, want.battery_mv);
  EXPECT_EQ(p.battery_ma, want.battery_ma);
  EXPECT_EQ(p.solar_mv, want.solar_mv);
  EXPECT_EQ(p.solar_ma, want.solar_ma);
  EXPECT_EQ(p.bus_mv, want.bus_mv);
  EXPECT_EQ(p.battery_temp_cc, want.battery_temp_cc);
  EXPECT_EQ(p.mode, want.mode);
  EXPECT_EQ(p.flags, want.flags);
}

TEST(LogRecordGolden, EventBothWays) {
  uint8_t payload[fl::kEventFixedSize + fl::kMaxEventText];
  const size_t n = fl::encode_event(golden_event(), payload, sizeof payload);
  ASSERT_EQ(n, 15u);
  const Bytes rec = encode(static_cast<uint8_t>(fl::RecordType::event), 0x01020304, 86400000, Bytes(payload, payload + n));
  EXPECT_EQ(rec, unhex(kEventRecord));
  fl::RecordHeader h;
  const uint8_t* p = nullptr;
  const Bytes golden = unhex(kEventRecord);
  ASSERT_TRUE(fl::decode_record(golden.data(), golden.size(), h, &p));
  EXPECT_EQ(h.seq, 0x01020304u);
  EXPECT_EQ(h.timestamp_ms, 86400000u);
  fl::EventRecord e;
  ASSERT_TRUE(fl::decode_event(p, h.length, e));
  EXPECT_EQ(e.code, 0x0102);
  EXPECT_EQ(e.severity, fl::EventSeverity::warning);
  EXPECT_EQ(e.source, 7);
  EXPECT_EQ(e.arg0, 0xDEADBEEFu);
  EXPECT_EQ(e.arg1, 42u);
  EXPECT_EQ(std::string(e.text, e.text_len), "wdt");
}

TEST(LogRecordGolden, DosimeterBothWays) {
  uint8_t payload[fl::kDosimeterSampleSize];
  fl::encode_dosimeter_sample(golden_dose(), payload);
  const Bytes rec = encode(static_cast<uint8_t>(fl::RecordType::dosimeter), 7, 0, Bytes(payload, payload + sizeof payload));
  EXPECT_EQ(rec, unhex(kDosimeterRecord));
  const Bytes golden = unhex(kDosimeterRecord);
  fl::RecordHeader h;
  const uint8_t* p = nullptr;
  ASSERT_TRUE(fl::decode_record(golden.data(), golden.size(), h, &p));
  fl::DosimeterSample d;
  ASSERT_TRUE(fl::decode_dosimeter_sample(p, h.length, d));
  EXPECT_EQ(d.raw_mv, 1234);
  EXPECT_EQ(d.dose_ugy, 150000u);
  EXPECT_EQ(d.sensor_temp_cc, -550);
  EXPECT_EQ(d.rate_ugy_per_h, 12);
}

// nav_state (docs/formats/log-records.md), derived apart with Python's struct and zlib.crc32.
constexpr const char* kNavStateRecord =
    "a7 4c 2a 00 00 00 80 ee 36 00 00 00 ad 31 fb f6 10 b3 95 3d 59 01 00 00 87 70 a9 0c 70 c3 38 d9 "
    "69 74 5f 05 79 29 ed ff ce ca 23 00 f9 ff 6a 00 cd cc 4c 3c 21 96 8b 33 00 00 80 40 00 00 a0 40 "
    "00 00 c8 40 0a d7 23 3c 0a d7 a3 3c 8f c2 f5 3c bd 37 86 35 95 95 e6 24 3c 00 01 00";

TEST(LogRecordGolden, NavStateBothWays) {
  fl::NavStateRecord n;
  n.gps_ms = 1482796938000ull;
  n.pos_cm[0] = 212430983;
  n.pos_cm[1] = -650591376;
  n.pos_cm[2] = 90141801;
  n.vel_mm_s[0] = -1234567;
  n.vel_mm_s[1] = 2345678;
  n.vel_mm_s[2] = 7012345;
  n.drag_b = 0.0125f;
  n.srp_c = 6.5e-8f;
  const float var[8] = {4.0f, 5.0f, 6.25f, 0.01f, 0.02f, 0.03f, 1e-6f, 1e-16f};
  for (int i = 0; i < 8; ++i) n.variance[i] = var[i];
  n.fixes = 60;
  n.rejected = 1;
  uint8_t payload[fl::kNavStateSize];
  fl::encode_nav_state(n, payload);
  const Bytes rec = encode(static_cast<uint8_t>(fl::RecordType::nav_state), 42, 3600000, Bytes(payload, payload + sizeof payload));
  EXPECT_EQ(rec, unhex(kNavStateRecord));
  const Bytes golden = unhex(kNavStateRecord);
  fl::RecordHeader h;
  const uint8_t* p = nullptr;
  ASSERT_TRUE(fl::decode_record(golden.data(), golden.size(), h, &p));
  fl::NavStateRecord d;
  ASSERT_TRUE(fl::decode_nav_state(p, h.length, d));
  EXPECT_EQ(d.gps_ms, n.gps_ms);
  EXPECT_EQ(d.pos_cm[1], -650591376);
  EXPECT_EQ(d.vel_mm_s[2], 7012345);
  EXPECT_EQ(d.drag_b, 0.0125f);
  EXPECT_EQ(d.variance[7], 1e-16f);
  EXPECT_EQ(d.fixes, 60);
  EXPECT_EQ(d.rejected, 1);
  EXPECT_FALSE(fl::decode_nav_state(p, fl::kNavStateSize - 1, d));
}

// ranging (docs/formats/log-records.md), derived apart with Python's struct and zlib.crc32.
constexpr const char* kRangeRecord =
    "a2 24 d2 04 00 00 00 dd 6d 00 00 00 86 37 d9 ef 39 e0 80 f6 45 01 3b 0a 01 01 15 16 05 00 81 3f "
    "e5 00 34 a7 e4 00 aa bb e4 00 00 00 a5 c2 2e fb ff ff 35 32";

TEST(LogRecordGolden, RangeBothWays) {
  fl::RangeRecord r;
  r.gps_ms = 1400000012345ull;
  r.peer = 0x3B;
  r.sf = 10;
  r.bw = 1;  // 812.5 kHz
  r.flags = fl::kRangeFlagReference;
  r.raw = 333333;
  r.distance_mm = 15024001;
  r.calibrated_mm = 14985012;
  r.reference_mm = 14990250;
  r.rssi_dbm = -82.5f;
  r.freq_error_hz = -1234;
  r.calibration = 12853;
  uint8_t payload[fl::kRangeRecordSize];
  fl::encode_range(r, payload);
  const Bytes rec = encode(static_cast<uint8_t>(fl::RecordType::ranging), 1234, 7200000, Bytes(payload, payload + sizeof payload));
  EXPECT_EQ(rec, unhex(kRangeRecord));
  const Bytes golden = unhex(kRangeRecord);
  fl::RecordHeader h;
  const uint8_t* p = nullptr;
  ASSERT_TRUE(fl::decode_record(golden.data(), golden.size(), h, &p));
  fl::RangeRecord d;
  ASSERT_TRUE(fl::decode_range(p, h.length, d));
  EXPECT_EQ(d.gps_ms, r.gps_ms);
  EXPECT_EQ(d.peer, 0x3B);
  EXPECT_EQ(d.sf, 10);
  EXPECT_EQ(d.bw, 1);
  EXPECT_EQ(d.flags, fl::kRangeFlagReference);
  EXPECT_EQ(d.raw, 333333);
  EXPECT_EQ(d.distance_mm, 15024001);
  EXPECT_EQ(d.calibrated_mm, 14985012);
  EXPECT_EQ(d.reference_mm, 14990250);
  EXPECT_EQ(d.rssi_dbm, -82.5f);
  EXPECT_EQ(d.freq_error_hz, -1234);
  EXPECT_EQ(d.calibration, 12853);
  EXPECT_FALSE(fl::decode_range(p, fl::kRangeRecordSize - 1, d));
}

TEST(LogRecordGolden, EmptyOpaqueRecordAtTheLimitsOfSeqAndTime) {
  const Bytes rec = encode(static_cast<uint8_t>(fl::RecordType::gps_fix), 0xFFFFFFFFu, fl::kMaxTimestampMs, {});
  EXPECT_EQ(rec, unhex(kEmptyGpsRecord));
  fl::RecordHeader h;
  ASSERT_TRUE(fl::decode_record(rec.data(), rec.size(), h, nullptr));
  EXPECT_EQ(h.seq, 0xFFFFFFFFu);
  EXPECT_EQ(h.timestamp_ms, fl::kMaxTimestampMs);
  EXPECT_EQ(h.length, 0);
}

TEST(LogRecordGolden, SectorHeaderBothWays) {
  uint8_t out[fl::kSectorHeaderSize];
  fl::encode_sector_header(5, 12, out);
  EXPECT_EQ(hex(out, sizeof out, " "), kSectorHeader);
  const Bytes golden = unhex(kSectorHeader);
  uint32_t epoch = 0;
  ASSERT_TRUE(fl::decode_sector_header(golden.data(), 12, epoch));
  EXPECT_EQ(epoch, 5u);
  EXPECT_FALSE(fl::decode_sector_header(golden.data(), 13, epoch));  // another erase size
  for (size_t bit = 0; bit < 16 * 8; ++bit) {
    Bytes b = golden;
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_FALSE(fl::decode_sector_header(b.data(), 12, epoch)) << bit;
  }
  const Bytes erased(16, 0xFF), zero(16, 0x00);
  EXPECT_FALSE(fl::decode_sector_header(erased.data(), 12, epoch));
  EXPECT_FALSE(fl::decode_sector_header(zero.data(), 12, epoch));
}

TEST(LogRecordCodec, TheHeaderLayoutFieldByField) {
  const Bytes payload = {1, 2, 3};
  const Bytes r = encode(9, 0xA1B2C3D4, 0x0000123456789ABCull, payload);
  ASSERT_EQ(r.size(), 19u);
  EXPECT_EQ(r[0], 0xA9);
  EXPECT_EQ(r[1], 3);
  EXPECT_EQ(hex(&r[2], 4), "d4c3b2a1");
  EXPECT_EQ(hex(&r[6], 6), "bc9a78563412");
  Bytes crc_input(r.begin(), r.begin() + 12);
  crc_input.insert(crc_input.end(), payload.begin(), payload.end());
  const uint32_t crc = hal::crc32(crc_input.data(), crc_input.size());
  EXPECT_EQ(r[12] | r[13] << 8 | r[14] << 16 | uint32_t(r[15]) << 24, crc);
  EXPECT_EQ(Bytes(r.begin() + 16, r.end()), payload);
}

TEST(LogRecordCodec, EncodeRefusesWhatTheFormatCannotHold) {
  uint8_t out[fl::kMaxRecordSize + 1];
  const Bytes big(fl::kMaxPayload + 1, 0);
  EXPECT_EQ(fl::encode_record(0, 1, 0, nullptr, 0, out, sizeof out), 0u);   // type 0
  EXPECT_EQ(fl::encode_record(16, 1, 0, nullptr, 0, out, sizeof out), 0u);  // type 16
  EXPECT_EQ(fl::encode_record(1, 1, 0, big.data(), big.size(), out, sizeof out), 0u);
  EXPECT_EQ(fl::encode_record(1, 1, fl::kMaxTimestampMs + 1, nullptr, 0, out, sizeof out), 0u);
  EXPECT_EQ(fl::encode_record(1, 1, 0, big.data(), 10, out, 25), 0u);  // cap
  EXPECT_EQ(fl::encode_record(1, 1, 0, nullptr, 3, out, sizeof out), 0u);
  EXPECT_EQ(fl::encode_record(15, 1, 0, big.data(), fl::kMaxPayload, out, sizeof out), fl::kMaxRecordSize);
}

TEST(LogRecordCodec, DecodeRejectsEveryBitFlipErasedAndZeroedFlash) {
  const Bytes good = unhex(kEventRecord);
  fl::RecordHeader h;
  ASSERT_TRUE(fl::decode_record(good.data(), good.size(), h, nullptr));
  for (size_t bit = 0; bit < good.size() * 8; ++bit) {
    Bytes b = good;
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_FALSE(fl::decode_record(b.data(), b.size(), h, nullptr)) << bit;
  }
  EXPECT_FALSE(fl::decode_record(good.data(), good.size() - 1, h, nullptr));  // truncated
  const Bytes erased(64, 0xFF), zero(64, 0x00);
  EXPECT_FALSE(fl::decode_record(erased.data(), erased.size(), h, nullptr));
  EXPECT_FALSE(fl::decode_record(zero.data(), zero.size(), h, nullptr));
  EXPECT_FALSE(fl::parse_record_header(erased.data(), h));
  Bytes long_len = good;
  long_len[1] = fl::kMaxPayload + 1;
  EXPECT_FALSE(fl::parse_record_header(long_len.data(), h));
}

TEST(LogRecordCodec, PayloadDecodersRefuseShortPayloadsAndAcceptLongerOnes) {
  uint8_t buf[32] = {};
  fl::encode_power_sample(golden_power(), buf);
  fl::PowerSample p;
  EXPECT_FALSE(fl::decode_power_sample(buf, fl::kPowerSampleSize - 1, p));
  EXPECT_TRUE(fl::decode_power_sample(buf, fl::kPowerSampleSize + 4, p));  // a later version's extra fields
  EXPECT_EQ(p.battery_mv, 7605);
  fl::DosimeterSample d;
  EXPECT_FALSE(fl::decode_dosimeter_sample(buf, fl::kDosimeterSampleSize - 1, d));
  fl::EventRecord e = golden_event();
  EXPECT_FALSE(fl::decode_event(buf, fl::kEventFixedSize - 1, e));
  // Event text is the rest of the payload, up to kMaxEventText.
  uint8_t ev[fl::kEventFixedSize + fl::kMaxEventText + 1] = {};
  e.text_len = fl::kMaxEventText;
  std::memset(e.text, 'x', fl::kMaxEventText);
  EXPECT_EQ(fl::encode_event(e, ev, sizeof ev), fl::kEventFixedSize + fl::kMaxEventText);
  EXPECT_TRUE(fl::decode_event(ev, fl::kEventFixedSize + fl::kMaxEventText, e));
  EXPECT_FALSE(fl::decode_event(ev, fl::kEventFixedSize + fl::kMaxEventText + 1, e));
  e.text_len = fl::kMaxEventText + 1;
  EXPECT_EQ(fl::encode_event(e, ev, sizeof ev), 0u);
  e.text_len = 0;
  e.severity = static_cast<fl::EventSeverity>(5);
  EXPECT_EQ(fl::encode_event(e, ev, sizeof ev), 0u);
  ev[2] = 5;
  EXPECT_FALSE(fl::decode_event(ev, fl::kEventFixedSize, e));
}

TEST(LogRecordCodec, TypeBits) {
  EXPECT_EQ(fl::type_bit(fl::RecordType::gps_fix), 0x0002);
  EXPECT_EQ(fl::type_bit(fl::RecordType::event), 0x0040);
  EXPECT_EQ(fl::kAllTypes & fl::type_bit(uint8_t{15}), 0x8000);
  EXPECT_EQ(fl::kAllTypes & 1, 0);
}

}  // namespace
