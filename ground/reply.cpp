#include "ground/reply.hpp"

#include "firmware/app/modes.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"
#include "ground/command_spec.hpp"

namespace swarmsat::ground {
namespace {

using comms::SnapshotField;
using comms::TelemetrySnapshot;

Json snapshot_field(const TelemetrySnapshot& s, const SnapshotField& f) {
  switch (f.type) {
    case SnapshotField::Type::u8: return s.*(f.u8);
    case SnapshotField::Type::u16: return s.*(f.u16);
    case SnapshotField::Type::u32: return s.*(f.u32);
    case SnapshotField::Type::u64: return s.*(f.u64);
    case SnapshotField::Type::i16: return s.*(f.i16);
    case SnapshotField::Type::i64: return s.*(f.i64);
    case SnapshotField::Type::u16_at: return (s.*(f.u16_array))[f.index];
  }
  return nullptr;
}

// The telemetry snapshot, field by field from the firmware's table.
Json snapshot_json(const uint8_t* data, size_t n) {
  const Result<TelemetrySnapshot> r = comms::decode_snapshot(data, n);
  if (!r.ok())
    return {{"error", std::string("not a snapshot this tool knows: ") + to_string(r.status())}};
  Json j;
  for (const SnapshotField& f : comms::kSnapshotFields) {
    j[f.name] = snapshot_field(r.value(), f);
    if (std::string(f.name) == "mode" && r.value().mode < app::kModeCount)
      j["mode_name"] = app::to_string(static_cast<app::Mode>(r.value().mode));
  }
  return j;
}

}  // namespace

std::string reply_result_name(uint8_t result) {
  switch (static_cast<comms::AckResult>(result)) {
    case comms::AckResult::executed: return "executed";
    case comms::AckResult::refused: return "refused";
    case comms::AckResult::armed: return "armed";
  }
  return std::to_string(result);
}

Json decode_reply_json(const Bytes& b, const Key& key) {
  const Result<comms::ReplyFrame> r = comms::verify_reply(b.data(), b.size(), key.ref());
  if (!r.ok()) return nullptr;
  const comms::ReplyFrame& f = r.value();
  const comms::AckFrame& a = f.ack;
  Json j;
  j["kind"] = "reply";
  j["length"] = b.size();
  j["satellite_id"] = a.satellite_id;
  j["command_id"] = a.command_id;
  j["command"] = command_name(a.command_id);
  j["sequence"] = a.sequence;
  j["result"] = a.result;
  j["result_name"] = reply_result_name(a.result);
  j["data_len"] = f.data_len;
  if (f.data_len > 0) j["data"] = to_hex(f.data, f.data_len);
  if (a.command_id == static_cast<uint8_t>(comms::CommandId::telemetry_snapshot) && f.data_len > 0)
    j["snapshot"] = snapshot_json(f.data, f.data_len);
  j["tag_ok"] = true;
  return j;
}

}  // namespace swarmsat::ground
