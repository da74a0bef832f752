// The ground-command path end to end (issue 4 item 5):
//  - firmware/app/command_handler against a fake CommandPlant: every command
//    acts and answers with the right signed reply (verify_reply with the test
//    key); every rejection reason is counted, gets no reply and leaves mode,
//    parameters, time offset, sequence store and reboot arming as they were;
//    the two-step reboot;
//  - the real App on fake HAL objects with the real SX1276 driver against the
//    simulator's register-level SX1276 model: set_mode into and out of
//    low_power, the beacon period re-gridding the scheduler, the beacon task
//    transmitting the reply inside the window and going back to RX until the
//    unchanged window end, teammates' beacons counted apart, the reset after
//    a confirmed reboot's reply has left, the 'C' summary in every other
//    beacon, the KEY line of the test key.
#include <gtest/gtest.h>

#include "support/test_key.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/app/boot_record.hpp"
#include "firmware/app/command_handler.hpp"
#include "firmware/app/command_key.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "support/fake_hal.hpp"
#include "support/sx1276_bench.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Result;
using swarmsat::Status;
using swarmsat::app::App;
using swarmsat::app::AppConfig;
using swarmsat::app::CommandHandler;
using swarmsat::app::CommandPlant;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
using swarmsat::sim::Sx1276Model;
using swarmsat::test::FakeAdc;
using swarmsat::test::FakeClock;
using swarmsat::test::FakeStorage;
using swarmsat::test::FakeUart;
using swarmsat::test::FakeWatchdog;
using Bytes = std::vector<uint8_t>;

using swarmsat::test::kTestKey;
constexpr KeyRef kKey = swarmsat::test::kTestKeyRef;
constexpr uint8_t kOtherKey[32] = {9, 8, 7};
constexpr uint8_t kSat = 0x3A;
constexpr uint64_t kS = 1'000'000;
constexpr uint64_t kMs = 1'000;
constexpr uint64_t kUnix2025 = 1735689600000ull;  // 2025-01-01T00:00:00Z in ms

uint8_t id(CommandId c) { return static_cast<uint8_t>(c); }

