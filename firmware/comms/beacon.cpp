// The beacon codec: loops over the field tables in beacon.hpp.
#include "firmware/comms/beacon.hpp"

namespace swarmsat::comms {
namespace {

uint64_t read_be(const uint8_t* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

void write_be(uint8_t* p, size_t n, uint64_t v) {
  for (size_t i = n; i-- > 0;) {
    p[i] = static_cast<uint8_t>(v);
    v >>= 8;
  }
}

constexpr uint64_t field_max(uint8_t width) {
  return width >= 64 ? ~uint64_t{0} : (uint64_t{1} << width) - 1;
}

uint64_t limit(uint64_t v, uint64_t max, Overflow ov) {
  if (ov == Overflow::wrap) return v & max;
  return v > max ? max : v;
}

// round((v - add) / scale) with halves away from zero, clamped to [0, max];
// NaN gives 0.
uint64_t scaled_to_raw(double v, double scale, double add, uint64_t max) {
  const double x = (v - add) / scale;
  if (!(x > 0.0)) return 0;  // negative, zero or NaN
  if (x >= static_cast<double>(max)) return max;
  return static_cast<uint64_t>(x + 0.5);
}

template <class S>
uint64_t to_raw(const FieldSpec<S>& f, const S& s) {
  using T = typename MemberRef<S>::Type;
  const uint64_t max = field_max(f.width);
  switch (f.member.type) {
    case T::u8: return limit(s.*(f.member.u8), max, f.overflow);
    case T::u32: return limit(s.*(f.member.u32), max, f.overflow);
    case T::u64: return limit(s.*(f.member.u64), max, f.overflow);
    case T::boolean: return (s.*(f.member.boolean)) ? 1u : 0u;
    case T::phase: return limit(static_cast<uint8_t>(s.*(f.member.phase)), max, f.overflow);
    case T::f64: return scaled_to_raw(s.*(f.member.f64), f.scale, f.add, max);
    case T::none: break;
  }
  return 0;
}

template <class S>
void from_raw(const FieldSpec<S>& f, uint64_t raw, S& s) {
  using T = typename MemberRef<S>::Type;
  switch (f.member.type) {
    case T::u8: s.*(f.member.u8) = static_cast<uint8_t>(raw); break;
    case T::u32: s.*(f.member.u32) = static_cast<uint32_t>(raw); break;
    case T::u64: s.*(f.member.u64) = raw; break;
    case T::boolean: s.*(f.member.boolean) = raw != 0; break;
    case T::phase: s.*(f.member.phase) = static_cast<MissionPhase>(raw); break;
    case T::f64: s.*(f.member.f64) = static_cast<double>(raw) * f.scale + f.add; break;
    case T::none: break;
  }
}

// Read-modify-write, so fields that share a byte compose.
template <class S>
void put(const FieldSpec<S>& f, uint64_t raw, uint8_t* base) {
  const uint64_t mask = field_max(f.width) << f.shift;
  uint64_t v = read_be(base + f.offset, f.size);
  v = (v & ~mask) | ((raw << f.shift) & mask);
  write_be(base + f.offset, f.size, v);
}

template <class S>
uint64_t get(const FieldSpec<S>& f, const uint8_t* base) {
  return (read_be(base + f.offset, f.size) >> f.shift) & field_max(f.width);
}

template <class S, size_t N>
void encode_fields(const FieldSpec<S> (&table)[N], const S& s, uint8_t* base) {
  for (const auto& f : table) put(f, to_raw(f, s), base);
}

template <class S, size_t N>
void decode_fields(const FieldSpec<S> (&table)[N], const uint8_t* base, S& s) {
  for (const auto& f : table) from_raw(f, get(f, base), s);
}

void encode_summary(const Summary& sm, uint8_t* base) {
  switch (sm.kind) {
    case SummaryKind::radiation: encode_fields(kRadiationFields, sm.radiation, base); break;
    case SummaryKind::range: encode_fields(kRangeFields, sm.range, base); break;
    case SummaryKind::crosslink: encode_fields(kCrosslinkFields, sm.crosslink, base); break;
    case SummaryKind::gps: encode_fields(kGpsFields, sm.gps, base); break;
    case SummaryKind::health: encode_fields(kHealthFields, sm.health, base); break;
    case SummaryKind::commands: encode_fields(kCommandFields, sm.commands, base); break;
    case SummaryKind::nav: encode_fields(kNavFields, sm.nav, base); break;
    case SummaryKind::raw:
      for (size_t i = 0; i < kBeaconSummarySize; ++i) base[i] = sm.raw[i];
      break;
  }
}

void decode_summary(const uint8_t* base, Summary& sm) {
  sm.kind = summary_kind_for(sm.selector);
  for (size_t i = 0; i < kBeaconSummarySize; ++i) sm.raw[i] = base[i];
  switch (sm.kind) {
    case SummaryKind::radiation: decode_fields(kRadiationFields, base, sm.radiation); break;
    case SummaryKind::range: decode_fields(kRangeFields, base, sm.range); break;
    case SummaryKind::crosslink: decode_fields(kCrosslinkFields, base, sm.crosslink); break;
    case SummaryKind::gps: decode_fields(kGpsFields, base, sm.gps); break;
    case SummaryKind::health: decode_fields(kHealthFields, base, sm.health); break;
    case SummaryKind::commands: decode_fields(kCommandFields, base, sm.commands); break;
    case SummaryKind::nav: decode_fields(kNavFields, base, sm.nav); break;
    case SummaryKind::raw: break;
  }
}

}  // namespace

Summary Summary::of(const RadiationSummary& r) {
  Summary s;
  s.kind = SummaryKind::radiation;
  s.selector = kSelectorRadiation;
  s.radiation = r;
  return s;
}

Summary Summary::ranging_with(uint8_t peer_id, const RangeSummary& r) {
  Summary s;
  s.selector = peer_id;
  s.kind = summary_kind_for(peer_id) == SummaryKind::range ? SummaryKind::range : SummaryKind::raw;
  s.range = r;
  return s;
}

Summary Summary::crosslink_with(uint8_t peer_id, const CrosslinkSummary& c) {
  Summary s;
  s.selector = static_cast<uint8_t>(0xF0 | (peer_id & 0x0F));
  s.kind = (summary_kind_for(s.selector) == SummaryKind::crosslink && (peer_id & 0xF0) == 0x30)
               ? SummaryKind::crosslink
               : SummaryKind::raw;
  s.crosslink = c;
  return s;
}

Summary Summary::of(const GpsSummary& g) {
  Summary s;
  s.kind = SummaryKind::gps;
  s.selector = kSelectorGps;
  s.gps = g;
  return s;
}

Summary Summary::of(const HealthSummary& h) {
  Summary s;
  s.kind = SummaryKind::health;
  s.selector = kSelectorHealth;
  s.health = h;
  return s;
}

Summary Summary::of(const CommandSummary& c) {
  Summary s;
  s.kind = SummaryKind::commands;
  s.selector = kSelectorCommands;
  s.commands = c;
  return s;
}

Summary Summary::of(const NavSummary& n) {
  Summary s;
  s.kind = SummaryKind::nav;
  s.selector = kSelectorNav;
  s.nav = n;
  return s;
}

Summary Summary::unknown(uint8_t selector, const uint8_t bytes[kBeaconSummarySize]) {
  Summary s;
  s.kind = SummaryKind::raw;
  s.selector = selector;
  for (size_t i = 0; i < kBeaconSummarySize; ++i) s.raw[i] = bytes[i];
  return s;
}

uint8_t beacon_check_byte(const uint8_t packet[kBeaconSize]) {
  uint8_t x = 0;
  for (size_t i = kBeaconHeaderSize; i < kBeaconCheckOffset; ++i) x = static_cast<uint8_t>(x ^ packet[i]);
  return x;
}

Status encode_beacon(const Beacon& b, uint8_t out[kBeaconSize]) {
  if (summary_kind_for(b.summary.selector) != b.summary.kind) return Status::invalid_argument;
  uint8_t p[kBeaconSize] = {};
  for (const auto& f : kBeaconFields) {
    switch (f.kind) {
      case FieldKind::value: put(f, to_raw(f, b), p); break;
      case FieldKind::selector: put(f, b.summary.selector, p); break;
      case FieldKind::summary: encode_summary(b.summary, p + f.offset); break;
      case FieldKind::check: break;  // after every other byte
    }
  }
  for (const auto& f : kBeaconFields) {
    if (f.kind == FieldKind::check) put(f, beacon_check_byte(p), p);
  }
  for (size_t i = 0; i < kBeaconSize; ++i) out[i] = p[i];
  return Status::ok;
}

Result<Beacon> decode_beacon(const uint8_t* p, size_t len, std::span<const uint8_t> known_ids) {
  if (p == nullptr || len != kBeaconSize) return Status::invalid_argument;
  bool known = false;
  for (uint8_t id : known_ids) known = known || id == p[1];
  if (!known) return Status::no_device;
  if (beacon_check_byte(p) != p[kBeaconCheckOffset]) return Status::crc_error;

  Beacon b;
  for (const auto& f : kBeaconFields) {
    switch (f.kind) {
      case FieldKind::value: from_raw(f, get(f, p), b); break;
      case FieldKind::selector: b.summary.selector = static_cast<uint8_t>(get(f, p)); break;
      case FieldKind::summary: break;  // needs the selector: below
      case FieldKind::check: break;    // verified above
    }
  }
  for (const auto& f : kBeaconFields) {
    if (f.kind == FieldKind::summary) decode_summary(p + f.offset, b.summary);
  }
  return b;
}

}  // namespace swarmsat::comms
