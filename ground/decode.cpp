#include "ground/decode.hpp"

#include <cstdio>

#include "firmware/app/modes.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/core/hmac.hpp"
#include "firmware/log/log_record.hpp"
#include "ground/command_spec.hpp"
#include "ground/reply.hpp"

namespace swarmsat::ground {
namespace {

using namespace comms;

const char* phase_name(MissionPhase p) {
  switch (p) {
    case MissionPhase::init: return "init";
    case MissionPhase::cruise: return "cruise";
    case MissionPhase::late: return "late";
    case MissionPhase::experimental: return "experimental";
    case MissionPhase::shutdown: return "shutdown";
  }
  return nullptr;  // 4, 5, 7: not named by the flown layout
}

const char* kind_name(SummaryKind k) {
  switch (k) {
    case SummaryKind::radiation: return "radiation";
    case SummaryKind::range: return "range";
    case SummaryKind::crosslink: return "crosslink";
    case SummaryKind::gps: return "gps";
    case SummaryKind::health: return "health";
    case SummaryKind::commands: return "commands";
    case SummaryKind::nav: return "nav";
    case SummaryKind::raw: return "raw";
  }
  return "raw";
}

// One member through the table's MemberRef, as JSON.
template <class S>
Json member_json(const S& s, const MemberRef<S>& m) {
  using T = typename MemberRef<S>::Type;
  switch (m.type) {
    case T::u8: return s.*(m.u8);
    case T::u32: return s.*(m.u32);
    case T::u64: return s.*(m.u64);
    case T::boolean: return s.*(m.boolean);
    case T::phase: return static_cast<unsigned>(s.*(m.phase));
    case T::f64: return s.*(m.f64);
    case T::none: break;
  }
  return nullptr;
}

// A summary table's fields, nested under their prefix ("radiation.x" -> j["radiation"]["x"]).
template <class S, size_t N>
void summary_fields(Json& j, const FieldSpec<S> (&table)[N], const S& s) {
  for (const auto& f : table) {
    const std::string name = f.name;
    const size_t dot = name.find('.');
    j[name.substr(0, dot)][name.substr(dot + 1)] = member_json(s, f.member);
  }
}

// Every satellite id: the ground decodes any satellite's beacon, not only
// the flown three (ours are configurable).
struct AllIds {
  uint8_t ids[256];
  AllIds() {
    for (int i = 0; i < 256; ++i) ids[i] = static_cast<uint8_t>(i);
  }
};

std::string hex2(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof(b), "0x%02x", v & 0xFF);
  return b;
}

Json decode_command_json(const Bytes& b, const Key* key) {
  Json j;
  j["kind"] = "command";
  j["length"] = b.size();
  const Result<CommandFrame> r = parse_command(b.data(), b.size());
  const CommandFrame& f = r.value();
  j["satellite_id"] = f.satellite_id;
  j["command_id"] = f.command_id;
  j["command"] = command_name(f.command_id);
  j["sequence"] = f.sequence;
  j["arg_len"] = f.arg_len;
  j["args"] = to_hex(f.args, f.arg_len);
  const ArgCheck check = validate_command(f.command_id, f.args, f.arg_len);
  if (check == ArgCheck::ok) {
    switch (find_command(f.command_id)->handler) {
      case HandlerKind::set_mode:
        j["mode"] = app::to_string(static_cast<app::Mode>(f.args[0]));
        break;
      case HandlerKind::set_parameter: {
        const SetParameterArgs p = decode_set_parameter(f.args);
        j["parameter"] = find_param(p.param_id)->name;
        j["value"] = p.value;
        break;
      }
      case HandlerKind::time_sync: j["unix_ms"] = decode_time_sync(f.args); break;
      case HandlerKind::telemetry_snapshot: j["selector"] = f.arg_len ? f.args[0] : 0; break;
      case HandlerKind::downlink_start: {
        const DownlinkRequest q = decode_downlink_request(f.args);
        j["types"] = q.types;
        j["seq_first"] = q.seq_first;
        j["seq_last"] = q.seq_last;
        j["t_first_s"] = q.t_first_s;
        j["t_last_s"] = q.t_last_s;
        break;
      }
      default: break;
    }
  }
  j["args_check"] = to_string(check);
  if (key != nullptr) {
    const KeyRef k = key->ref();
    j["tag_ok"] = hmac_sha256_verify(k.data, k.len, b.data(), command_signed_length(f.arg_len),
                                     f.tag, kCommandTagSize);
  }
  return j;
}

}  // namespace

