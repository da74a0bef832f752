// Fuzz target: the uplink command path (firmware/comms/command_frame,
// command_table, command_auth, telemetry_snapshot; docs/formats/commands.md),
// the parser that faces anyone with a transmitter.
//
// Input: one control byte, then the frame. Control bits steer the fuzzer
// past the HMAC, which it could never forge: bit 0 re-signs a well-formed
// frame with the test key, bit 1 makes it addressed to us, bit 2 preloads
// the sequence store (so replays are reached), bit 3 signs the bytes as a
// reply instead. Checked, for every input:
// - check_command_frame and parse_command agree, with the documented statuses,
//   and a parsed frame is its bytes;
// - CommandAuthenticator::check gives exactly the verdict the documented
//   order predicts (malformed, wrong satellite, bad tag, replay, validation,
//   accept), counts it once, persists an accepted sequence, and refuses the
//   same frame again as a replay;
// - validate_command on arbitrary bytes never reads past its length;
// - verify_ack / verify_reply accept only what encode_ack / encode_reply
//   produce for their fields, and a snapshot reply's data round-trips.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_auth.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"
#include "firmware/core/hmac.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"
#include "tests/unit/support/fake_hal.hpp"

using namespace swarmsat;
using namespace swarmsat::comms;

namespace {

constexpr uint8_t kTestKey[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't', '-', 't', 'e',
                                's', 't', '-', 'k', 'e', 'y', '-', 'n', 'o', 't', '-',
                                'f', 'o', 'r', '-', 'f', 'l', 'i', 'g', 'h', 't'};
constexpr KeyRef kKey{kTestKey, sizeof(kTestKey)};
constexpr uint8_t kSat = 0x3A;
constexpr uint32_t kPreloaded = 1000;

Reject expected_reject(ArgCheck c) {
  switch (c) {
    case ArgCheck::unknown_command: return Reject::unknown_command;
    case ArgCheck::bad_length: return Reject::bad_length;
    case ArgCheck::out_of_bounds: return Reject::out_of_bounds;
    case ArgCheck::ok: break;
  }
  __builtin_trap();
}

void check_parse(const uint8_t* p, size_t n) {
  const FrameError e = check_command_frame(p, n);
  FrameError why = FrameError::none;
  const Result<CommandFrame> r = parse_command(p, n, &why);
  FUZZ_CHECK(why == e);
  FUZZ_CHECK(r.ok() == (e == FrameError::none));
  if (!r.ok()) {
    const bool args = e == FrameError::args_over_limit || e == FrameError::args_exceed_frame;
    FUZZ_CHECK(r.status() == (args ? Status::overflow : Status::invalid_argument));
    return;
  }
  const CommandFrame& f = r.value();
  FUZZ_CHECK(n == kCommandMinFrameSize + f.arg_len);
  FUZZ_CHECK(f.satellite_id == p[0] && f.command_id == p[1] && f.arg_len == p[6]);
  FUZZ_CHECK(f.sequence ==
             (uint32_t(p[2]) << 24 | uint32_t(p[3]) << 16 | uint32_t(p[4]) << 8 | p[5]));
  FUZZ_CHECK(std::memcmp(f.args, p + 7, f.arg_len) == 0);
  FUZZ_CHECK(std::memcmp(f.tag, p + 7 + f.arg_len, kCommandTagSize) == 0);
}

void check_authenticator(const uint8_t* p, size_t n, bool preload) {
  test::FakeStorage mem;
  app::SequenceStore store(mem, 0);
  FUZZ_CHECK(store.load() == Status::no_device);
  if (preload) FUZZ_CHECK(store.persist(kPreloaded) == Status::ok);
  CommandAuthenticator auth(kKey, store, kSat);

  // The verdict the documented order predicts, worked out independently.
  const Result<CommandFrame> r = parse_command(p, n);
  bool accept = false;
  Reject want = Reject::malformed;
  if (r.ok()) {
    const CommandFrame& f = r.value();
    uint8_t again[kCommandMaxFrameSize];
    const Result<size_t> enc = encode_command(f.satellite_id, f.command_id, f.sequence, f.args,
                                              f.arg_len, kKey, again, sizeof(again));
    FUZZ_CHECK(enc.ok() && enc.value() == n);
    const bool authentic = std::memcmp(again, p, n) == 0;
    const ArgCheck c = validate_command(f.command_id, f.args, f.arg_len);
    if (f.satellite_id != kSat)
      want = Reject::wrong_satellite;
    else if (!authentic)
      want = Reject::bad_tag;
    else if (f.sequence <= store.last_accepted())
      want = Reject::replay;
    else if (c != ArgCheck::ok)
      want = expected_reject(c);
    else
      accept = true;
  }
  const uint32_t before = store.last_accepted();
  const Verdict v = auth.check(p, n);
  FUZZ_CHECK(v.accepted == accept);
  if (!accept) {
    FUZZ_CHECK(v.reason == want);
    FUZZ_CHECK(auth.rejections().total == 1 && auth.rejections().of(want) == 1);
    FUZZ_CHECK(store.last_accepted() == before);  // a rejection consumes nothing
    return;
  }
  FUZZ_CHECK(auth.accepted() == 1 && auth.rejections().total == 0);
  FUZZ_CHECK(store.last_accepted() == v.frame.sequence);  // persisted before the verdict
  const Verdict again = auth.check(p, n);
  FUZZ_CHECK(!again.accepted && again.reason == Reject::replay);
  // A reload (a reset) still knows the sequence.
  app::SequenceStore reloaded(mem, 0);
  FUZZ_CHECK(reloaded.load() == Status::ok && reloaded.last_accepted() == v.frame.sequence);
}

void check_replies(const uint8_t* p, size_t n) {
  const Result<AckFrame> a = verify_ack(p, n, kKey);
  if (a.ok()) {
    FUZZ_CHECK(n == kAckSize);
    uint8_t out[kAckSize];
    FUZZ_CHECK(encode_ack(a.value(), kKey, out, sizeof(out)).ok());
    FUZZ_CHECK(std::memcmp(out, p, n) == 0);
  }
  const Result<ReplyFrame> r = verify_reply(p, n, kKey);
  FUZZ_CHECK(!a.ok() || r.ok());
  if (!r.ok()) {
    FUZZ_CHECK(r.status() == ((n < kReplyMinSize || n > kReplyMaxSize) ? Status::invalid_argument
                                                                       : Status::crc_error));
    return;
  }
  const ReplyFrame& f = r.value();
  FUZZ_CHECK(f.data_len == n - kReplyMinSize);
  uint8_t out[kReplyMaxSize];
  const Result<size_t> m = encode_reply(f.ack, f.data, f.data_len, kKey, out, sizeof(out));
  FUZZ_CHECK(m.ok() && m.value() == n && std::memcmp(out, p, n) == 0);
  const Result<TelemetrySnapshot> s = decode_snapshot(f.data, f.data_len);
  if (s.ok()) {
    uint8_t back[kTelemetrySnapshotSize];
    FUZZ_CHECK(f.data_len == kTelemetrySnapshotSize);
    FUZZ_CHECK(encode_snapshot(s.value(), back, sizeof(back)) == Status::ok);
    FUZZ_CHECK(std::memcmp(back, f.data, sizeof(back)) == 0);
  }
}

// Re-signs bytes as a reply: the tag over everything before the last 16 bytes.
void sign_as_reply(std::vector<uint8_t>& b) {
  if (b.size() < kReplyMinSize || b.size() > kReplyMaxSize) return;
  uint8_t ack_key[32];
  derive_ack_key(kKey, ack_key);
  const size_t signed_len = b.size() - kCommandTagSize;
  FUZZ_CHECK(hmac_sha256_truncated(ack_key, sizeof(ack_key), b.data(), signed_len,
                                   b.data() + signed_len, kCommandTagSize) == Status::ok);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t control = data[0];
  std::vector<uint8_t> frame(data + 1, data + size);  // exact size: ASan sees any overread
  if ((control & 0x02) && !frame.empty()) frame[0] = kSat;
  if (control & 0x01) {
    const Result<CommandFrame> r = parse_command(frame.data(), frame.size());
    if (r.ok()) {
      const CommandFrame& f = r.value();
      FUZZ_CHECK(encode_command(f.satellite_id, f.command_id, f.sequence, f.args, f.arg_len, kKey,
                                frame.data(), frame.size())
                     .ok());
    }
  }
  if (control & 0x08) sign_as_reply(frame);
  const uint8_t* p = frame.empty() ? nullptr : frame.data();
  const size_t n = frame.size();

  check_parse(p, n);
  check_authenticator(p, n, (control & 0x04) != 0);
  check_replies(p, n);
  // The table check on any bytes: id, then up to 64 argument bytes.
  if (n >= 1)
    (void)validate_command(frame[0], n > 1 ? p + 1 : nullptr,
                           n - 1 > kCommandMaxArgs ? kCommandMaxArgs : n - 1);
  return 0;
}
