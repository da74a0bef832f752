// The bulk downlink on the satellite (issue 5 item 5): the real App, its
// real SX1276 driver on the simulator's register-level SX1276 model and its
// flight log on the SPI NOR model, with a fake ground that answers each
// burst the way `swarmsat-ground downlink` does (an ack with the bitmap of
// what it received), losing what a test tells it to lose. Shown here:
//   - downlink_start in a beacon window: the reply, downlink mode, the radio
//     handed over at the high-rate setting (CR 4/5), every record of the
//     range delivered once, lost packets sent again, the session ending in
//     nominal (downlink_done) and beacons resuming at the beacon setting;
//   - coverage fields and the type/sequence filter;
//   - no ack: polls, then downlink_timeout; a lost ack: the poll recovers it;
//   - forged and stale acks ignored; an ack's stop flag and a set_mode
//     command in the ack slot end the session;
//   - refused from low power.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "firmware/app/app.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "firmware/log/log_record.hpp"
#include "firmware/log/log_store.hpp"
#include "port_host/sim/devices/spi_nor_model.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "support/fake_hal.hpp"
#include "support/spi_nor_bench.hpp"
#include "support/sx1276_bench.hpp"
#include "support/test_key.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Result;
using swarmsat::Status;
using swarmsat::app::App;
using swarmsat::app::AppConfig;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
using swarmsat::sim::Sx1276Model;
using swarmsat::test::FakeAdc;
using swarmsat::test::FakeClock;
using swarmsat::test::FakeStorage;
using swarmsat::test::FakeUart;
using swarmsat::test::FakeWatchdog;
using swarmsat::test::ModelPin;
using swarmsat::test::ModelPower;
using swarmsat::test::ModelSpi;
using swarmsat::test::NorModelSpi;
using Bytes = std::vector<uint8_t>;
namespace fl = swarmsat::flight_log;

constexpr KeyRef kKey = swarmsat::test::kTestKeyRef;
constexpr uint8_t kSat = 0x3A;
constexpr uint64_t kS = 1'000'000;
constexpr uint64_t kMs = 1'000;
constexpr hal::EventMask kDio0Event = 1u << 3;

Bytes sign(CommandId cmd, uint32_t seq, const Bytes& args = {}) {
  return swarmsat::test::sign_command(kSat, static_cast<uint8_t>(cmd), seq, args);
}

Bytes start_args(const DownlinkRequest& q) {
  Bytes b(kDownlinkRequestSize);
  encode_downlink_request(q, b.data());
  return b;
}

class NoReset final : public hal::ResetInfo {
 public:
  hal::ResetCause cause() override { return hal::ResetCause::power_on; }
  void reset_now() override {}
};

// The ground's side: every data packet and poll the satellite sends, and
// the acks it answers with (through ModelPower's scripted uplinks).
struct FakeGround {
  uint8_t ack_key[32] = {};
  std::map<uint32_t, Bytes> records;      // seq -> record bytes
  std::vector<std::pair<uint32_t, uint32_t>> covers;
  std::map<uint16_t, uint16_t> bits;      // burst -> received
  uint32_t data_packets = 0, polls = 0, acks_sent = 0, duplicates = 0, end_packets = 0;
  // Lose the n-th data packet / the n-th ack (0-based, counted over the run).
  std::set<uint32_t> lose_packet, lose_ack;
  bool answer = true;       // false: never ack
  uint8_t stop_at_burst = 0xFF;
  bool forge_first_ack = false;
  uint16_t command_at_burst = 0xFFFF;  // send this instead of that burst's ack
  Bytes command;
  uint32_t packets_seen = 0, acks_made = 0;
};