Json decode_beacon_json(const uint8_t* p, size_t len) {
  static const AllIds all;
  Json j;
  j["kind"] = "beacon";
  j["length"] = len;
  if (len != kBeaconSize) return j;  // callers check; kept total for safety
  // Decode with the check byte replaced by the right one, so that a packet
  // whose XOR is wrong still shows its fields (flagged check_ok false).
  uint8_t pkt[kBeaconSize];
  for (size_t i = 0; i < kBeaconSize; ++i) pkt[i] = p[i];
  const uint8_t expected = beacon_check_byte(pkt);
  pkt[kBeaconCheckOffset] = expected;
  const Result<Beacon> r = decode_beacon(pkt, kBeaconSize, all.ids);
  if (!r.ok()) return j;  // cannot happen: length and ids are right, the check is fixed
  const Beacon& b = r.value();
  for (const auto& f : kBeaconFields) {
    switch (f.kind) {
      case FieldKind::value:
        j[f.name] = member_json(b, f.member);
        if (f.member.type == MemberRef<Beacon>::Type::phase && phase_name(b.phase) != nullptr)
          j["phase_name"] = phase_name(b.phase);
        break;
      case FieldKind::selector:
        j[f.name] = b.summary.selector;
        j["summary_kind"] = kind_name(b.summary.kind);
        if (b.summary.peer() != 0) j["summary_peer"] = b.summary.peer();
        break;
      case FieldKind::summary:
        switch (b.summary.kind) {
          case SummaryKind::radiation:
            summary_fields(j, kRadiationFields, b.summary.radiation);
            break;
          case SummaryKind::range: summary_fields(j, kRangeFields, b.summary.range); break;
          case SummaryKind::crosslink:
            summary_fields(j, kCrosslinkFields, b.summary.crosslink);
            break;
          case SummaryKind::gps: summary_fields(j, kGpsFields, b.summary.gps); break;
          case SummaryKind::health: summary_fields(j, kHealthFields, b.summary.health); break;
          case SummaryKind::commands: summary_fields(j, kCommandFields, b.summary.commands); break;
          case SummaryKind::nav: summary_fields(j, kNavFields, b.summary.nav); break;
          case SummaryKind::raw: break;
        }
        j["summary_raw"] = to_hex(b.summary.raw, kBeaconSummarySize);
        break;
      case FieldKind::check:
        j[f.name] = p[kBeaconCheckOffset];
        j["check_ok"] = p[kBeaconCheckOffset] == expected;
        if (p[kBeaconCheckOffset] != expected) j["check_expected"] = expected;
        break;
    }
  }
  return j;
}