Bytes sign(CommandId cmd, uint32_t seq, const Bytes& args = {}, uint8_t sat = kSat,
           KeyRef key = kKey) {
  return swarmsat::test::sign_command(sat, id(cmd), seq, args, key);
}
Bytes param(ParamId p, uint32_t v) {
  return {static_cast<uint8_t>(p), uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
}
Bytes time_arg(uint64_t ms) {
  Bytes b(8);
  for (int i = 0; i < 8; ++i) b[i] = uint8_t(ms >> (56 - 8 * i));
  return b;
}
Bytes mode_arg(Mode m) { return {static_cast<uint8_t>(m)}; }

// ============================================================ the handler

class FakePlant final : public CommandPlant {
 public:
  Mode mode() const override { return mode_; }
  ModeReason mode_reason() const override { return reason_; }
  uint64_t mode_entered_us() const override { return 0; }
  Status request_mode(Mode to, ModeReason why) override {
    ++mode_requests;
    if (to == mode_) return Status::ok;
    if (!swarmsat::app::transition_allowed(mode_, to)) return Status::invalid_argument;
    mode_ = to;
    reason_ = why;
    return Status::ok;
  }
  Status set_parameter(ParamId p, uint32_t v) override {
    ++param_sets;
    if (p == ParamId::beacon_period_s) beacon_period_s = v;
    if (p == ParamId::window_length_s) window_length_s = v;
    return Status::ok;
  }
  void fill_snapshot(TelemetrySnapshot& s) const override {
    s.mode = static_cast<uint8_t>(mode_);
    s.mode_reason = static_cast<uint8_t>(reason_);
    s.reset_cause = 1;
    s.boot_count = 42;
    s.battery_mv = 7650;
    s.beacons_sent = 17;
    s.total_overruns = 3;
    s.beacon_period_s = static_cast<uint16_t>(beacon_period_s);
    s.window_length_s = static_cast<uint16_t>(window_length_s);
    s.last_uplink_rssi_dbm = -88;
    s.cpu_permille = 9;
  }
  void commanded_reset() override { ++resets; }
  Status set_range_calibration(const swarmsat::comms::RangeCalibrationArgs& fit) override {
    range_fits.push_back(fit);
    return fit.peer == 0x3B ? Status::ok : Status::invalid_argument;  // a known teammate
  }
  std::vector<swarmsat::comms::RangeCalibrationArgs> range_fits;
  Result<uint32_t> start_downlink(const swarmsat::comms::DownlinkRequest& req, uint32_t session,
                                  uint64_t) override {
    ++downlink_starts;
    last_request = req;
    last_session = session;
    if (request_mode(Mode::downlink, ModeReason::ground_command) != Status::ok)
      return Status::invalid_argument;
    return newest_seq;
  }

  Mode mode_ = Mode::nominal;
  uint32_t downlink_starts = 0;
  swarmsat::comms::DownlinkRequest last_request{};
  uint32_t last_session = 0;
  uint32_t newest_seq = 4321;
  ModeReason reason_ = ModeReason::boot;
  uint32_t beacon_period_s = 30;
  uint32_t window_length_s = 10;
  uint32_t mode_requests = 0;
  uint32_t param_sets = 0;
  uint32_t resets = 0;
};

struct Rig {
  FakeStorage store{{16384, 512, 8192}};
  FakePlant plant;
  CommandHandler h{kKey, store, 0, kSat, plant};
  Rig() { EXPECT_EQ(h.load(), Status::no_device); }  // a first boot: sequence 0

  // The reply to `frame`, or no_device when the handler sent none.
  Result<ReplyFrame> send(const Bytes& frame, uint64_t now_us) {
    uint8_t out[kReplyMaxSize];
    const size_t n = h.on_uplink(frame.data(), frame.size(), -80.0f, now_us, out, sizeof(out));
    last_reply.assign(out, out + n);
    if (n == 0) return Status::no_device;
    return verify_reply(out, n, kKey);
  }
  Bytes last_reply;
};

void expect_reply(const Result<ReplyFrame>& r, CommandId cmd, uint32_t seq, AckResult result,
                  size_t data_len = 0) {
  ASSERT_TRUE(r.ok()) << "no valid signed reply";
  EXPECT_EQ(r.value().ack.satellite_id, kSat);
  EXPECT_EQ(r.value().ack.command_id, id(cmd));
  EXPECT_EQ(r.value().ack.sequence, seq);
  EXPECT_EQ(r.value().ack.result, static_cast<uint8_t>(result));
  EXPECT_EQ(r.value().data_len, data_len);
}

TEST(CommandHandler, PingIsExecutedWithTheSignedAck) {
  Rig r;
  auto rep = r.send(sign(CommandId::ping, 7), 1 * kS);
  expect_reply(rep, CommandId::ping, 7, AckResult::executed);
  // A reply without data is the ack, byte for byte.
  uint8_t ack[kAckSize];
  ASSERT_TRUE(encode_ack({kSat, id(CommandId::ping), 7, 0}, kKey, ack, sizeof(ack)).ok());
  EXPECT_EQ(r.last_reply, Bytes(ack, ack + kAckSize));
  EXPECT_EQ(r.h.sequences().last_accepted(), 7u);
  EXPECT_EQ(r.h.authenticator().accepted(), 1u);
  EXPECT_EQ(r.h.stats().replies, 1u);
  // Not verifiable with another key.
  EXPECT_FALSE(verify_reply(r.last_reply.data(), r.last_reply.size(), KeyRef{kOtherKey, 32}).ok());
}

TEST(CommandHandler, SetModeIntoAndOutOfLowPowerAndRefusedTransitions) {
  Rig r;
  expect_reply(r.send(sign(CommandId::set_mode, 1, mode_arg(Mode::low_power)), kS),
               CommandId::set_mode, 1, AckResult::executed);
  EXPECT_EQ(r.plant.mode_, Mode::low_power);
  EXPECT_EQ(r.plant.reason_, ModeReason::ground_command);
  // low_power -> downlink is not in the mode table: refused, sequence used.
  expect_reply(r.send(sign(CommandId::set_mode, 2, mode_arg(Mode::downlink)), kS),
               CommandId::set_mode, 2, AckResult::refused);
  EXPECT_EQ(r.plant.mode_, Mode::low_power);
  EXPECT_EQ(r.h.sequences().last_accepted(), 2u);
  expect_reply(r.send(sign(CommandId::set_mode, 3, mode_arg(Mode::nominal)), kS),
               CommandId::set_mode, 3, AckResult::executed);
  EXPECT_EQ(r.plant.mode_, Mode::nominal);
  // The current mode again: nothing to do, executed.
  expect_reply(r.send(sign(CommandId::set_mode, 4, mode_arg(Mode::nominal)), kS),
               CommandId::set_mode, 4, AckResult::executed);
}

// set_range_calibration reaches the plant as sent; a teammate the plant does
// not know is refused; the fit in the calibrator's terms.
TEST(CommandHandler, SetRangeCalibrationPassesTheFit) {
  Rig r;
  swarmsat::comms::RangeCalibrationArgs a{0x3B, 1000, -42, 100, 500};
  Bytes args(17);
  swarmsat::comms::encode_range_calibration(a, args.data());
  expect_reply(r.send(sign(CommandId::set_range_calibration, 5, args), kS), CommandId::set_range_calibration, 5,
               AckResult::executed);
  ASSERT_EQ(r.plant.range_fits.size(), 1u);
  EXPECT_EQ(r.plant.range_fits[0].offset_mm, -42);
  a.peer = 0x3C;
  swarmsat::comms::encode_range_calibration(a, args.data());
  expect_reply(r.send(sign(CommandId::set_range_calibration, 6, args), kS), CommandId::set_range_calibration, 6,
               AckResult::refused);
  const swarmsat::nav::RangeFit f = swarmsat::app::range_fit_of(a);
  EXPECT_DOUBLE_EQ(f.a, 1.000001);
  EXPECT_DOUBLE_EQ(f.b, -0.042);
  EXPECT_NEAR(f.var_a, 1e-14, 1e-20);
  EXPECT_DOUBLE_EQ(f.var_b, 0.25);
}

TEST(CommandHandler, DownlinkStartPassesTheRequestAndRepliesWithTheNewestSequence) {
  Rig r;
  swarmsat::comms::DownlinkRequest req;
  req.types = 0x0030;  // dosimeter and power samples
  req.seq_first = 100;
  req.seq_last = 900;
  req.t_first_s = 5;
  req.t_last_s = 86400;
  Bytes args(swarmsat::comms::kDownlinkRequestSize);
  swarmsat::comms::encode_downlink_request(req, args.data());
  auto rep = r.send(sign(CommandId::downlink_start, 9, args), kS);
  expect_reply(rep, CommandId::downlink_start, 9, AckResult::executed, 4);
  const uint8_t* d = rep.value().data;
  EXPECT_EQ((uint32_t(d[0]) << 24) | (uint32_t(d[1]) << 16) | (uint32_t(d[2]) << 8) | d[3], 4321u);
  EXPECT_EQ(r.plant.last_session, 9u);  // the session is the command's sequence
  EXPECT_EQ(r.plant.last_request.types, 0x0030);
  EXPECT_EQ(r.plant.last_request.seq_first, 100u);
  EXPECT_EQ(r.plant.last_request.seq_last, 900u);
  EXPECT_EQ(r.plant.last_request.t_first_s, 5u);
  EXPECT_EQ(r.plant.last_request.t_last_s, 86400u);
  EXPECT_EQ(r.plant.mode_, Mode::downlink);
  // From low power the plant refuses: accepted (sequence used), refused, no data.
  r.plant.mode_ = Mode::low_power;
  expect_reply(r.send(sign(CommandId::downlink_start, 10, args), kS), CommandId::downlink_start, 10,
               AckResult::refused);
  // Malformed ranges never reach the plant: out of bounds, no reply.
  for (auto bad : {swarmsat::comms::DownlinkRequest{0, 0, 10, 0, 10},       // no type
                   swarmsat::comms::DownlinkRequest{0x0003, 0, 10, 0, 10},  // bit 0
                   swarmsat::comms::DownlinkRequest{0x0010, 11, 10, 0, 10},
                   swarmsat::comms::DownlinkRequest{0x0010, 0, 10, 11, 10}}) {
    swarmsat::comms::encode_downlink_request(bad, args.data());
    EXPECT_FALSE(r.send(sign(CommandId::downlink_start, 20, args), kS).ok());
  }
  EXPECT_EQ(r.plant.downlink_starts, 2u);
  EXPECT_EQ(r.h.authenticator().rejections().of(swarmsat::comms::Reject::out_of_bounds), 4u);
}

TEST(CommandHandler, SetParameterPassesTheCheckedValue) {
  Rig r;
  expect_reply(r.send(sign(CommandId::set_parameter, 1, param(ParamId::beacon_period_s, 60)), kS),
               CommandId::set_parameter, 1, AckResult::executed);
  expect_reply(r.send(sign(CommandId::set_parameter, 2, param(ParamId::window_length_s, 5)), kS),
               CommandId::set_parameter, 2, AckResult::executed);
  EXPECT_EQ(r.plant.beacon_period_s, 60u);
  EXPECT_EQ(r.plant.window_length_s, 5u);
}

TEST(CommandHandler, TimeSyncStoresTheOffsetForTheSnapshot) {
  Rig r;
  EXPECT_FALSE(r.h.time_synced());
  EXPECT_EQ(r.h.snapshot(0).time_offset_ms, 0);
  expect_reply(r.send(sign(CommandId::time_sync, 1, time_arg(kUnix2025)), 12'345 * kMs),
               CommandId::time_sync, 1, AckResult::executed);
  EXPECT_TRUE(r.h.time_synced());
  EXPECT_EQ(r.h.time_offset_ms(), static_cast<int64_t>(kUnix2025) - 12'345);
  EXPECT_EQ(r.h.snapshot(20 * kS).time_offset_ms, static_cast<int64_t>(kUnix2025) - 12'345);
}

TEST(CommandHandler, TelemetrySnapshotReplyCarriesTheSnapshot) {
  Rig r;
  (void)r.send(sign(CommandId::ping, 1, {}, 0x3B), kS);  // one wrong_satellite rejection
  (void)r.send(sign(CommandId::ping, 2, {}, kSat, KeyRef{kOtherKey, 32}), kS);  // one bad_tag
  (void)r.send(sign(CommandId::time_sync, 3, time_arg(kUnix2025)), 1000 * kMs);
  for (const Bytes& args : {Bytes{}, Bytes{0}}) {
    const uint32_t seq = r.h.sequences().last_accepted() + 1;
    auto rep = r.send(sign(CommandId::telemetry_snapshot, seq, args), 65'432 * kMs);
    expect_reply(rep, CommandId::telemetry_snapshot, seq, AckResult::executed,
                 kTelemetrySnapshotSize);
    ASSERT_TRUE(rep.ok());
    auto s = decode_snapshot(rep.value().data, rep.value().data_len);
    ASSERT_TRUE(s.ok());
    const TelemetrySnapshot& t = s.value();
    EXPECT_EQ(t.uptime_ms, 65'432u);
    EXPECT_EQ(t.mode, static_cast<uint8_t>(Mode::nominal));
    EXPECT_EQ(t.boot_count, 42u);
    EXPECT_EQ(t.battery_mv, 7650u);
    EXPECT_EQ(t.beacons_sent, 17u);
    EXPECT_EQ(t.commands_accepted, seq - 2);  // this one included
    EXPECT_EQ(t.rejections[static_cast<size_t>(Reject::wrong_satellite)], 1);
    EXPECT_EQ(t.rejections[static_cast<size_t>(Reject::bad_tag)], 1);
    EXPECT_EQ(t.rejections[static_cast<size_t>(Reject::replay)], 0);
    EXPECT_EQ(t.time_offset_ms, static_cast<int64_t>(kUnix2025) - 1000);
    EXPECT_EQ(t.beacon_period_s, 30);
    EXPECT_EQ(t.window_length_s, 10);
    EXPECT_EQ(t.last_uplink_rssi_dbm, -88);
    EXPECT_EQ(t.total_overruns, 3u);
  }
  // Selectors 1..3 are reserved: refused, no data. 4 is out of bounds.
  for (uint8_t sel = 1; sel <= 3; ++sel) {
    const uint32_t seq = r.h.sequences().last_accepted() + 1;
    expect_reply(r.send(sign(CommandId::telemetry_snapshot, seq, {sel}), kS),
                 CommandId::telemetry_snapshot, seq, AckResult::refused);
  }
  const uint32_t before = r.h.authenticator().rejections().of(Reject::out_of_bounds);
  EXPECT_FALSE(r.send(sign(CommandId::telemetry_snapshot, 50, {4}), kS).ok());
  EXPECT_EQ(r.h.authenticator().rejections().of(Reject::out_of_bounds), before + 1);
}

TEST(CommandHandler, RebootArmThenConfirmResetsAfterTheReplyLeaves) {
  Rig r;
  expect_reply(r.send(sign(CommandId::reboot_arm, 10), 100 * kS), CommandId::reboot_arm, 10,
               AckResult::armed);
  EXPECT_TRUE(r.h.reboot_arming().armed());
  // A rejected frame in between does not count as a command.
  EXPECT_FALSE(r.send(sign(CommandId::ping, 11, {}, kSat, KeyRef{kOtherKey, 32}), 101 * kS).ok());
  expect_reply(r.send(sign(CommandId::reboot_confirm, 11), 100 * kS + kRebootConfirmTimeoutUs),
               CommandId::reboot_confirm, 11, AckResult::executed);
  EXPECT_TRUE(r.h.reset_pending());
  EXPECT_EQ(r.plant.resets, 0u);  // not before the reply is on the air
  r.h.on_reply_done(true, 160 * kS + 50 * kMs);
  EXPECT_EQ(r.plant.resets, 1u);
  EXPECT_FALSE(r.h.reset_pending());
  EXPECT_EQ(r.h.stats().commanded_resets, 1u);
  r.h.on_reply_done(true, 161 * kS);  // a later reply does not reset again
  EXPECT_EQ(r.plant.resets, 1u);
}

TEST(CommandHandler, RebootConfirmRefusedWithoutArmTooLateOrWithACommandBetween) {
  Rig r;
  auto refused_confirm = [&](uint32_t seq, uint64_t now) {
    expect_reply(r.send(sign(CommandId::reboot_confirm, seq), now), CommandId::reboot_confirm, seq,
                 AckResult::refused);
    EXPECT_FALSE(r.h.reset_pending());
    r.h.on_reply_done(true, now);
    EXPECT_EQ(r.plant.resets, 0u);
  };
  refused_confirm(1, kS);  // never armed
  // Too late.
  (void)r.send(sign(CommandId::reboot_arm, 2), 10 * kS);
  refused_confirm(3, 10 * kS + kRebootConfirmTimeoutUs + 1);
  // Another command accepted in between.
  (void)r.send(sign(CommandId::reboot_arm, 4), 20 * kS);
  expect_reply(r.send(sign(CommandId::ping, 5), 21 * kS), CommandId::ping, 5, AckResult::executed);
  EXPECT_FALSE(r.h.reboot_arming().armed());
  refused_confirm(6, 22 * kS);
  // A gap in the sequence (arm + 2) is also "not the next command".
  (void)r.send(sign(CommandId::reboot_arm, 7), 30 * kS);
  refused_confirm(9, 31 * kS);
  // Any confirm disarms: a second one is refused too.
  (void)r.send(sign(CommandId::reboot_arm, 10), 40 * kS);
  refused_confirm(12, 41 * kS);
  refused_confirm(13, 41 * kS);
}

// Everything a rejection must leave as it was.
struct HandlerState {
  Mode mode;
  uint32_t beacon_period_s, window_length_s, mode_requests, param_sets, resets;
  int64_t offset;
  bool synced, armed, reset_pending;
  Bytes cells;
  uint32_t last_accepted, accepted, replies;
};
HandlerState state_of(const Rig& r) {
  return {r.plant.mode_,
          r.plant.beacon_period_s,
          r.plant.window_length_s,
          r.plant.mode_requests,
          r.plant.param_sets,
          r.plant.resets,
          r.h.time_offset_ms(),
          r.h.time_synced(),
          r.h.reboot_arming().armed(),
          r.h.reset_pending(),
          r.store.mem,
          r.h.sequences().last_accepted(),
          r.h.authenticator().accepted(),
          r.h.stats().replies};
}
void expect_same(const HandlerState& a, const HandlerState& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.beacon_period_s, b.beacon_period_s);
  EXPECT_EQ(a.window_length_s, b.window_length_s);
  EXPECT_EQ(a.mode_requests, b.mode_requests);
  EXPECT_EQ(a.param_sets, b.param_sets);
  EXPECT_EQ(a.resets, b.resets);
  EXPECT_EQ(a.offset, b.offset);
  EXPECT_EQ(a.synced, b.synced);
  EXPECT_EQ(a.armed, b.armed);
  EXPECT_EQ(a.reset_pending, b.reset_pending);
  EXPECT_TRUE(a.cells == b.cells) << "sequence store cells changed";
  EXPECT_EQ(a.last_accepted, b.last_accepted);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.replies, b.replies);
}

TEST(CommandHandler, EveryRejectionIsCountedGetsNoReplyAndChangesNothing) {
  Rig r;
  // Some state worth protecting: a time offset, a parameter, an armed reboot.
  (void)r.send(sign(CommandId::time_sync, 1, time_arg(kUnix2025)), 5 * kS);
  (void)r.send(sign(CommandId::set_parameter, 2, param(ParamId::beacon_period_s, 45)), 5 * kS);
  (void)r.send(sign(CommandId::set_mode, 3, mode_arg(Mode::low_power)), 5 * kS);
  (void)r.send(sign(CommandId::reboot_arm, 4), 5 * kS);
  ASSERT_TRUE(r.h.reboot_arming().armed());
  ASSERT_EQ(r.h.sequences().last_accepted(), 4u);

  Bytes truncated = sign(CommandId::ping, 9);
  truncated.pop_back();
  Bytes flipped = sign(CommandId::set_mode, 9, mode_arg(Mode::nominal));
  flipped[7] ^= 0x03;  // nominal -> low_power after signing: the tag no longer fits
  struct Case {
    const char* what;
    Bytes frame;
    Reject why;
  };
  const Case cases[] = {
      {"malformed (truncated)", truncated, Reject::malformed},
      {"malformed (empty)", Bytes{}, Reject::malformed},
      {"wrong satellite", sign(CommandId::set_mode, 9, mode_arg(Mode::nominal), 0x3C),
       Reject::wrong_satellite},
      {"bad tag (other key)",
       sign(CommandId::set_mode, 9, mode_arg(Mode::nominal), kSat, KeyRef{kOtherKey, 32}),
       Reject::bad_tag},
      {"bad tag (tampered)", flipped, Reject::bad_tag},
      {"replay", sign(CommandId::set_mode, 4, mode_arg(Mode::nominal)), Reject::replay},
      {"replay (older)", sign(CommandId::time_sync, 1, time_arg(kUnix2025 + 1)), Reject::replay},
      {"unknown command", sign(static_cast<CommandId>(0x7F), 9), Reject::unknown_command},
      {"bad length", sign(CommandId::set_mode, 9, {1, 1}), Reject::bad_length},
      {"out of bounds parameter",
       sign(CommandId::set_parameter, 9, param(ParamId::beacon_period_s, 29)),
       Reject::out_of_bounds},
      {"out of bounds window",
       sign(CommandId::set_parameter, 9, param(ParamId::window_length_s, 21)),
       Reject::out_of_bounds},
      {"out of bounds mode", sign(CommandId::set_mode, 9, {0}), Reject::out_of_bounds},
      {"out of bounds time", sign(CommandId::time_sync, 9, time_arg(kTimeSyncMinMs - 1)),
       Reject::out_of_bounds},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const HandlerState before = state_of(r);
    const RejectionCounters counters = r.h.authenticator().rejections();
    EXPECT_EQ(r.send(c.frame, 6 * kS).status(), Status::no_device) << "a reply was sent";
    expect_same(state_of(r), before);
    const RejectionCounters& now = r.h.authenticator().rejections();
    EXPECT_EQ(now.total, counters.total + 1);
    for (size_t i = 0; i < kRejectReasonCount; ++i)
      EXPECT_EQ(now.by_reason[i], counters.by_reason[i] + (i == static_cast<size_t>(c.why) ? 1 : 0))
          << to_string(static_cast<Reject>(i));
  }
  // The arm survived all of that: the confirm still works.
  expect_reply(r.send(sign(CommandId::reboot_confirm, 5), 6 * kS), CommandId::reboot_confirm, 5,
               AckResult::executed);
}

TEST(CommandHandler, WithoutStorageEveryAuthenticCommandIsAStorageError) {
  swarmsat::app::NoCommandStorage none;
  FakePlant plant;
  CommandHandler h(kKey, none, 0, kSat, plant);
  EXPECT_NE(h.load(), Status::ok);
  EXPECT_FALSE(h.sequences().ready());
  uint8_t out[kReplyMaxSize];
  const Bytes f = sign(CommandId::set_mode, 1, mode_arg(Mode::safe));
  EXPECT_EQ(h.on_uplink(f.data(), f.size(), -70, kS, out, sizeof(out)), 0u);
  EXPECT_EQ(h.authenticator().rejections().of(Reject::storage_error), 1u);
  EXPECT_EQ(plant.mode_, Mode::nominal);
}

// ================================================== the App with its radio

constexpr hal::EventMask kDio0Event = 1u << 3;

using swarmsat::test::ModelPin;
using swarmsat::test::ModelSpi;

using swarmsat::test::ModelPower;

class RecordingReset final : public hal::ResetInfo {
 public:
  explicit RecordingReset(FakeClock& c) : clock_(c) {}
  hal::ResetCause cause() override { return hal::ResetCause::power_on; }
  void reset_now() override { at_us.push_back(clock_.now_us()); }
  std::vector<uint64_t> at_us;

 private:
  FakeClock& clock_;
};

AppConfig sat_config() {
  AppConfig cfg;
  cfg.name = "sat-a";
  cfg.deploy_wait_s = 1;
  cfg.health_period_ms = 100;  // fine steps, so probes land within 0.1 s
  cfg.heartbeat_period_s = 60;
  cfg.battery_sample_s = 10;
  cfg.satellite_id = kSat;
  cfg.command_key = kKey;
  return cfg;
}

// One satellite: the App, its storages, and its UHF radio on the model.
struct Sat {
  explicit Sat(AppConfig c = sat_config(), bool with_command_store = true) : cfg(c) {
    board_store = with_command_store ? &cmd_store : nullptr;
    const swarmsat::app::Board board{clock, power, uart, nvm,  0,           wdt,
                                     reset, adc,   3873, &uhf, board_store, 0};
    app = std::make_unique<App>(board, cfg);
  }
  // Boots (first boot: deploy for 1 s) and runs into nominal.
  void boot() {
    app->boot();
    run_until(2 * kS);
    ASSERT_EQ(app->mode(), Mode::nominal);
  }
  void run_until(uint64_t t_us) {
    for (int guard = 0; guard < 10000000 && clock.now_us() < t_us; ++guard)
      if (!app->step()) return;
  }
  const std::vector<Sx1276Model::TxFrame>& tx() const { return model.transmissions(); }
  std::vector<const Sx1276Model::TxFrame*> beacons() const {
    std::vector<const Sx1276Model::TxFrame*> v;
    for (const auto& f : tx())
      if (f.payload.size() == kBeaconSize && f.payload[0] == kBeaconBroadcast) v.push_back(&f);
    return v;
  }
  std::vector<const Sx1276Model::TxFrame*> replies() const {
    std::vector<const Sx1276Model::TxFrame*> v;
    for (const auto& f : tx())
      if (!(f.payload.size() == kBeaconSize && f.payload[0] == kBeaconBroadcast)) v.push_back(&f);
    return v;
  }
  Result<ReplyFrame> reply(size_t i) const {
    const auto r = replies();
    if (i >= r.size()) return Status::no_device;
    return verify_reply(r[i]->payload.data(), r[i]->payload.size(), kKey);
  }
  // A command straight into the handler (no radio), its verified reply.
  Result<ReplyFrame> command(const Bytes& frame) {
    uint8_t out[kReplyMaxSize];
    const size_t n = app->commands()->on_uplink(frame.data(), frame.size(), -75, clock.now_us(),
                                                out, sizeof(out));
    if (n == 0) return Status::no_device;
    return verify_reply(out, n, kKey);
  }
  const swarmsat::tasks::BeaconStats& stats() const { return app->beacon()->stats(); }
  swarmsat::core::TaskId beacon_id() const { return app->task_id(swarmsat::app::kTaskBeacon); }

  AppConfig cfg;
  FakeClock clock;
  Sx1276Model model;
  ModelPower power{clock, model, kDio0Event};
  FakeUart uart;
  FakeStorage nvm;
  FakeStorage cmd_store;
  hal::Storage* board_store = nullptr;
  FakeWatchdog wdt{&clock};
  RecordingReset reset{clock};
  FakeAdc adc{2000};  // 2.000 V at the pin: 7.746 V battery
  ModelSpi spi{model, clock};
  ModelPin nreset{ModelPin::Role::reset, model, clock, kDio0Event};
  ModelPin dio0{ModelPin::Role::dio0, model, clock, kDio0Event};
  swarmsat::app::UhfRadioPins uhf{spi, nreset, dio0};
  std::unique_ptr<App> app;
};

TEST(CommandPath, BeaconTaskSendsTheReplyInsideTheWindowAndGoesBackToRx) {
  Sat s;
  s.boot();
  s.power.uplink_at(31 * kS, sign(CommandId::ping, 1));
  s.run_until(31 * kS + 500 * kMs);
  ASSERT_EQ(s.tx().size(), 2u);
  const auto& beacon = s.tx()[0];
  const auto& rep = s.tx()[1];
  EXPECT_EQ(beacon.payload.size(), kBeaconSize);
  EXPECT_GE(beacon.start_us, 30 * kS);
  // The reply left right after the command was heard, and verifies.
  EXPECT_GE(rep.start_us, 31 * kS);
  EXPECT_LT(rep.start_us, 31 * kS + 10 * kMs);
  auto v = verify_reply(rep.payload.data(), rep.payload.size(), kKey);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value().ack.command_id, id(CommandId::ping));
  EXPECT_EQ(v.value().ack.sequence, 1u);
  EXPECT_EQ(v.value().ack.result, 0);
  // Back in RX continuous after TxDone, for the rest of the window.
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::rx_continuous);
  EXPECT_EQ(s.stats().replies_sent, 1u);
  EXPECT_EQ(s.stats().uplinks, 1u);
  EXPECT_NEAR(s.stats().last_uplink_rssi_dbm, -80, 1);
  // The window still ends 10 s after the beacon's TxDone, not later.
  const uint64_t window_end = beacon.end_us + 10 * kS;
  s.run_until(window_end - 200 * kMs);
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::rx_continuous);
  s.run_until(window_end + 200 * kMs);
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::standby);
  EXPECT_EQ(s.stats().windows, 1u);
  EXPECT_EQ(s.model.missed(), 0u);  // the chip was listening for every uplink
}