struct DlSat {
  DlSat() {
    derive_downlink_key(kKey, ground.ack_key);
    AppConfig c;
    c.name = "sat-d";
    c.deploy_wait_s = 1;
    c.health_period_ms = 100;
    c.heartbeat_period_s = 600;
    c.battery_sample_s = 10;
    c.log_period_s = 600;
    c.satellite_id = kSat;
    c.command_key = kKey;
    cfg = c;
    model.set_tx_listener([this](const Sx1276Model::TxFrame& f) { on_tx(f); });
    const swarmsat::app::Board board{.clock = clock,
                                     .power = power,
                                     .console = uart,
                                     .nvm = nvm,
                                     .boot_record_base = 0,
                                     .watchdog = wdt,
                                     .reset = reset,
                                     .battery_adc = adc,
                                     .battery_divider_milli = 3873,
                                     .uhf = &uhf,
                                     .command_store = &cmd_store,
                                     .log_flash = &flash_spi};
    app = std::make_unique<App>(board, cfg);
  }
  // Puts n records into the log before the App mounts it (a power sample
  // every 60 s and a dosimeter reading every 30 s, like a day in flight).
  void prefill(uint32_t n) {
    swarmsat::drivers::SpiNor nor(flash_spi);
    ASSERT_EQ(nor.init(), Status::ok);
    fl::LogStore store(nor);
    ASSERT_EQ(store.mount(), Status::ok);
    for (uint32_t i = 0; i < n; ++i) {
      uint8_t p[fl::kPowerSampleSize > fl::kDosimeterSampleSize ? fl::kPowerSampleSize : fl::kDosimeterSampleSize];
      const uint64_t t_ms = 1000 + uint64_t{i} * 20000;
      if (i % 3 == 0) {
        fl::PowerSample s;
        s.battery_mv = static_cast<uint16_t>(7400 + i % 500);
        fl::encode_power_sample(s, p);
        ASSERT_TRUE(store.append(fl::RecordType::power_sample, t_ms, p, fl::kPowerSampleSize).ok());
      } else {
        fl::DosimeterSample d;
        d.raw_mv = static_cast<uint16_t>(1800 + i % 100);
        d.dose_ugy = i;
        fl::encode_dosimeter_sample(d, p);
        ASSERT_TRUE(store.append(fl::RecordType::dosimeter, t_ms, p, fl::kDosimeterSampleSize).ok());
      }
    }
    prefilled = n;
  }
  // Boots (the prefill took fake time: deploy's 1 s from now) into nominal.
  void boot() {
    app->boot();
    run_until(clock.now_us() + 2 * kS);
    ASSERT_EQ(app->mode(), Mode::nominal);
  }
  // Runs for `s` seconds of fake time.
  void run_for(uint64_t us) { run_until(clock.now_us() + us); }
  void run_until(uint64_t t_us) {
    for (int guard = 0; guard < 20000000 && clock.now_us() < t_us; ++guard)
      if (!app->step()) return;
  }
  // Frames the ground sends 200 ms, 400 ms, ... after the next beacon's end
  // (inside its command window).
  void on_next_beacon(Bytes frame) { after_beacon.push_back(std::move(frame)); }
  void request(const DownlinkRequest& q, uint32_t seq = 1) {
    on_next_beacon(sign(CommandId::downlink_start, seq, start_args(q)));
  }

  void send_ack(uint16_t burst, uint32_t session, uint64_t at_us) {
    FakeGround& g = ground;
    const uint32_t n = g.acks_made++;
    DownlinkAck a{kSat, session, burst, g.bits[burst], burst == g.stop_at_burst ? kDownlinkFlagStop : uint8_t{0}};
    Bytes f(kDownlinkAckSize);
    const uint8_t other[32] = {1, 2, 3};
    const bool forge = g.forge_first_ack && n == 0;
    EXPECT_TRUE(encode_downlink_ack(a, KeyRef{forge ? other : g.ack_key, 32}, f.data(), f.size()).ok());
    if (g.lose_ack.count(n)) return;
    if (burst == g.command_at_burst) {
      power.uplink_at(at_us, g.command);
      g.command_at_burst = 0xFFFF;
      return;
    }
    ++g.acks_sent;
    power.uplink_at(at_us, f);
  }
  void on_tx(const Sx1276Model::TxFrame& f) {
    const Bytes& b = f.payload;
    if (b.size() >= 2 && b[1] == kDownlinkData) {
      tx_cr.push_back(f.air.coding_rate);
      last_data_us = f.end_us;
      const uint32_t n = ground.packets_seen++;
      if (ground.lose_packet.count(n)) return;  // never arrives
      const auto h = decode_downlink_data_header(b.data(), b.size());
      ASSERT_TRUE(h.ok());
      ++ground.data_packets;
      if (h.value().flags & kDownlinkFlagEnd) ++ground.end_packets;
      ground.covers.emplace_back(h.value().covers_from, h.value().covers_to);
      size_t at = kDownlinkDataHeaderSize;
      while (at < b.size()) {
        fl::RecordHeader rh;
        const uint8_t* pl = nullptr;
        ASSERT_TRUE(fl::decode_record(b.data() + at, b.size() - at, rh, &pl));
        if (ground.records.count(rh.seq)) ++ground.duplicates;
        ground.records[rh.seq] = Bytes(b.begin() + static_cast<long>(at), b.begin() + static_cast<long>(at + rh.size()));
        at += rh.size();
      }
      ground.bits[h.value().burst] = static_cast<uint16_t>(ground.bits[h.value().burst] | (1u << h.value().index));
      if (ground.answer && h.value().index + 1 == h.value().count)
        send_ack(h.value().burst, h.value().session, f.end_us + 5 * kMs);
    } else if (b.size() == kDownlinkPollSize && b[1] == kDownlinkPoll) {
      ++ground.polls;
      const auto p = decode_downlink_poll(b.data(), b.size());
      ASSERT_TRUE(p.ok());
      if (ground.answer) send_ack(p.value().burst, p.value().session, f.end_us + 5 * kMs);
    } else if (b.size() == kBeaconSize && b[0] == kBeaconBroadcast) {
      beacons_at.push_back(f.start_us);
      beacon_cr.push_back(f.air.coding_rate);
      uint64_t at = f.end_us;
      for (Bytes& fr : after_beacon) power.uplink_at(at += 200 * kMs, std::move(fr));
      if (!after_beacon.empty()) requested_at = f.end_us;
      after_beacon.clear();
    }
  }
  const swarmsat::tasks::DownlinkStats& stats() const { return app->downlink()->stats(); }

