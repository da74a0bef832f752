#include "firmware/comms/command_auth.hpp"

#include "firmware/comms/command_table.hpp"
#include "firmware/core/hmac.hpp"

namespace swarmsat::comms {
namespace {

void saturating_inc(uint32_t& c) {
  if (c != UINT32_MAX) ++c;
}

}  // namespace

const char* to_string(Reject r) {
  switch (r) {
    case Reject::malformed: return "malformed";
    case Reject::wrong_satellite: return "wrong_satellite";
    case Reject::bad_tag: return "bad_tag";
    case Reject::replay: return "replay";
    case Reject::unknown_command: return "unknown_command";
    case Reject::bad_length: return "bad_length";
    case Reject::out_of_bounds: return "out_of_bounds";
    case Reject::storage_error: return "storage_error";
  }
  return "unknown";
}

Verdict CommandAuthenticator::reject(Verdict v, Reject why) {
  v.accepted = false;
  v.reason = why;
  saturating_inc(rejections_.by_reason[static_cast<size_t>(why)]);
  saturating_inc(rejections_.total);
  return v;
}

Verdict CommandAuthenticator::check(const uint8_t* frame_bytes, size_t len) {
  Verdict v;
  Result<CommandFrame> parsed = parse_command(frame_bytes, len);
  if (!parsed.ok()) return reject(v, Reject::malformed);
  v.frame = parsed.value();
  const CommandFrame& f = v.frame;

  if (f.satellite_id != satellite_id_) return reject(v, Reject::wrong_satellite);

  // The tag covers every byte before it; compared in constant time.
  if (key_.data == nullptr || key_.len < kCommandMinKeySize ||
      !hmac_sha256_verify(key_.data, key_.len, frame_bytes, command_signed_length(f.arg_len),
                          f.tag, kCommandTagSize))
    return reject(v, Reject::bad_tag);

  // A store that could not be read does not know what was used: refuse all.
  if (!sequences_.ready()) return reject(v, Reject::storage_error);
  if (f.sequence <= sequences_.last_accepted()) return reject(v, Reject::replay);

  switch (validate_command(f.command_id, f.args, f.arg_len)) {
    case ArgCheck::ok: break;
    case ArgCheck::unknown_command: return reject(v, Reject::unknown_command);
    case ArgCheck::bad_length: return reject(v, Reject::bad_length);
    case ArgCheck::out_of_bounds: return reject(v, Reject::out_of_bounds);
  }

  // Used up before it may act.
  if (sequences_.persist(f.sequence) != Status::ok) return reject(v, Reject::storage_error);

  saturating_inc(accepted_);
  v.accepted = true;
  return v;
}

}  // namespace swarmsat::comms