TEST(CommandPath, TwoCommandsInOneWindowAndRejectedOnesGetNoReply) {
  Sat s;
  s.boot();
  s.power.uplink_at(31 * kS, sign(CommandId::ping, 1, {}, kSat, KeyRef{kOtherKey, 32}));  // bad tag
  s.power.uplink_at(32 * kS, sign(CommandId::ping, 2));
  s.power.uplink_at(33 * kS, sign(CommandId::ping, 2));  // replay
  s.power.uplink_at(34 * kS, sign(CommandId::ping, 3));
  s.run_until(36 * kS);
  EXPECT_EQ(s.power.delivered, 4u);
  ASSERT_EQ(s.replies().size(), 2u);
  EXPECT_EQ(s.reply(0).value().ack.sequence, 2u);
  EXPECT_EQ(s.reply(1).value().ack.sequence, 3u);
  const auto& rej = s.app->commands()->authenticator().rejections();
  EXPECT_EQ(rej.of(Reject::bad_tag), 1u);
  EXPECT_EQ(rej.of(Reject::replay), 1u);
  EXPECT_EQ(s.stats().uplinks, 4u);
}

TEST(CommandPath, TeammateBeaconInTheWindowIsCountedApartAndNotAuthenticated) {
  Sat s;
  s.boot();
  Beacon other;
  other.satellite_id = 0x3B;
  uint8_t pkt[kBeaconSize];
  ASSERT_EQ(encode_beacon(other, pkt), Status::ok);
  s.power.uplink_at(31 * kS, Bytes(pkt, pkt + kBeaconSize));
  s.run_until(32 * kS);
  EXPECT_EQ(s.power.delivered, 1u);
  EXPECT_EQ(s.stats().teammate_beacons, 1u);
  EXPECT_EQ(s.stats().uplinks, 0u);
  EXPECT_EQ(s.app->commands()->authenticator().rejections().total, 0u);
  EXPECT_EQ(s.replies().size(), 0u);
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::rx_continuous);
}