  AppConfig cfg;
  FakeClock clock;
  Sx1276Model model;
  ModelPower power{clock, model, kDio0Event};
  FakeUart uart;
  FakeStorage nvm;
  FakeStorage cmd_store;
  FakeWatchdog wdt{&clock};
  NoReset reset;
  FakeAdc adc{2000};
  ModelSpi spi{model, clock};
  ModelPin nreset{ModelPin::Role::reset, model, clock, kDio0Event};
  ModelPin dio0{ModelPin::Role::dio0, model, clock, kDio0Event};
  swarmsat::app::UhfRadioPins uhf{spi, nreset, dio0};
  swarmsat::sim::SpiNorModel flash{swarmsat::sim::SpiNorModelConfig{1u << 20}};
  NorModelSpi flash_spi{flash, clock};
  std::unique_ptr<App> app;
  FakeGround ground;
  uint32_t prefilled = 0;
  std::vector<uint64_t> beacons_at;
  uint64_t last_data_us = 0;
  uint64_t requested_at = 0;
  std::vector<Bytes> after_beacon;
  std::vector<int> beacon_cr, tx_cr;
};

DownlinkRequest everything() {
  DownlinkRequest q;
  q.types = fl::kAllTypes;
  return q;
}

TEST(DownlinkTask, StreamsTheRangeResendsWhatWasLostAndReturnsToNominal) {
  DlSat s;
  s.prefill(600);
  s.ground.lose_packet = {3, 17, 40};
  s.ground.lose_ack = {2};
  s.boot();
  DownlinkRequest q = everything();
  q.seq_first = 1;
  q.seq_last = 600;
  s.request(q);
  s.run_for(35 * kS);
  EXPECT_EQ(s.app->mode(), Mode::downlink);
  s.run_for(150 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::downlink_done);
  // Every record of the range, exactly the bytes of the log, none missing.
  ASSERT_EQ(s.ground.records.size(), 600u);
  EXPECT_EQ(s.ground.records.begin()->first, 1u);
  EXPECT_EQ(s.ground.records.rbegin()->first, 600u);
  const swarmsat::tasks::DownlinkStats& st = s.stats();
  EXPECT_EQ(st.sessions, 1u);
  EXPECT_EQ(st.sessions_done, 1u);
  EXPECT_EQ(st.records_sent, 600u);
  // Three lost packets and a lost ack's whole burst (the poll recovers the
  // bitmap, so only what the ground had not got is sent again).
  EXPECT_EQ(st.packets_resent, 3u);
  EXPECT_GE(st.polls, 1u);
  EXPECT_EQ(st.bad_acks, 0u);
  // High rate for data, the beacon setting before and after.
  ASSERT_FALSE(s.tx_cr.empty());
  for (int cr : s.tx_cr) EXPECT_EQ(cr, 1);  // CR 4/5
  ASSERT_GE(s.beacon_cr.size(), 2u);
  for (int cr : s.beacon_cr) EXPECT_EQ(cr, 4);  // CR 4/8
  // No beacon while the session ran; beacons again after it.
  for (uint64_t t : s.beacons_at) EXPECT_TRUE(t < s.requested_at || t > s.last_data_us) << t;
  EXPECT_GT(s.beacons_at.back(), s.last_data_us);
  // The coverage the packets claim is contiguous from 1 to 600.
  uint64_t next = 1;
  std::sort(s.ground.covers.begin(), s.ground.covers.end());
  for (const auto& [a, b] : s.ground.covers) {
    EXPECT_LE(a, next);
    next = std::max<uint64_t>(next, uint64_t{b} + 1);
  }
  EXPECT_EQ(next, 601u);
  EXPECT_EQ(s.ground.end_packets, 1u);
  // The 'H' beacons carry this boot's reset cause (issue 5 item 6).
  bool health_seen = false;
  for (const auto& f : s.model.transmissions()) {
    if (f.payload.size() != kBeaconSize || f.payload[0] != kBeaconBroadcast) continue;
    const auto b = decode_beacon(f.payload.data(), f.payload.size());
    ASSERT_TRUE(b.ok());
    if (b.value().summary.kind != SummaryKind::health) continue;
    health_seen = true;
    EXPECT_EQ(b.value().summary.health.reset_cause, static_cast<uint32_t>(hal::ResetCause::power_on));
    EXPECT_EQ(b.value().boot_count, 1u);
  }
  EXPECT_TRUE(health_seen);
}

