#include "firmware/log/log_record.hpp"

#include <bit>

#include "firmware/core/crc.hpp"
#include "firmware/core/endian.hpp"

namespace swarmsat::flight_log {

namespace {

constexpr size_t kCrcOffset = 12;  // record and sector header: CRC-32 at bytes 12..15

void store_le16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
uint16_t load_le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
void store_le48(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 6; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint64_t load_le48(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 5; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

uint32_t record_crc(const uint8_t* header_bytes, const uint8_t* payload, size_t len) {
  uint32_t c = crc32_update(crc32_init(), header_bytes, kCrcOffset);
  c = crc32_update(c, payload, len);
  return crc32_final(c);
}

}  // namespace

size_t encode_record(uint8_t type, uint32_t seq, uint64_t timestamp_ms, const uint8_t* payload,
                     size_t len, uint8_t* out, size_t cap) {
  if (type < 1 || type > kMaxRecordType || len > kMaxPayload || timestamp_ms > kMaxTimestampMs ||
      (payload == nullptr && len != 0) || out == nullptr || cap < kRecordHeaderSize + len)
    return 0;
  out[0] = static_cast<uint8_t>(kRecordTag | type);
  out[1] = static_cast<uint8_t>(len);
  store_le32(out + 2, seq);
  store_le48(out + 6, timestamp_ms);
  for (size_t i = 0; i < len; ++i) out[kRecordHeaderSize + i] = payload[i];
  store_le32(out + kCrcOffset, record_crc(out, out + kRecordHeaderSize, len));
  return kRecordHeaderSize + len;
}

bool parse_record_header(const uint8_t* in, RecordHeader& h) {
  if ((in[0] & 0xF0) != kRecordTag) return false;
  const uint8_t type = in[0] & 0x0F;
  if (type == 0 || in[1] > kMaxPayload) return false;
  h.type = type;
  h.length = in[1];
  h.seq = load_le32(in + 2);
  h.timestamp_ms = load_le48(in + 6);
  h.crc = load_le32(in + kCrcOffset);
  return true;
}

bool record_crc_ok(const RecordHeader& h, const uint8_t* header_bytes, const uint8_t* payload) {
  return record_crc(header_bytes, payload, h.length) == h.crc;
}

bool decode_record(const uint8_t* in, size_t avail, RecordHeader& h, const uint8_t** payload) {
  if (in == nullptr || avail < kRecordHeaderSize) return false;
  RecordHeader tmp;
  if (!parse_record_header(in, tmp)) return false;
  if (avail < tmp.size()) return false;
  if (!record_crc_ok(tmp, in, in + kRecordHeaderSize)) return false;
  h = tmp;
  if (payload) *payload = in + kRecordHeaderSize;
  return true;
}

void encode_sector_header(uint32_t epoch, uint8_t sector_log2, uint8_t out[kSectorHeaderSize]) {
  store_le32(out, kSectorMagic);
  out[4] = kLogFormatVersion;
  out[5] = sector_log2;
  out[6] = 0xFF;  // reserved, left erased
  out[7] = 0xFF;
  store_le32(out + 8, epoch);
  store_le32(out + kCrcOffset, crc32(out, kCrcOffset));
}

bool decode_sector_header(const uint8_t in[kSectorHeaderSize], uint8_t sector_log2, uint32_t& epoch) {
  if (load_le32(in) != kSectorMagic || in[4] != kLogFormatVersion || in[5] != sector_log2 ||
      in[6] != 0xFF || in[7] != 0xFF)
    return false;
  if (crc32(in, kCrcOffset) != load_le32(in + kCrcOffset)) return false;
  epoch = load_le32(in + 8);
  return true;
}

// --- payloads --------------------------------------------------------------------

void encode_power_sample(const PowerSample& p, uint8_t out[kPowerSampleSize]) {
  store_le16(out + 0, p.battery_mv);
  store_le16(out + 2, static_cast<uint16_t>(p.battery_ma));
  store_le16(out + 4, p.solar_mv);
  store_le16(out + 6, p.solar_ma);
  store_le16(out + 8, p.bus_mv);
  store_le16(out + 10, static_cast<uint16_t>(p.battery_temp_cc));
  out[12] = p.mode;
  out[13] = p.flags;
}

bool decode_power_sample(const uint8_t* in, size_t len, PowerSample& p) {
  if (in == nullptr || len < kPowerSampleSize) return false;
  p.battery_mv = load_le16(in + 0);
  p.battery_ma = static_cast<int16_t>(load_le16(in + 2));
  p.solar_mv = load_le16(in + 4);
  p.solar_ma = load_le16(in + 6);
  p.bus_mv = load_le16(in + 8);
  p.battery_temp_cc = static_cast<int16_t>(load_le16(in + 10));
  p.mode = in[12];
  p.flags = in[13];
  return true;
}

void encode_dosimeter_sample(const DosimeterSample& d, uint8_t out[kDosimeterSampleSize]) {
  out[0] = d.channel;
  out[1] = d.flags;
  store_le16(out + 2, d.raw_mv);
  store_le32(out + 4, d.dose_ugy);
  store_le16(out + 8, static_cast<uint16_t>(d.sensor_temp_cc));
  store_le16(out + 10, d.rate_ugy_per_h);
}

bool decode_dosimeter_sample(const uint8_t* in, size_t len, DosimeterSample& d) {
  if (in == nullptr || len < kDosimeterSampleSize) return false;
  d.channel = in[0];
  d.flags = in[1];
  d.raw_mv = load_le16(in + 2);
  d.dose_ugy = load_le32(in + 4);
  d.sensor_temp_cc = static_cast<int16_t>(load_le16(in + 8));
  d.rate_ugy_per_h = load_le16(in + 10);
  return true;
}

namespace {
void store_le64(uint8_t* p, uint64_t v) {
  store_le32(p, static_cast<uint32_t>(v));
  store_le32(p + 4, static_cast<uint32_t>(v >> 32));
}
uint64_t load_le64(const uint8_t* p) { return load_le32(p) | (uint64_t{load_le32(p + 4)} << 32); }
void store_f32(uint8_t* p, float f) { store_le32(p, std::bit_cast<uint32_t>(f)); }
float load_f32(const uint8_t* p) { return std::bit_cast<float>(load_le32(p)); }
}  // namespace

void encode_nav_state(const NavStateRecord& n, uint8_t out[kNavStateSize]) {
  store_le64(out, n.gps_ms);
  for (int i = 0; i < 3; ++i) {
    store_le32(out + 8 + 4 * i, static_cast<uint32_t>(n.pos_cm[i]));
    store_le32(out + 20 + 4 * i, static_cast<uint32_t>(n.vel_mm_s[i]));
  }
  store_f32(out + 32, n.drag_b);
  store_f32(out + 36, n.srp_c);
  for (int i = 0; i < 8; ++i) store_f32(out + 40 + 4 * i, n.variance[i]);
  store_le16(out + 72, n.fixes);
  store_le16(out + 74, n.rejected);
}

bool decode_nav_state(const uint8_t* in, size_t len, NavStateRecord& n) {
  if (in == nullptr || len < kNavStateSize) return false;
  n.gps_ms = load_le64(in);
  for (int i = 0; i < 3; ++i) {
    n.pos_cm[i] = static_cast<int32_t>(load_le32(in + 8 + 4 * i));
    n.vel_mm_s[i] = static_cast<int32_t>(load_le32(in + 20 + 4 * i));
  }
  n.drag_b = load_f32(in + 32);
  n.srp_c = load_f32(in + 36);
  for (int i = 0; i < 8; ++i) n.variance[i] = load_f32(in + 40 + 4 * i);
  n.fixes = load_le16(in + 72);
  n.rejected = load_le16(in + 74);
  return true;
}

void encode_range(const RangeRecord& r, uint8_t out[kRangeRecordSize]) {
  store_le48(out, r.gps_ms);
  out[6] = r.peer;
  out[7] = r.sf;
  out[8] = r.bw;
  out[9] = r.flags;
  store_le32(out + 10, static_cast<uint32_t>(r.raw));
  store_le32(out + 14, static_cast<uint32_t>(r.distance_mm));
  store_le32(out + 18, static_cast<uint32_t>(r.calibrated_mm));
  store_le32(out + 22, static_cast<uint32_t>(r.reference_mm));
  store_f32(out + 26, r.rssi_dbm);
  store_le32(out + 30, static_cast<uint32_t>(r.freq_error_hz));
  store_le16(out + 34, r.calibration);
}

bool decode_range(const uint8_t* in, size_t len, RangeRecord& r) {
  if (in == nullptr || len < kRangeRecordSize) return false;
  r.gps_ms = load_le48(in);
  r.peer = in[6];
  r.sf = in[7];
  r.bw = in[8];
  r.flags = in[9];
  r.raw = static_cast<int32_t>(load_le32(in + 10));
  r.distance_mm = static_cast<int32_t>(load_le32(in + 14));
  r.calibrated_mm = static_cast<int32_t>(load_le32(in + 18));
  r.reference_mm = static_cast<int32_t>(load_le32(in + 22));
  r.rssi_dbm = load_f32(in + 26);
  r.freq_error_hz = static_cast<int32_t>(load_le32(in + 30));
  r.calibration = load_le16(in + 34);
  return true;
}

size_t encode_event(const EventRecord& e, uint8_t* out, size_t cap) {
  if (e.text_len > kMaxEventText || static_cast<uint8_t>(e.severity) > 4 || out == nullptr ||
      cap < kEventFixedSize + e.text_len)
    return 0;
  store_le16(out + 0, e.code);
  out[2] = static_cast<uint8_t>(e.severity);
  out[3] = e.source;
  store_le32(out + 4, e.arg0);
  store_le32(out + 8, e.arg1);
  for (size_t i = 0; i < e.text_len; ++i) out[kEventFixedSize + i] = static_cast<uint8_t>(e.text[i]);
  return kEventFixedSize + e.text_len;
}

bool decode_event(const uint8_t* in, size_t len, EventRecord& e) {
  if (in == nullptr || len < kEventFixedSize || len - kEventFixedSize > kMaxEventText || in[2] > 4)
    return false;
  e.code = load_le16(in + 0);
  e.severity = static_cast<EventSeverity>(in[2]);
  e.source = in[3];
  e.arg0 = load_le32(in + 4);
  e.arg1 = load_le32(in + 8);
  e.text_len = static_cast<uint8_t>(len - kEventFixedSize);
  for (size_t i = 0; i < kMaxEventText; ++i)
    e.text[i] = i < e.text_len ? static_cast<char>(in[kEventFixedSize + i]) : '\0';
  return true;
}

}  // namespace swarmsat::flight_log