TEST(CommandPath, SetModeIntoAndOutOfLowPowerReschedulesTheBeacon) {
  Sat s;
  s.boot();
  const auto& sched = s.app->scheduler();
  EXPECT_EQ(sched.period_us(s.beacon_id()), 30 * kS);
  auto r = s.command(sign(CommandId::set_mode, 1, mode_arg(Mode::low_power)));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().ack.result, static_cast<uint8_t>(AckResult::executed));
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::ground_command);
  EXPECT_EQ(sched.period_us(s.beacon_id()), 120 * kS);  // the mode table's low-power beacon
  // Not allowed from low_power: refused, nothing changes.
  r = s.command(sign(CommandId::set_mode, 2, mode_arg(Mode::downlink)));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().ack.result, static_cast<uint8_t>(AckResult::refused));
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  r = s.command(sign(CommandId::set_mode, 3, mode_arg(Mode::nominal)));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().ack.result, static_cast<uint8_t>(AckResult::executed));
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(sched.period_us(s.beacon_id()), 30 * kS);
  // Persisted like any mode change.
  swarmsat::app::BootRecordStore store(s.nvm, 0);
  EXPECT_EQ(store.load().value_or({}).last_mode, Mode::nominal);
  EXPECT_EQ(store.load().value_or({}).last_reason, ModeReason::ground_command);
}