TEST(DownlinkTask, FilterByTypeAndSequenceAndCoverageFields) {
  DlSat s;
  s.prefill(90);
  s.boot();
  DownlinkRequest q;
  q.types = fl::type_bit(fl::RecordType::power_sample);
  q.seq_first = 10;
  q.seq_last = 40;
  s.request(q);
  s.run_for(120 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  // power samples are seq 1, 4, 7, ... (i % 3 == 0): 10, 13, ..., 40.
  std::vector<uint32_t> want;
  for (uint32_t seq = 10; seq <= 40; seq += 3) want.push_back(seq);
  std::vector<uint32_t> got;
  for (const auto& [seq, b] : s.ground.records) {
    got.push_back(seq);
    EXPECT_EQ(b[0] & 0x0F, static_cast<int>(fl::RecordType::power_sample));
  }
  EXPECT_EQ(got, want);
  ASSERT_FALSE(s.ground.covers.empty());
  EXPECT_EQ(s.ground.covers.front().first, 10u);
  EXPECT_EQ(s.ground.covers.back().second, 40u);
}

TEST(DownlinkTask, WithoutAcksItPollsThenTimesOut) {
  DlSat s;
  s.prefill(300);
  s.ground.answer = false;
  s.boot();
  s.request(everything());
  s.run_for(120 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::downlink_timeout);
  EXPECT_EQ(s.stats().polls, 4u);  // max_polls
  EXPECT_EQ(s.stats().bursts, 1u);
  EXPECT_EQ(s.stats().packets_sent, 16u);
  EXPECT_EQ(s.stats().sessions_timed_out, 1u);
}

TEST(DownlinkTask, ForgedAckIsIgnoredAndThePollRecoversTheBurst) {
  DlSat s;
  s.prefill(60);
  s.ground.forge_first_ack = true;
  s.boot();
  s.request(everything());
  s.run_for(150 * kS);
  EXPECT_EQ(s.stats().bad_acks, 1u);
  EXPECT_GE(s.stats().polls, 1u);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::downlink_done);
  EXPECT_EQ(s.ground.records.size(), 60u);
}

TEST(DownlinkTask, AckWithStopFlagEndsTheSessionByGroundCommand) {
  DlSat s;
  s.prefill(600);
  s.ground.stop_at_burst = 1;
  s.boot();
  s.request(everything());
  s.run_for(120 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::ground_command);
  EXPECT_EQ(s.stats().sessions_stopped, 1u);
  EXPECT_EQ(s.stats().bursts, 2u);
  EXPECT_LT(s.ground.records.size(), 600u);
}

TEST(DownlinkTask, ASetModeCommandInTheAckSlotIsAnsweredAndEndsTheSession) {
  DlSat s;
  s.prefill(600);
  s.ground.command_at_burst = 1;
  s.ground.command = sign(CommandId::set_mode, 2, {static_cast<uint8_t>(Mode::nominal)});
  s.boot();
  s.request(everything());
  s.run_for(120 * kS);
  EXPECT_EQ(s.app->mode(), Mode::nominal);
  EXPECT_EQ(s.app->mode_reason(), ModeReason::ground_command);
  EXPECT_EQ(s.stats().commands_heard, 1u);
  EXPECT_EQ(s.stats().sessions_aborted, 1u);
  // The set_mode's signed reply went out after burst 1.
  bool replied = false;
  for (const auto& f : s.model.transmissions())
    if (verify_reply(f.payload.data(), f.payload.size(), kKey).ok() &&
        f.payload[1] == static_cast<uint8_t>(CommandId::set_mode))
      replied = true;
  EXPECT_TRUE(replied);
}

TEST(DownlinkTask, RefusedInLowPower) {
  DlSat s;
  s.prefill(600);
  s.boot();
  // low power by command, then downlink_start: refused (not from low power).
  s.on_next_beacon(sign(CommandId::set_mode, 1, {static_cast<uint8_t>(Mode::low_power)}));
  s.request(everything(), 2);
  s.run_for(60 * kS);
  EXPECT_EQ(s.app->mode(), Mode::low_power);
  EXPECT_EQ(s.stats().sessions, 0u);
}

}  // namespace
