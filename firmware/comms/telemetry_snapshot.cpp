// The telemetry snapshot codec: two loops over kSnapshotFields.
#include "firmware/comms/telemetry_snapshot.hpp"

namespace swarmsat::comms {
namespace {

void write_be(uint8_t* p, size_t n, uint64_t v) {
  for (size_t i = n; i-- > 0;) {
    p[i] = static_cast<uint8_t>(v);
    v >>= 8;
  }
}

uint64_t read_be(const uint8_t* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

// The field's value as the raw bytes hold it (two's complement for signed).
uint64_t raw_of(const SnapshotField& f, const TelemetrySnapshot& s) {
  using T = SnapshotField::Type;
  switch (f.type) {
    case T::u8: return s.*(f.u8);
    case T::u16: return s.*(f.u16);
    case T::u32: return s.*(f.u32);
    case T::u64: return s.*(f.u64);
    case T::i16: return static_cast<uint16_t>(s.*(f.i16));
    case T::i64: return static_cast<uint64_t>(s.*(f.i64));
    case T::u16_at: return (s.*(f.u16_array))[f.index];
  }
  return 0;
}

void set_from_raw(const SnapshotField& f, uint64_t raw, TelemetrySnapshot& s) {
  using T = SnapshotField::Type;
  switch (f.type) {
    case T::u8: s.*(f.u8) = static_cast<uint8_t>(raw); break;
    case T::u16: s.*(f.u16) = static_cast<uint16_t>(raw); break;
    case T::u32: s.*(f.u32) = static_cast<uint32_t>(raw); break;
    case T::u64: s.*(f.u64) = raw; break;
    case T::i16: s.*(f.i16) = static_cast<int16_t>(static_cast<uint16_t>(raw)); break;
    case T::i64: s.*(f.i64) = static_cast<int64_t>(raw); break;
    case T::u16_at: (s.*(f.u16_array))[f.index] = static_cast<uint16_t>(raw); break;
  }
}

}  // namespace

Status encode_snapshot(const TelemetrySnapshot& s, uint8_t* out, size_t cap) {
  if (out == nullptr) return Status::invalid_argument;
  if (cap < kTelemetrySnapshotSize) return Status::overflow;
  for (const SnapshotField& f : kSnapshotFields) write_be(out + f.offset, f.size, raw_of(f, s));
  return Status::ok;
}

Result<TelemetrySnapshot> decode_snapshot(const uint8_t* bytes, size_t len) {
  if (bytes == nullptr || len != kTelemetrySnapshotSize) return Status::invalid_argument;
  if (bytes[0] != kTelemetrySnapshotFormat) return Status::not_supported;
  TelemetrySnapshot s;
  for (const SnapshotField& f : kSnapshotFields)
    set_from_raw(f, read_be(bytes + f.offset, f.size), s);
  return s;
}

}  // namespace swarmsat::comms