TEST(CommandPath, BeaconPeriodAndWindowLengthTakeEffect) {
  Sat s;
  s.boot();
  s.power.uplink_at(31 * kS,
                    sign(CommandId::set_parameter, 1, param(ParamId::beacon_period_s, 60)));
  s.power.uplink_at(32 * kS, sign(CommandId::set_parameter, 2, param(ParamId::window_length_s, 5)));
  s.run_until(33 * kS);
  ASSERT_EQ(s.replies().size(), 2u);
  EXPECT_EQ(s.reply(0).value().ack.result, 0);
  EXPECT_EQ(s.reply(1).value().ack.result, 0);
  // At once in the scheduler: the next beacon one new period after this one.
  EXPECT_EQ(s.app->scheduler().period_us(s.beacon_id()), 60 * kS);
  EXPECT_EQ(s.app->scheduler().next_due(s.beacon_id()), 90 * kS);
  EXPECT_EQ(s.app->config().beacon_period_s, 60u);
  EXPECT_EQ(s.app->config().command_window_s, 5u);
  // This window keeps its 10 s.
  const uint64_t first_end = s.beacons()[0]->end_us + 10 * kS;
  s.run_until(first_end - 200 * kMs);
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::rx_continuous);
  s.run_until(95 * kS);
  const auto b = s.beacons();
  ASSERT_EQ(b.size(), 2u);  // 30 s and 90 s; none at 60 s
  EXPECT_GE(b[1]->start_us, 90 * kS);
  EXPECT_LT(b[1]->start_us, 90 * kS + 100 * kMs);
  // The next window lasts 5 s.
  const uint64_t second_end = b[1]->end_us + 5 * kS;
  s.run_until(second_end - 200 * kMs);
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::rx_continuous);
  s.run_until(second_end + 200 * kMs);
  EXPECT_EQ(s.model.mode(), Sx1276Model::Mode::standby);
}