// The bulk downlink's frames (docs/formats/downlink.md); null when b is none.
Json decode_downlink_json(const Bytes& b, const Key* key) {
  Json j;
  if (b.size() < 2) return j;
  if (b[1] == kDownlinkData) {
    const Result<DownlinkDataHeader> h = decode_downlink_data_header(b.data(), b.size());
    if (!h.ok()) return j;
    const DownlinkDataHeader& d = h.value();
    j["kind"] = "downlink_data";
    j["length"] = b.size();
    j["satellite_id"] = d.satellite_id;
    j["session"] = d.session;
    j["burst"] = d.burst;
    j["index"] = d.index;
    j["count"] = d.count;
    j["end"] = (d.flags & kDownlinkFlagEnd) != 0;
    j["covers_from"] = d.covers_from;
    j["covers_to"] = d.covers_to;
    size_t at = kDownlinkDataHeaderSize, n = 0;
    bool ok = true;
    Json seqs = Json::array();
    while (at < b.size()) {
      flight_log::RecordHeader rh;
      const uint8_t* payload = nullptr;
      if (!flight_log::decode_record(b.data() + at, b.size() - at, rh, &payload)) {
        ok = false;
        break;
      }
      seqs.push_back(rh.seq);
      ++n;
      at += rh.size();
    }
    j["records"] = n;
    j["record_seqs"] = seqs;
    j["records_ok"] = ok;
  } else if (b[1] == kDownlinkPoll) {
    const Result<DownlinkPoll> p = decode_downlink_poll(b.data(), b.size());
    if (!p.ok()) return j;
    j["kind"] = "downlink_poll";
    j["length"] = b.size();
    j["satellite_id"] = p.value().satellite_id;
    j["session"] = p.value().session;
    j["burst"] = p.value().burst;
    j["count"] = p.value().count;
  } else if (b[1] == kDownlinkAck && b.size() == kDownlinkAckSize) {
    j["kind"] = "downlink_ack";
    j["length"] = b.size();
    j["satellite_id"] = b[0];
    j["session"] = (uint32_t(b[2]) << 24) | (uint32_t(b[3]) << 16) | (uint32_t(b[4]) << 8) | b[5];
    j["burst"] = (b[6] << 8) | b[7];
    j["bitmap"] = (b[8] << 8) | b[9];
    j["stop"] = (b[10] & kDownlinkFlagStop) != 0;
    if (key != nullptr) {
      uint8_t dk[32];
      derive_downlink_key(key->ref(), dk);
      j["tag_ok"] = verify_downlink_ack(b.data(), b.size(), KeyRef{dk, sizeof(dk)}).ok();
    }
  }
  return j;
}

Json decode_packet(const Bytes& b, const Key* key) {
  Json j;  // null until a rule matches
  if (is_broadcast_beacon(b.data(), b.size()))
    j = decode_beacon_json(b.data(), b.size());
  if (j.is_null()) j = decode_downlink_json(b, key);
  if (j.is_null() && key != nullptr) j = decode_reply_json(b, *key);  // null when not a reply
  if (j.is_null() && check_command_frame(b.data(), b.size()) == FrameError::none)
    j = decode_command_json(b, key);
  if (j.is_null()) {
    j["kind"] = "unknown";
    j["length"] = b.size();
    std::string why;
    if (b.size() == kBeaconSize)
      why = "45 bytes but byte 0 is " + hex2(b[0]) + ", not 0xff (a beacon is broadcast); ";
    why += std::string("not a command frame (") +
           to_string(check_command_frame(b.data(), b.size())) + ")";
    if (key == nullptr && b.size() >= kCommandMinFrameSize && b.size() <= kCommandMaxFrameSize)
      why += "; a reply can only be recognised with --key";
    else if (key != nullptr)
      why += "; not a reply signed with " + key->source();
    j["reason"] = why;
  }
  j["hex"] = to_hex(b);
  return j;
}

std::string format_text(const Json& d) {
  // Ids and bytes read better in hex as well.
  static const char* kHexToo[] = {"destination",      "satellite_id", "header_flags",
                                  "summary_selector", "summary_peer", "check",
                                  "check_expected",   "command_id"};
  std::string out;
  auto line = [&out](const std::string& name, const std::string& value) {
    std::string l = "  " + name;
    if (l.size() < 34) l.resize(34, ' ');
    out += l + " " + value + "\n";
  };
  out += std::string(d.value("kind", "unknown")) + " (" + std::to_string(d.value("length", 0)) +
         " bytes)\n";
  for (auto it = d.begin(); it != d.end(); ++it) {
    if (it.key() == "kind" || it.key() == "length") continue;
    if (it->is_object()) {
      for (auto s = it->begin(); s != it->end(); ++s) line(it.key() + "." + s.key(), s->dump());
      continue;
    }
    std::string v = it->is_string() ? it->get<std::string>() : it->dump();
    for (const char* h : kHexToo)
      if (it.key() == h && it->is_number_unsigned()) v += " (" + hex2(it->get<unsigned>()) + ")";
    line(it.key(), v);
  }
  return out;
}

}  // namespace swarmsat::ground
