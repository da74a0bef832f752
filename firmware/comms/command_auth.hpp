// The command authenticator (DESIGN.md §7, issue 4 item 5): decides whether
// an uplinked frame may act, in a fixed order, and counts every rejection by
// reason for the beacon. Order of checks:
//   1. parse            -> malformed
//   2. satellite id     -> wrong_satellite
//   3. tag, constant time -> bad_tag
//   4. sequence <= last accepted -> replay
//   5. table validation -> unknown_command / bad_length / out_of_bounds
//   6. persist the sequence through the SequenceStore -> storage_error
// Only then accept. A rejection changes nothing but its counter (and the
// total); the sequence is persisted before check() returns accept, so the
// command cannot act before its number is used up.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_frame.hpp"

namespace swarmsat::comms {

enum class Reject : uint8_t {
  malformed = 0,
  wrong_satellite,
  bad_tag,
  replay,
  unknown_command,
  bad_length,
  out_of_bounds,
  storage_error,
};
inline constexpr size_t kRejectReasonCount = 8;
const char* to_string(Reject r);

struct Verdict {
  bool accepted = false;
  Reject reason = Reject::malformed;  // meaningful only when !accepted
  CommandFrame frame;                 // the parsed frame; acted on only when accepted
};

struct RejectionCounters {
  uint32_t by_reason[kRejectReasonCount] = {};
  uint32_t total = 0;
  uint32_t of(Reject r) const { return by_reason[static_cast<size_t>(r)]; }
};

class CommandAuthenticator {
 public:
  // `key` must outlive the authenticator (the build-time key, a test key).
  // A key shorter than kCommandMinKeySize authenticates nothing: every
  // well-formed frame for us is rejected as bad_tag.
  CommandAuthenticator(KeyRef key, app::SequenceStore& sequences, uint8_t satellite_id)
      : key_(key), sequences_(sequences), satellite_id_(satellite_id) {}

  Verdict check(const uint8_t* frame_bytes, size_t len);

  const RejectionCounters& rejections() const { return rejections_; }
  uint32_t accepted() const { return accepted_; }
  uint8_t satellite_id() const { return satellite_id_; }

 private:
  Verdict reject(Verdict v, Reject why);

  KeyRef key_;
  app::SequenceStore& sequences_;
  uint8_t satellite_id_;
  RejectionCounters rejections_;
  uint32_t accepted_ = 0;
};

}  // namespace swarmsat::comms