TEST(CommandPath, TimeSyncAndSnapshotThroughTheRadio) {
  Sat s;
  s.boot();
  s.power.uplink_at(31 * kS, sign(CommandId::time_sync, 1, time_arg(kUnix2025)), -91);
  s.power.uplink_at(33 * kS, sign(CommandId::telemetry_snapshot, 2), -93);
  s.run_until(34 * kS);
  ASSERT_EQ(s.replies().size(), 2u);
  auto rep = s.reply(1);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ(rep.value().ack.command_id, id(CommandId::telemetry_snapshot));
  auto snap = decode_snapshot(rep.value().data, rep.value().data_len);
  ASSERT_TRUE(snap.ok());
  const TelemetrySnapshot& t = snap.value();
  EXPECT_EQ(t.mode, static_cast<uint8_t>(Mode::nominal));
  EXPECT_EQ(t.boot_count, 1u);
  EXPECT_EQ(t.beacons_sent, 1u);
  EXPECT_EQ(t.commands_accepted, 2u);
  EXPECT_EQ(t.beacon_period_s, 30);
  EXPECT_EQ(t.window_length_s, 10);
  EXPECT_NEAR(t.battery_mv, 7746, 2);
  EXPECT_NEAR(t.last_uplink_rssi_dbm, -93, 1);
  EXPECT_GE(t.uptime_ms, 33'000u);
  EXPECT_LT(t.uptime_ms, 33'100u);
  // The offset was taken when the sync was heard (31 s).
  EXPECT_GE(t.time_offset_ms, static_cast<int64_t>(kUnix2025) - 31'100);
  EXPECT_LE(t.time_offset_ms, static_cast<int64_t>(kUnix2025) - 31'000);
}

TEST(CommandPath, ConfirmedRebootResetsAfterTheReplyHasBeenTransmitted) {
  Sat s;
  s.boot();
  s.power.uplink_at(31 * kS, sign(CommandId::reboot_arm, 1));
  s.power.uplink_at(32 * kS, sign(CommandId::reboot_confirm, 2));
  s.run_until(33 * kS);
  ASSERT_EQ(s.replies().size(), 2u);
  EXPECT_EQ(s.reply(0).value().ack.result, static_cast<uint8_t>(AckResult::armed));
  EXPECT_EQ(s.reply(1).value().ack.result, static_cast<uint8_t>(AckResult::executed));
  ASSERT_EQ(s.reset.at_us.size(), 1u);
  EXPECT_GE(s.reset.at_us[0], s.replies()[1]->end_us);  // after TxDone, not before
  // Recorded as a clean, commanded restart: the next boot resumes nominal.
  swarmsat::app::BootRecordStore store(s.nvm, 0);
  EXPECT_TRUE(store.load().value_or({}).clean_shutdown);
  ASSERT_EQ(s.uart.lines_starting("REBOOT").size(), 1u);
  EXPECT_EQ(s.uart.lines_starting("REBOOT")[0], "REBOOT node=sat-a reason=ground_command");
}

TEST(CommandPath, ConfirmTooLateOrAfterAnotherCommandDoesNotReset) {
  Sat s;
  s.boot();
  // Arm, then a ping, then the confirm: not arm + 1.
  s.power.uplink_at(31 * kS, sign(CommandId::reboot_arm, 1));
  s.power.uplink_at(32 * kS, sign(CommandId::ping, 2));
  s.power.uplink_at(33 * kS, sign(CommandId::reboot_confirm, 3));
  // Armed at 61 s, confirmed in the window after the 120 s beacon: too late.
  s.power.uplink_at(61 * kS, sign(CommandId::reboot_arm, 4));
  s.power.uplink_at(122 * kS, sign(CommandId::reboot_confirm, 5));
  s.run_until(125 * kS);
  ASSERT_EQ(s.replies().size(), 5u);
  EXPECT_EQ(s.reply(2).value().ack.result, static_cast<uint8_t>(AckResult::refused));
  EXPECT_EQ(s.reply(4).value().ack.result, static_cast<uint8_t>(AckResult::refused));
  EXPECT_TRUE(s.reset.at_us.empty());
}

TEST(CommandPath, CommandSummaryAlternatesWithHealthAndCarriesTheCounters) {
  Sat s;
  s.boot();
  s.power.uplink_at(31 * kS, sign(CommandId::ping, 1, {}, kSat, KeyRef{kOtherKey, 32}));  // bad tag
  s.power.uplink_at(32 * kS, sign(CommandId::ping, 1, {}, 0x3C));  // wrong satellite
  s.power.uplink_at(33 * kS, sign(CommandId::ping, 1));            // accepted
  s.power.uplink_at(34 * kS, sign(CommandId::ping, 1));            // replay
  s.power.uplink_at(35 * kS, sign(CommandId::set_mode, 2, {9}));   // out of bounds
  s.run_until(125 * kS);
  const auto b = s.beacons();
  ASSERT_EQ(b.size(), 4u);  // 30, 60, 90, 120 s
  for (size_t i = 0; i < b.size(); ++i) {
    SCOPED_TRACE(i);
    auto d = decode_beacon(b[i]->payload.data(), b[i]->payload.size());
    ASSERT_TRUE(d.ok());
    const Beacon& x = d.value();
    EXPECT_EQ(x.packet_id, i);
    EXPECT_EQ(x.summary.selector, i % 2 == 0 ? kSelectorHealth : kSelectorCommands);
    if (i % 2 == 0) {
      EXPECT_EQ(x.summary.kind, SummaryKind::health);
      EXPECT_EQ(x.summary.health.mode, static_cast<uint32_t>(Mode::nominal));
      continue;
    }
    EXPECT_EQ(x.summary.kind, SummaryKind::commands);
    const CommandSummary& c = x.summary.commands;
    EXPECT_EQ(c.bad_tag, 1u);
    EXPECT_EQ(c.wrong_satellite, 1u);
    EXPECT_EQ(c.replay, 1u);
    EXPECT_EQ(c.out_of_bounds, 1u);
    EXPECT_EQ(c.malformed, 0u);
    EXPECT_EQ(c.accepted, 1u);
    EXPECT_EQ(x.state_errors, 4u);          // every rejection
    EXPECT_EQ(x.gs_messages_received, 5u);  // every packet heard
  }
  // The first beacon went out before any command: all zero.
  auto first = decode_beacon(b[0]->payload.data(), kBeaconSize);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first.value().state_errors, 0u);
}

TEST(CommandPath, WithoutCommandStorageAuthenticCommandsAreRefused) {
  Sat s(sat_config(), /*with_command_store=*/false);
  s.boot();
  s.power.uplink_at(31 * kS, sign(CommandId::set_mode, 1, mode_arg(Mode::safe)));
  s.run_until(32 * kS);
  EXPECT_EQ(s.replies().size(), 0u);
  EXPECT_EQ(s.app->commands()->authenticator().rejections().of(Reject::storage_error), 1u);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
}

TEST(CommandPath, SequencePersistsAcrossABoot) {
  std::vector<uint8_t> boot_cells, cmd_cells;
  {
    Sat s;
    s.boot();
    s.power.uplink_at(31 * kS, sign(CommandId::ping, 41));
    s.run_until(32 * kS);
    ASSERT_EQ(s.replies().size(), 1u);
    boot_cells = s.nvm.mem;
    cmd_cells = s.cmd_store.mem;
  }
  Sat again;  // the same storages, after a reset without shutdown
  again.nvm.mem = boot_cells;
  again.cmd_store.mem = cmd_cells;
  again.app->boot();
  ASSERT_EQ(again.app->mode(), Mode::safe);  // unexpected reset
  again.run_until(2 * kS);
  EXPECT_EQ(again.app->commands()->sequences().last_accepted(), 41u);
  again.power.uplink_at(31 * kS, sign(CommandId::ping, 41));  // the same frame again
  again.run_until(32 * kS);
  EXPECT_EQ(again.replies().size(), 0u);
  EXPECT_EQ(again.app->commands()->authenticator().rejections().of(Reject::replay), 1u);
}

TEST(CommandPath, TestKeyIsAnnouncedAtBoot) {
  // A satellite given its key explicitly says nothing.
  {
    Sat s;
    s.app->boot();
    EXPECT_TRUE(s.uart.lines_starting("KEY").empty());
  }
  // On the build's key, the line appears exactly when that key is the test key
  // (the default for host builds).
  AppConfig cfg = sat_config();
  cfg.command_key = {};
  Sat s(cfg);
  s.app->boot();
  const auto lines = s.uart.lines_starting("KEY");
  if (swarmsat::app::command_key_is_test_key()) {
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0], "KEY test node=sat-a");
    const KeyRef k = swarmsat::app::command_key();
    ASSERT_EQ(k.len, sizeof(kTestKey));
    EXPECT_TRUE(std::equal(k.data, k.data + k.len, kTestKey));
  } else {
    EXPECT_TRUE(lines.empty());
  }
  // The BOOT and MODE lines keep their places.
  const auto all = s.uart.lines();
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(all[0].rfind("BOOT ", 0), 0u);
  EXPECT_EQ(all[1].rfind("MODE ", 0), 0u);
}

}  // namespace
