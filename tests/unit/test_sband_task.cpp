// The S-band task (firmware/tasks/sband_task) on two and three satellites,
// each with the real SX1280 driver over its own simulator model
// (port_host/sim/devices/sx1280_model), linked by an in-test S-band channel:
// a LoRa frame reaches every other listening model at the end of its time on
// air plus the propagation delay (unless the test's link matrix or drop rule
// says otherwise); a ranging request reaches every other model, and the one
// that answers gets the master a ranging answer with the true distance, each
// unit's affine error being its model's Params. The true orbits are the
// test's own OrbitEkf instances (the satellites' "nav filters"), stepped each
// GPS second; the true distance is taken between them, carried linearly to
// the exchange's time. One simulated clock drives everything: each task runs
// when its DIO1 rises or its deadline comes, as the scheduler would do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/console.hpp"
#include "firmware/comms/crosslink_frame.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/sx1280/sx1280.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"
#include "firmware/nav/time_frames.hpp"
#include "firmware/tasks/sband_task.hpp"
#include "hal/gpio.hpp"
#include "hal/spi.hpp"
#include "port_host/sim/devices/sx1280_model.hpp"
#include "support/fake_hal.hpp"
#include "support/sx1276_bench.hpp"  // WaitLog
#include "support/sx1280_bench.hpp"
#include "support/test_key.hpp"

namespace {

using hal::Status;
using swarmsat::drivers::Sx1280;
using swarmsat::sim::Sx1280Model;
using swarmsat::test::FakeClock;
using swarmsat::test::WaitLog;
namespace comms = swarmsat::comms;
namespace nav = swarmsat::nav;
namespace tasks = swarmsat::tasks;
namespace fl = swarmsat::flight_log;

constexpr hal::EventMask kDio1Event = swarmsat::test::kSx1280Dio1Event;
constexpr double kT0 = 1.40e9;  // GPS seconds at spacecraft time 0 (2024-05)
constexpr uint8_t kIds[3] = {0x3A, 0x3B, 0x3C};

const comms::KeyRef& crosslink_key() {
  static uint8_t k[comms::kDerivedKeySize] = {};
  static const comms::KeyRef ref = [] {
    (void)comms::derive_crosslink_key(swarmsat::test::kTestKeyRef, k);
    return comms::KeyRef{k, sizeof k};
  }();
  return ref;
}

struct OnAir {
  uint64_t start_us, end_us;
  int from;
  bool ranging;
};

// The satellites' truth and "nav filters" (the same objects: filter = truth).
struct Orbits {
  std::vector<nav::OrbitEkf<float>> f;
  double t = 0;  // GPS seconds of every filter
  nav::ForceEnv env{};
  void init(size_t n, double t0) {
    nav::EkfConfig c;
    c.sigma_pos_m = 0.5;
    c.sigma_vel_mps = 0.01;
    f.assign(n, nav::OrbitEkf<float>(c));
    const double week = std::floor(t0 / 604800.0);
    const double jd = nav::julian_date_of_gps(static_cast<uint32_t>(week), t0 - week * 604800.0);
    env = {nav::sun_position(jd), nav::moon_position(jd)};
    const nav::Vec3 r0{6878e3, 0, 0}, v0{0, 7612.6, 0};
    // Teammates a few tens of km along the track, drifting apart radially
    // and out of plane so the distances sweep some km in a few minutes.
    const nav::Vec3 dr[3] = {{0, 0, 0}, {0, -15e3, 0}, {0, 20e3, 5e3}};
    const nav::Vec3 dv[3] = {{0, 0, 0}, {40, 0, 0}, {-20, 0, 15}};
    for (size_t i = 0; i < n; ++i) f[i].initialise(t0, r0 + dr[i], v0 + dv[i], true);
    t = t0;
  }
  void step_to(double t_s) {
    while (t + 1.0 <= t_s + 1e-9) {
      t += 1.0;
      for (auto& x : f) x.predict_to(t, env);
    }
  }
  // Carried from the last whole second with the two-body acceleration (mm over a second).
  nav::Vec3 at(size_t i, double t_s) const {
    const double dt = t_s - f[i].time_s();
    const nav::Vec3 r = f[i].position();
    const double rn = nav::norm(r);
    return r + f[i].velocity() * dt + r * (-0.5 * 3.986004418e14 / (rn * rn * rn) * dt * dt);
  }
  double distance(size_t i, size_t j, double t_s) const { return nav::norm(at(i, t_s) - at(j, t_s)); }
};

// The S-band channel between N models.
class Channel {
 public:
  explicit Channel(const Orbits& orbits) : orbits_(orbits) {}
  void add(Sx1280Model* m) {
    const int i = static_cast<int>(models_.size());
    models_.push_back(m);
    m->set_tx_listener([this, i](const Sx1280Model::TxFrame& f) {
      air.push_back({f.start_us, f.end_us, i, false});
      frames.push_back({i, f.payload, f.start_us});
      for (int j = 0; j < static_cast<int>(models_.size()); ++j)
        if (j != i && linked(i, j)) pending_.push_back({f.end_us + tau_us(i, j, f.end_us), Kind::packet, j, i, f, {}});
    });
    m->set_ranging_request_listener([this, i](const Sx1280Model::RangingRequest& r) {
      for (int j = 0; j < static_cast<int>(models_.size()); ++j)
        if (j != i && linked(i, j)) pending_.push_back({r.end_us + tau_us(i, j, r.end_us), Kind::request, j, i, {}, r});
    });
  }
  bool linked(int i, int j) const { return !link_off[i][j]; }
  double distance(int i, int j, uint64_t at_us) const { return orbits_.distance(i, j, kT0 + at_us / 1e6); }
  uint64_t tau_us(int i, int j, uint64_t at_us) const {
    return static_cast<uint64_t>(std::llround(distance(i, j, at_us) / 299792458.0 * 1e6));
  }
  uint64_t next_event_us() const {
    uint64_t t = Sx1280Model::kNoEvent;
    for (const Sx1280Model* m : models_) t = std::min(t, m->next_event_us());
    for (const Ev& e : pending_) t = std::min(t, e.at);
    return t;
  }
  void advance_to(uint64_t t) {
    for (int guard = 0; guard < 100000; ++guard) {
      auto it = std::min_element(pending_.begin(), pending_.end(),
                                 [](const Ev& x, const Ev& y) { return x.at < y.at; });
      uint64_t models = Sx1280Model::kNoEvent;
      for (const Sx1280Model* m : models_) models = std::min(models, m->next_event_us());
      const uint64_t ev = it == pending_.end() ? Sx1280Model::kNoEvent : it->at;
      const uint64_t next = std::min(models, ev);
      if (next > t) break;
      for (Sx1280Model* m : models_) m->advance_to(next);
      if (ev == next) {
        const Ev e = *it;
        pending_.erase(it);
        handle(e);
      }
    }
    for (Sx1280Model* m : models_) m->advance_to(t);
  }

  std::vector<OnAir> air;  // every LoRa frame and ranging exchange, for the overlap check
  struct Sent {
    int from;
    std::vector<uint8_t> bytes;
    uint64_t start_us;
  };
  std::vector<Sent> frames;
  struct Answer {
    int master, slave;
    uint64_t at_us;
    double distance_m;
  };
  std::vector<Answer> answers;
  bool link_off[3][3] = {};
  // Return true to drop the frame from `from` to `to`.
  std::function<bool(int from, int to, const std::vector<uint8_t>&, uint64_t at)> drop;
  double snr_db = 10.0, rssi_dbm = -85.0;

 private:
  enum class Kind { packet, request, answer };
  struct Ev {
    uint64_t at;
    Kind kind;
    int to, from;
    Sx1280Model::TxFrame frame;
    Sx1280Model::RangingRequest request;
  };
  void handle(const Ev& e) {
    Sx1280Model& to = *models_[e.to];
    switch (e.kind) {
      case Kind::packet: {
        const Sx1280Model::RxState s = to.rx_state();
        const bool same = s.listening && s.packet_type == Sx1280Model::PacketType::lora &&
                          s.spreading_factor == e.frame.air.spreading_factor &&
                          s.bandwidth_hz == e.frame.air.bandwidth_hz && s.frequency_hz == e.frame.frequency_hz;
        if (same && !(drop && drop(e.from, e.to, e.frame.payload, e.at)))
          (void)to.deliver(e.at, e.frame.payload, rssi_dbm, snr_db, true, 0.0);
        break;
      }
      case Kind::request:
        if (to.ranging_request_arrived(e.at, e.request, snr_db, rssi_dbm) == Sx1280Model::SlaveOutcome::answered) {
          const uint64_t end = to.last_response_end_us() + tau_us(e.from, e.to, e.at);
          air.push_back({e.request.start_us, end, e.from, true});
          pending_.push_back({end, Kind::answer, e.from, e.to, {}, e.request});
        }
        break;
      case Kind::answer: {
        const double d = distance(e.to, e.from, e.at);
        if (to.ranging_answer(e.at, {d, snr_db, snr_db, rssi_dbm, 0.0})) answers.push_back({e.to, e.from, e.at, d});
        break;
      }
    }
  }
  const Orbits& orbits_;
  std::vector<Sx1280Model*> models_;
  std::vector<Ev> pending_;
};

using ModelSpi = swarmsat::test::Sx1280ModelSpi<Channel>;
using ModelPin = swarmsat::test::Sx1280ModelPin<Channel>;

class Nav final : public tasks::SbandNavSource {
 public:
  Nav(const Orbits& o, size_t i) : orbits_(o), i_(i) {}
  const nav::OrbitEkf<float>* own_filter() const override { return has_filter ? &orbits_.f[i_] : nullptr; }
  bool gps_time_s(uint64_t now_us, double& t) const override {
    t = kT0 + now_us / 1e6;
    return true;
  }
  nav::OrbitEkf<float>* relative_filter() override { return relative; }
  bool has_filter = true;
  nav::OrbitEkf<float>* relative = nullptr;

 private:
  const Orbits& orbits_;
  size_t i_;
};

struct Sinks final : tasks::RangeSink, tasks::RelaySink {
  void on_range(const fl::RangeRecord& r, uint64_t) override { ranges.push_back(r); }
  void on_ground_relay(const comms::RelayMessage& m, uint8_t via, uint64_t) override {
    relays.push_back(m);
    vias.push_back(via);
  }
  void on_bulk_chunk(const comms::BulkChunk&, uint8_t, uint64_t) override { ++bulk; }
  std::vector<fl::RangeRecord> ranges;
  std::vector<comms::RelayMessage> relays;
  std::vector<uint8_t> vias;
  int bulk = 0;
};

Sx1280Model::Params unit(uint64_t seed, double scale = 1.0, double offset = 0.0) {
  Sx1280Model::Params p;
  p.seed = seed;
  p.range_scale = scale;
  p.range_offset_m = offset;
  return p;
}

// One satellite: model, driver, scheduler, console, nav, task.
struct Sat {
  Sat(Channel& ch, FakeClock& clock, const Orbits& orbits, size_t i, size_t n, const Sx1280Model::Params& p,
      const tasks::SbandConfig& base)
      : model(p),
        spi(ch, model, clock),
        reset(ModelPin::Role::reset, ch, model, clock, log),
        busy(ModelPin::Role::busy, ch, model, clock, log),
        dio1(ModelPin::Role::dio1, ch, model, clock, log),
        drv(spi, reset, busy, dio1, clock),
        power(clock),
        sched(clock, power),
        console(uart),
        navsrc(orbits, i),
        task(drv, sched, navsrc, console, names[i], crosslink_key(), 7, config(base, i, n)) {
    ch.add(&model);
    task.bind(sched.add(task, 1).value());
    task.set_range_sink(&sinks);
    task.set_relay_sink(&sinks);
  }
  static tasks::SbandConfig config(tasks::SbandConfig c, size_t i, size_t n) {
    for (size_t k = 0; k < n; ++k) c.members[k] = kIds[k];
    c.member_count = static_cast<uint8_t>(n);
    c.own_id = kIds[i];
    return c;
  }
  std::vector<std::string> lines(const char* prefix) const {
    std::vector<std::string> out;
    size_t at = 0;
    while (at < uart.text.size()) {
      size_t nl = uart.text.find('\n', at);
      if (nl == std::string::npos) nl = uart.text.size();
      const std::string l = uart.text.substr(at, nl - at);
      if (l.rfind(prefix, 0) == 0) out.push_back(l);
      at = nl + 1;
    }
    return out;
  }
  static constexpr const char* names[3] = {"littlefoot", "petrie", "cera"};
  WaitLog log;
  Sx1280Model model;
  ModelSpi spi;
  ModelPin reset, busy, dio1;
  Sx1280 drv;
  swarmsat::test::FakePower power;
  swarmsat::core::Scheduler sched;
  swarmsat::test::FakeUart uart;
  swarmsat::app::Console console;
  Nav navsrc;
  Sinks sinks;
  tasks::SbandTask task;
  bool paused = false;
  bool dio1_was = false;
  bool ran = false;
  uint32_t runs = 0;
};

class SbandTest : public ::testing::Test {
 protected:
  void make(size_t n, const std::vector<Sx1280Model::Params>& params = {}, const tasks::SbandConfig& cfg = {}) {
    orbits.init(n, kT0);
    for (size_t i = 0; i < n; ++i) {
      const Sx1280Model::Params p = i < params.size() ? params[i] : unit(100 + i);
      sats.push_back(std::make_unique<Sat>(channel, clock, orbits, i, n, p, cfg));
    }
  }
  ~SbandTest() override {
    for (const auto& s : sats) {
      EXPECT_EQ(s->model.busy_violations(), 0u);
      EXPECT_EQ(s->model.nonraw_result_reads() + s->model.unfrozen_result_reads(), 0u);
      for (const WaitLog::Wait& w : s->log.waits) EXPECT_LE(w.timeout_us, 3'000'000u);
    }
  }
  // Runs every task when its DIO1 rises or its wake time comes, on one clock.
  void run_until(uint64_t end_us) {
    for (int guard = 0; guard < 5'000'000 && clock.now_us() < end_us; ++guard) {
      bool any = false;
      for (auto& s : sats) {
        if (s->paused) continue;
        channel.advance_to(clock.now_us());
        const bool d = s->dio1.level();
        const bool edge = d && !s->dio1_was;
        s->dio1_was = d;
        if (!s->ran || edge || clock.now_us() >= s->task.next_wake_us()) {
          s->ran = true;
          orbits.step_to(kT0 + clock.now_us() / 1e6);
          const swarmsat::core::RunContext ctx{clock.now_us(), edge ? swarmsat::core::Wake::event
                                                                    : swarmsat::core::Wake::timeout,
                                               edge ? kDio1Event : 0u};
          s->task.run(ctx);
          ++s->runs;
          s->dio1_was = s->dio1.level();
          any = true;
        }
      }
      if (any) continue;
      uint64_t next = std::min<uint64_t>(channel.next_event_us(), end_us);
      for (auto& s : sats)
        if (!s->paused) next = std::min(next, s->task.next_wake_us());
      const uint64_t whole = (clock.now_us() / 1000000 + 1) * 1000000;  // the orbits' next second
      next = std::min(next, whole);
      if (next <= clock.now_us()) next = clock.now_us() + 1;
      clock.advance_to(next);
      channel.advance_to(next);
      orbits.step_to(kT0 + clock.now_us() / 1e6);
    }
  }
  // One configuration per satellite (members and own id are filled in).
  void make_each(const std::vector<tasks::SbandConfig>& cfgs) {
    orbits.init(cfgs.size(), kT0);
    for (size_t i = 0; i < cfgs.size(); ++i)
      sats.push_back(std::make_unique<Sat>(channel, clock, orbits, i, cfgs.size(), unit(100 + i), cfgs[i]));
  }
  Sat& sat(size_t i) { return *sats[i]; }
  // Signs `f` with `key` and has satellite i's model receive it as soon as it listens.
  void inject(size_t i, const comms::CrosslinkFrame& f, comms::KeyRef key) {
    uint8_t buf[255];
    const auto n = comms::encode_crosslink(f, key, buf, sizeof buf);
    ASSERT_TRUE(n.ok());
    for (int k = 0; k < 1000 && !sat(i).model.rx_state().listening; ++k) run_until(clock.now_us() + 1'000);
    ASSERT_TRUE(sat(i).model.rx_state().listening);
    ASSERT_TRUE(sat(i).model.deliver(clock.now_us() + 10, buf, n.value(), -80, 10));
    run_until(clock.now_us() + 200'000);
  }
  static int count_type(const Channel& ch, int from, comms::CrosslinkType t) {
    int n = 0;
    for (const auto& f : ch.frames)
      if (f.from == from && f.bytes.size() > 1 && f.bytes[1] == static_cast<uint8_t>(t)) ++n;
    return n;
  }

  FakeClock clock;
  Orbits orbits;
  Channel channel{orbits};
  std::vector<std::unique_ptr<Sat>> sats;
};

// ---------------------------------------------------------------- slot

TEST(SbandSlot, SlotLengthComesFromTheExchangesTimeOnAir) {
  const auto rc = swarmsat::drivers::sx1280_ranging_config();
  const uint32_t leg = Sx1280::time_on_air_us(10, swarmsat::drivers::Sx1280Bandwidth::bw812, 1, 12, true, 4);
  EXPECT_NEAR(leg, 36900, 500);  // docs/sx1280.md: 36.9 ms per leg at SF10 / 812.5 kHz
  EXPECT_EQ(tasks::sband_exchange_us(rc), 2 * leg + 150 + 4000);
  EXPECT_EQ(tasks::sband_slot_ms(rc, 20), 120);  // 78 ms + 2 x 20 ms, rounded up to 10 ms
}

// ---------------------------------------------------------------- ranging

TEST_F(SbandTest, LeaderRangesWithEveryTeammateEveryCycleWithoutOverlap) {
  make(3);
  // Crosslink traffic besides the state shares and acks: a relay from one
  // of the three every 0.37 s, each flooded over two hops.
  const uint8_t msg[40] = {7};
  int relays = 0;
  for (uint64_t t = 370'000; t < 61'000'000; t += 370'000) {
    run_until(t);
    relays += sat(relays % 3).task.send_relay(1, msg, sizeof msg, clock.now_us()) ? 1 : 0;
  }
  run_until(61'000'000);
  std::printf("%d relays originated, %zu frames on the air, queue full %u/%u/%u times\n", relays,
              channel.frames.size(), sat(0).task.stats().tx_queue_full, sat(1).task.stats().tx_queue_full,
              sat(2).task.stats().tx_queue_full);
  EXPECT_GT(relays, 150);
  for (int p = 0; p < 3; ++p) {
    // Every relay of the two others reached this one's ground sink, once
    // (but the last ones, still queued at the end).
    const int others = relays - (relays + 2 - p) / 3;
    EXPECT_LE(static_cast<int>(sat(p).sinks.relays.size()), others) << p;
    EXPECT_GE(static_cast<int>(sat(p).sinks.relays.size()), others - 2) << p;
  }
  for (int p = 0; p < 3; ++p) EXPECT_EQ(sat(p).task.stats().tx_failures, 0u);
  const tasks::SbandTask& a = sat(0).task;
  EXPECT_TRUE(a.leading());
  EXPECT_FALSE(sat(1).task.leading());
  EXPECT_FALSE(sat(2).task.leading());
  EXPECT_GE(a.stats().schedules_sent, 12u);
  EXPECT_LE(a.stats().schedules_sent, 13u);
  for (int p = 1; p <= 2; ++p) {
    const tasks::SbandPeerStats* ps = a.peer_stats(kIds[p]);
    ASSERT_NE(ps, nullptr);
    EXPECT_GE(ps->good_ranges, 12u) << p;
    EXPECT_EQ(ps->bad_ranges, 0u) << p;
    EXPECT_GE(sat(p).task.stats().slave_responses, 12u);
    EXPECT_EQ(sat(p).task.stats().schedules_heard, a.stats().schedules_sent);
  }
  EXPECT_EQ(a.stats().slots_missed, 0u);
  // Nothing on the air overlaps anything else (frames and exchanges).
  std::vector<OnAir> air = channel.air;
  std::sort(air.begin(), air.end(), [](const OnAir& x, const OnAir& y) { return x.start_us < y.start_us; });
  for (size_t i = 1; i < air.size(); ++i)
    EXPECT_GE(air[i].start_us, air[i - 1].end_us) << "overlap at " << air[i].start_us;
  // Each cycle: both exchanges within the 5 s.
  int exchanges = 0;
  for (const OnAir& o : air) exchanges += o.ranging ? 1 : 0;
  EXPECT_GE(exchanges, 24);

  // RANGE lines carry the distance within the model's noise (SF10 / 812.5
  // kHz at 10 dB: 3.6 m, docs/sx1280.md), one per answered exchange.
  const std::vector<std::string> lines = sat(0).lines("RANGE ");
  ASSERT_EQ(lines.size(), channel.answers.size());
  ASSERT_EQ(sat(0).sinks.ranges.size(), channel.answers.size());
  double sum2 = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const fl::RangeRecord& r = sat(0).sinks.ranges[i];
    EXPECT_EQ(r.peer, kIds[channel.answers[i].slave]);
    EXPECT_EQ(r.sf, 10);
    EXPECT_EQ(r.bw, comms::kRangingBw812);
    const double err = r.distance_mm / 1000.0 - channel.answers[i].distance_m;
    EXPECT_LT(std::fabs(err), 15.0) << i;
    sum2 += err * err;
    const std::string want = "RANGE node=littlefoot peer=" + std::to_string(r.peer) + " raw=" + std::to_string(r.raw) +
                             " mm=" + std::to_string(r.distance_mm) + " cal_mm=";
    EXPECT_EQ(lines[i].rfind(want, 0), 0u) << lines[i];
    EXPECT_NE(lines[i].find(" rssi="), std::string::npos);
    EXPECT_NE(lines[i].find(" fei="), std::string::npos);
    EXPECT_NE(lines[i].find(" t_ms="), std::string::npos);
  }
  const double rms = std::sqrt(sum2 / lines.size());
  std::printf("%zu exchanges in 61 s, error rms %.2f m; first: %s\n", lines.size(), rms, lines[0].c_str());
  EXPECT_LT(rms, 6.0);
  EXPECT_GT(rms, 1.0);
  // The beacon's summaries.
  uint8_t ids[3];
  EXPECT_EQ(a.teammates(ids, 3), 2u);
  comms::RangeSummary rs;
  ASSERT_TRUE(a.range_summary(0x3B, rs));
  EXPECT_EQ(rs.good_exchanges, a.peer_stats(0x3B)->good_ranges);
  EXPECT_EQ(rs.last_range_raw, static_cast<uint32_t>(a.peer_stats(0x3B)->last_raw) & 0xFFFFFFu);
  comms::CrosslinkSummary cs;
  ASSERT_TRUE(sat(1).task.crosslink_summary(0x3A, cs));
  EXPECT_GE(cs.good_sband, 12u);
  EXPECT_NEAR(cs.sband_rssi_dbm, -85.0, 1.0);
  EXPECT_FALSE(a.range_summary(0x3A, rs));  // not a teammate of itself
  // A STATS-like line every 60 s.
  EXPECT_EQ(sat(0).lines("SBAND node=littlefoot leader=58").size(), 1u);
}

TEST_F(SbandTest, CalibrationConvergesToTheInjectedAffineError) {
  const double scale = 1.004, offset = 37.0;
  make(2, {unit(5, scale, offset), unit(6)});
  run_until(900'000'000);
  const nav::RangeCalibrator* c = sat(0).task.calibrator(0x3B);
  double dmin = 1e18, dmax = 0;
  for (const auto& a : channel.answers) dmin = std::min(dmin, a.distance_m), dmax = std::max(dmax, a.distance_m);
  std::printf("distances %.0f .. %.0f m over %zu exchanges\n", dmin, dmax, channel.answers.size());
  ASSERT_NE(c, nullptr);
  EXPECT_GE(c->stats().accepted, 150u);
  // true = a raw + b with raw = scale d + offset: a = 1 / scale, b = -offset / scale.
  std::printf("fit after %u pairs: a = %.6f (want %.6f), b = %.2f m (want %.2f)\n", c->stats().accepted, c->fit().a,
              1.0 / scale, c->fit().b, -offset / scale);
  EXPECT_NEAR(c->fit().a, 1.0 / scale, 3e-4);
  EXPECT_NEAR(c->fit().b, -offset / scale, 5.0);
  // The calibrated ranges of the last minute are unbiased.
  double bias = 0;
  int n = 0;
  for (size_t i = sat(0).sinks.ranges.size() - 12; i < sat(0).sinks.ranges.size(); ++i) {
    const fl::RangeRecord& r = sat(0).sinks.ranges[i];
    ASSERT_TRUE(r.flags & fl::kRangeFlagReference);
    bias += (r.calibrated_mm - r.reference_mm) / 1000.0;
    ++n;
  }
  EXPECT_LT(std::fabs(bias / n), 3.0);
  // The reference is the true distance: the filters are the truth here.
  const fl::RangeRecord& last = sat(0).sinks.ranges.back();
  EXPECT_NEAR(last.reference_mm / 1000.0, channel.answers.back().distance_m, 1.0);
  // The GPS filter is not coupled to ranges.
  EXPECT_EQ(sat(0).task.stats().relative_updates, 0u);
  // The fit is shared with the teammate (every 10 min once converged), which
  // never ranges as master itself and so adopts it for the pair.
  EXPECT_GE(sat(0).task.stats().calibrations_sent, 1u);
  EXPECT_EQ(sat(1).task.stats().calibrations_adopted, 1u);
  const nav::RangeCalibrator* theirs = sat(1).task.calibrator(0x3A);
  ASSERT_NE(theirs, nullptr);
  EXPECT_NEAR(theirs->fit().a, 1.0 / scale, 5e-4);
  EXPECT_NEAR(theirs->fit().b, -offset / scale, 6.0);
  EXPECT_GT(theirs->fit().var_b, 0.0);
  EXPECT_EQ(sat(1).lines("XCAL node=petrie from=58 peer=59").size(), sat(0).task.stats().calibrations_sent);
}

// The bulk link test: littlefoot sends 8 KiB to petrie in bursts between the
// ranging windows; the ranging goes on, cera (which hears the bursts) keeps
// off the air meanwhile, and petrie gets every byte right.
TEST_F(SbandTest, BulkLinkTestDeliversEveryByteBetweenTheRangingWindows) {
  tasks::SbandConfig lf, other;
  lf.bulk_peer = 0x3B;
  lf.bulk_bytes = 8192;
  lf.bulk_first_s = 3;
  lf.bulk_period_s = 10;
  make_each({lf, other, other});
  run_until(25'000'000);
  const auto tx = sat(0).lines("BULKTX node=littlefoot peer=59");
  ASSERT_GE(tx.size(), 2u);
  for (const std::string& l : tx) {
    EXPECT_NE(l.find("result=complete bytes=8192 total=8192"), std::string::npos) << l;
    // 8192 bytes at 50 kb/s or better: at most 1.31 s (a session also waits for a ranging window to end).
    const size_t at = l.find("dur_ms=");
    ASSERT_NE(at, std::string::npos);
    EXPECT_LE(std::stoul(l.substr(at + 7)), 1310u) << l;
  }
  const auto rx = sat(1).lines("BULK node=petrie from=58");
  ASSERT_EQ(rx.size(), tx.size());
  for (const std::string& l : rx) EXPECT_NE(l.find("bytes=8192 chunks=39 dup=0 errors=0"), std::string::npos) << l;
  EXPECT_EQ(sat(1).task.stats().bulk_received, tx.size());
  // Every chunk was acked by the bitmap of its burst's end: none resent.
  EXPECT_EQ(sat(0).task.bulk_sender().chunks_resent(), 0u);
  // The ranging went on: every exchange of the run answered.
  EXPECT_EQ(sat(0).task.stats().master_failures, 0u);
  EXPECT_GE(sat(0).task.stats().master_results, 8u);
  // Cera heard the chunks for petrie and was never on the air during a burst.
  EXPECT_GE(sat(2).task.stats().rejected_by_reason[static_cast<size_t>(comms::CrosslinkReject::not_for_us)], 39u);
  auto end_of = [&](int from, uint64_t start) {
    for (const OnAir& a : channel.air)
      if (a.from == from && a.start_us == start && !a.ranging) return a.end_us;
    return start;
  };
  int chunks = 0;
  for (const auto& g : channel.frames) {
    if (g.from != 0 || g.bytes.size() < 2 || g.bytes[1] != static_cast<uint8_t>(comms::CrosslinkType::bulk)) continue;
    ++chunks;
    const uint64_t g_end = end_of(0, g.start_us);
    for (const auto& f : channel.frames) {
      if (f.from == 0) continue;
      EXPECT_FALSE(f.start_us < g_end && g.start_us < end_of(f.from, f.start_us)) << "a frame over a chunk";
    }
  }
  EXPECT_EQ(chunks, static_cast<int>(39 * tx.size()));
}

TEST_F(SbandTest, NoStatesNoCalibration) {
  make(2, {unit(5, 1.004, 37.0), unit(6)});
  sat(1).navsrc.has_filter = false;  // the teammate shares nothing
  run_until(30'000'000);
  EXPECT_GE(sat(0).task.peer_stats(0x3B)->good_ranges, 5u);
  EXPECT_EQ(sat(0).task.calibrator(0x3B)->stats().accepted, 0u);
  EXPECT_EQ(sat(1).task.stats().states_sent, 0u);
  for (const fl::RangeRecord& r : sat(0).sinks.ranges) EXPECT_EQ(r.flags & fl::kRangeFlagReference, 0);
}

TEST_F(SbandTest, ChaserUpdatesItsRelativeFilterWithRanges) {
  tasks::SbandConfig cfg;
  cfg.chaser = true;
  make(2, {}, cfg);
  // The fit its GPS phase left (no pairs are taken while a relative filter
  // is given: without a fit the a priori 5 % scale would swamp the ranges).
  nav::RangeFit fit;
  fit.var_a = 1e-10;
  fit.var_b = 0.01;
  ASSERT_EQ(sat(0).task.set_range_fit(0x3B, fit), swarmsat::Status::ok);
  // Littlefoot, the leader, flies without GPS: its relative filter starts
  // 300 m off along the line of sight to petrie.
  nav::EkfConfig ec;
  ec.sigma_pos_m = 500;
  nav::OrbitEkf<float> rel(ec);
  rel.initialise(kT0, orbits.f[0].position() + nav::Vec3{0, 300, 0}, orbits.f[0].velocity(), true);
  sat(0).navsrc.relative = &rel;
  run_until(60'000'000);
  EXPECT_GE(sat(0).task.stats().relative_updates, 8u);
  const nav::Vec3 los = orbits.at(0, rel.time_s()) - orbits.at(1, rel.time_s());
  const nav::Vec3 err = rel.position() - orbits.at(0, rel.time_s());
  std::printf("chaser: %u range updates, line-of-sight error %.1f m (from 300 m)\n",
              sat(0).task.stats().relative_updates, nav::dot(err, los) / nav::norm(los));
  EXPECT_LT(std::fabs(nav::dot(err, los) / nav::norm(los)), 30.0);
  EXPECT_EQ(sat(1).task.stats().relative_updates, 0u);  // no relative filter there
}

// The decision is the nav source's: ranges go into the own filter exactly
// while it hands out a relative filter (SbandConfig::chaser left unset), and
// then no calibration pairs are taken (that filter is made of the ranges):
// the fit learnt before is used as it stands. With the filter taken back,
// pairs resume and ranges no longer touch it.
TEST_F(SbandTest, ARelativeFilterTakesTheRangesAndFreezesTheCalibration) {
  const double scale = 1.004, offset = 37.0;
  make(2, {unit(5, scale, offset), unit(6)});
  ASSERT_FALSE(sat(0).task.config().chaser);
  // The fit as a calibration with GPS would have left it (a little off).
  nav::RangeFit fit;
  fit.a = 1.0 / scale;
  fit.b = -offset / scale + 0.3;
  fit.var_a = 1e-10;
  fit.var_b = 0.01;
  ASSERT_EQ(sat(0).task.set_range_fit(0x3B, fit), swarmsat::Status::ok);
  nav::EkfConfig ec;
  ec.sigma_pos_m = 500;
  nav::OrbitEkf<float> rel(ec);
  rel.initialise(kT0, orbits.f[0].position() + nav::Vec3{0, 200, 0}, orbits.f[0].velocity(), true);
  sat(0).navsrc.relative = &rel;
  run_until(60'000'000);
  const nav::RangeCalibrator* c = sat(0).task.calibrator(0x3B);
  ASSERT_NE(c, nullptr);
  EXPECT_GE(sat(0).task.stats().relative_updates, 8u);
  EXPECT_EQ(sat(0).task.stats().calibration_pairs, 0u);
  EXPECT_EQ(c->stats().accepted, 0u);
  EXPECT_DOUBLE_EQ(c->fit().a, fit.a);  // frozen
  EXPECT_DOUBLE_EQ(c->fit().b, fit.b);
  ASSERT_FALSE(sat(0).sinks.ranges.empty());
  for (const fl::RangeRecord& r : sat(0).sinks.ranges) {
    EXPECT_EQ(r.flags & fl::kRangeFlagReference, 0);
    // The frozen fit calibrates every range.
    EXPECT_NEAR(r.calibrated_mm / 1000.0, fit.a * r.distance_mm / 1000.0 + fit.b, 0.002);
  }
  EXPECT_NE(sat(0).sinks.ranges.back().flags & fl::kRangeFlagChaser, 0);
  EXPECT_GE(rel.time_s(), kT0 + 55.0);  // moved forward to the exchanges
  const nav::Vec3 los = orbits.at(0, rel.time_s()) - orbits.at(1, rel.time_s());
  const nav::Vec3 err = rel.position() - orbits.at(0, rel.time_s());
  EXPECT_LT(std::fabs(nav::dot(err, los) / nav::norm(los)), 30.0);
  // GPS back (no relative filter): pairs again, the filter left alone.
  sat(0).navsrc.relative = nullptr;
  const uint32_t updates = sat(0).task.stats().relative_updates;
  const double t_rel = rel.time_s();
  run_until(120'000'000);
  EXPECT_EQ(sat(0).task.stats().relative_updates, updates);
  EXPECT_DOUBLE_EQ(rel.time_s(), t_rel);
  EXPECT_GE(c->stats().accepted, 8u);
  EXPECT_NE(sat(0).sinks.ranges.back().flags & fl::kRangeFlagReference, 0);
}

// ---------------------------------------------------------------- crosslink

TEST_F(SbandTest, StateShareIsBroadcastAckedAndHeld) {
  make(2);
  run_until(5'000'000);
  const nav::TeamKnowledge::Peer* pb = sat(1).task.team().peer(0x3A);
  ASSERT_NE(pb, nullptr);
  EXPECT_TRUE(pb->theirs.valid());
  EXPECT_NEAR(nav::norm(pb->theirs.position() - orbits.at(0, pb->theirs.time_s())), 0.0, 0.5);
  const nav::TeamKnowledge::Peer* pa = sat(0).task.team().peer(0x3B);
  ASSERT_NE(pa, nullptr);
  EXPECT_TRUE(pa->ours.valid());  // littlefoot's state, acknowledged by petrie
  EXPECT_FALSE(pa->awaiting);
  EXPECT_GE(sat(0).task.team().stats().acks, 1u);
  EXPECT_GE(sat(1).task.stats().acks_sent, 1u);
  EXPECT_EQ(sat(0).task.stats().resends, 0u);
  EXPECT_GE(count_type(channel, 0, comms::CrosslinkType::state_share), 1);
}

TEST_F(SbandTest, LostAckLeadsToExactlyOneResend) {
  make(2);
  // Petrie's acks to littlefoot are lost for the first 10 s.
  channel.drop = [](int from, int to, const std::vector<uint8_t>& b, uint64_t at) {
    return from == 1 && to == 0 && b.size() > 1 && b[1] == static_cast<uint8_t>(comms::CrosslinkType::ack) &&
           at < 10'000'000;
  };
  run_until(60'000'000);
  EXPECT_EQ(sat(0).task.team().stats().resends, 1u);
  EXPECT_EQ(sat(0).task.stats().resends, 1u);
  const nav::TeamKnowledge::Peer* pa = sat(0).task.team().peer(0x3B);
  ASSERT_NE(pa, nullptr);
  EXPECT_TRUE(pa->ours.valid());
  EXPECT_FALSE(pa->awaiting);
  // The resend was the identical bytes, acknowledged as a replay.
  EXPECT_GE(sat(1).task.stats().replays_acked, 1u);
  EXPECT_GE(sat(1).task.receiver().counters().of(comms::CrosslinkReject::replay), 1u);
  std::vector<std::vector<uint8_t>> shares;
  for (const auto& f : channel.frames)
    if (f.from == 0 && f.bytes[1] == static_cast<uint8_t>(comms::CrosslinkType::state_share)) shares.push_back(f.bytes);
  ASSERT_GE(shares.size(), 2u);
  EXPECT_EQ(shares[shares.size() - 1], shares[shares.size() - 2]);
}

TEST_F(SbandTest, RelayIsForwardedOnceWithTheHopLimitDecrementedAndDuplicatesSuppressed) {
  make(3);
  // A chain: littlefoot - petrie - cera (littlefoot and cera do not hear each other).
  channel.link_off[0][2] = channel.link_off[2][0] = true;
  run_until(200'000);
  const uint8_t msg[5] = {1, 2, 3, 4, 5};
  ASSERT_TRUE(sat(0).task.send_relay(9, msg, sizeof msg, clock.now_us()));
  run_until(3'000'000);
  // Petrie hands it to the ground and forwards it with hop limit 1; cera
  // hands it to the ground and forwards it with hop limit 0; nobody twice.
  ASSERT_EQ(sat(1).sinks.relays.size(), 1u);
  EXPECT_EQ(sat(1).sinks.relays[0].hop_limit, 2);
  EXPECT_EQ(sat(1).sinks.vias[0], 0x3A);
  ASSERT_EQ(sat(2).sinks.relays.size(), 1u);
  EXPECT_EQ(sat(2).sinks.relays[0].hop_limit, 1);
  EXPECT_EQ(sat(2).sinks.relays[0].origin, 0x3A);
  EXPECT_EQ(sat(2).sinks.vias[0], 0x3B);
  EXPECT_EQ(sat(2).sinks.relays[0].length, 5);
  EXPECT_EQ(sat(2).sinks.relays[0].payload[4], 5);
  EXPECT_EQ(sat(0).sinks.relays.size(), 0u);  // its own, echoed back
  EXPECT_EQ(sat(1).task.stats().relays_forwarded, 1u);
  EXPECT_EQ(sat(2).task.stats().relays_forwarded, 1u);
  EXPECT_EQ(count_type(channel, 1, comms::CrosslinkType::relay), 1);
  EXPECT_EQ(count_type(channel, 2, comms::CrosslinkType::relay), 1);
  EXPECT_GE(sat(1).task.stats().relays_duplicate, 1u);  // cera's forward came back
  EXPECT_GE(sat(0).task.stats().relays_duplicate, 1u);  // petrie's forward of its own
  // The forwarded frames say so on the air.
  for (const auto& f : channel.frames) {
    if (f.bytes[1] != static_cast<uint8_t>(comms::CrosslinkType::relay)) continue;
    comms::CrosslinkFrame fr;
    ASSERT_TRUE(comms::decode_crosslink(f.bytes.data(), f.bytes.size(), crosslink_key(), fr).accepted);
    EXPECT_EQ(fr.message.relay.hop_limit, 2 - f.from);
  }
}

TEST_F(SbandTest, FrameWithABadTagIsRejectedAndCounted) {
  make(2);
  run_until(2'000'000);
  // A relay signed with another key, heard by petrie while it listens.
  uint8_t other[comms::kDerivedKeySize] = {1, 2, 3};
  comms::CrosslinkFrame f;
  f.header.type = comms::CrosslinkType::relay;
  f.header.source = 0x3C;
  f.header.sequence = comms::crosslink_sequence(1, 1);
  comms::RelayMessage m;
  m.origin = 0x3C;
  m.hop_limit = 3;
  m.message_id = 99;
  m.length = 1;
  f.message.set(m);
  inject(1, f, {other, sizeof other});
  run_until(clock.now_us() + 1'000'000);
  EXPECT_EQ(sat(1).task.receiver().counters().of(comms::CrosslinkReject::bad_tag), 1u);
  EXPECT_GE(sat(1).task.stats().frames_rejected, 1u);
  EXPECT_EQ(sat(1).task.stats().relays_forwarded, 0u);
  EXPECT_TRUE(sat(1).sinks.relays.empty());
}

TEST_F(SbandTest, BulkChunksAreAckedIntoTheSinkAndCalibrationsSetNothing) {
  make(2);
  run_until(2'000'000);
  // Two frames from a third satellite (0x3C), signed with the swarm key, ack requested.
  comms::CrosslinkFrame f;
  f.header.type = comms::CrosslinkType::bulk;
  f.header.flags = comms::kCrosslinkAckRequested;
  f.header.source = 0x3C;
  f.header.destination = 0x3B;
  f.header.sequence = comms::crosslink_sequence(3, 10);
  comms::BulkChunk b;
  b.transfer_id = 5;
  b.total = 100;
  b.length = 50;
  f.message.set(b);
  inject(1, f, crosslink_key());
  comms::RangeCalibration c;
  c.peer = 0x3A;
  c.sf = 10;
  c.bw = comms::kRangingBw812;
  c.gps_ms = comms::kCrosslinkGpsMsMin + 1000;
  c.scale_ppb = 4000000;
  c.offset_mm = 37000;
  c.sigma_scale = 10;
  c.sigma_offset = 50;
  c.samples = 30;
  f.header.type = comms::CrosslinkType::range_calibration;
  f.header.sequence = comms::crosslink_sequence(3, 11);
  f.message.set(c);
  inject(1, f, crosslink_key());
  run_until(clock.now_us() + 1'000'000);
  EXPECT_EQ(sat(1).sinks.bulk, 1);
  EXPECT_EQ(sat(1).task.stats().bulk_chunks, 1u);
  EXPECT_EQ(sat(1).task.stats().calibrations_heard, 1u);
  EXPECT_EQ(sat(1).lines("XCAL node=petrie from=60 peer=58 scale_ppb=4000000 offset_mm=37000").size(), 1u);
  // Both acknowledged to 0x3C, on the air.
  int acks_to_cera = 0;
  for (const auto& fr : channel.frames) {
    comms::CrosslinkFrame d;
    if (fr.from != 1) continue;
    if (!comms::decode_crosslink(fr.bytes.data(), fr.bytes.size(), crosslink_key(), d).accepted) continue;
    if (d.header.type == comms::CrosslinkType::ack && d.header.destination == 0x3C) ++acks_to_cera;
  }
  EXPECT_EQ(acks_to_cera, 2);
  // Nothing was set: both calibrators are still at their a priori.
  EXPECT_EQ(sat(1).task.calibrator(0x3A)->fit().a, 1.0);
  EXPECT_EQ(sat(1).task.calibrator(0x3A)->fit().b, 0.0);
}

// ---------------------------------------------------------------- leadership

TEST_F(SbandTest, SilentLeaderIsReplacedWithinThreeCyclesAndStepsBackIn) {
  make(3);
  run_until(12'000'000);
  ASSERT_TRUE(sat(0).task.leading());
  sat(0).paused = true;  // littlefoot goes silent (its radio stays as it was)
  const auto schedule_times = [this](int from) {
    std::vector<uint64_t> t;
    for (const auto& f : channel.frames)
      if (f.from == from && f.bytes[1] == static_cast<uint8_t>(comms::CrosslinkType::ranging_schedule))
        t.push_back(f.start_us);
    return t;
  };
  const uint64_t last_a = schedule_times(0).back();
  const uint32_t b_before = sat(1).task.stats().schedules_sent;
  run_until(12'000'000 + 3 * 5'000'000 + 1'000'000);
  EXPECT_TRUE(sat(1).task.leading());  // petrie, next in order
  EXPECT_FALSE(sat(2).task.leading());
  EXPECT_EQ(sat(2).task.leader(), 0x3B);
  EXPECT_EQ(sat(1).task.stats().takeovers, 1u);
  EXPECT_GT(sat(1).task.stats().schedules_sent, b_before);
  ASSERT_FALSE(schedule_times(1).empty());
  const uint64_t first_b = schedule_times(1).front();
  EXPECT_GT(first_b - last_a, 3u * 5'000'000u);  // not before 3 silent cycles
  EXPECT_LE(first_b - last_a, 3u * 5'000'000u + 1'000'000u);
  std::printf("handover: petrie's first schedule %.3f s after littlefoot's last\n", (first_b - last_a) / 1e6);
  const uint32_t c_before = sat(0).task.stats().master_results;
  run_until(45'000'000);
  // Petrie ranges with cera (and fails with the silent littlefoot).
  EXPECT_GE(sat(1).task.peer_stats(0x3C)->good_ranges, 4u);
  EXPECT_GE(sat(1).task.peer_stats(0x3A)->bad_ranges, 4u);
  EXPECT_EQ(sat(0).task.stats().master_results, c_before);
  // Littlefoot comes back: petrie hears the lower-ordered leader and steps down.
  sat(0).paused = false;
  run_until(60'000'000);
  EXPECT_TRUE(sat(0).task.leading());
  EXPECT_FALSE(sat(1).task.leading());
  EXPECT_EQ(sat(1).task.stats().step_downs, 1u);
  EXPECT_EQ(sat(2).task.leader(), 0x3A);
}

// ---------------------------------------------------------------- faults

// Littlefoot and cera out of each other's reach, petrie between them: cera
// ends up leading its side, petrie keeps following littlefoot (the earlier
// in the rotation) and ignores cera's schedules, so littlefoot's exchanges
// with it go on.
TEST_F(SbandTest, MemberBetweenTwoLeadersFollowsTheEarlier) {
  make(3);
  channel.link_off[0][2] = channel.link_off[2][0] = true;
  run_until(90'000'000);
  EXPECT_TRUE(sat(0).task.leading());
  EXPECT_TRUE(sat(2).task.leading());
  EXPECT_EQ(sat(1).task.leader(), 0x3A);
  EXPECT_GT(sat(1).task.stats().schedules_ignored, 5u);
  const tasks::SbandPeerStats* lp = sat(0).task.peer_stats(0x3B);
  ASSERT_NE(lp, nullptr);
  EXPECT_GE(lp->good_ranges, 15u);
  EXPECT_LE(lp->bad_ranges, 1u);
  // Cera's exchanges with petrie are not answered: petrie listens to littlefoot.
  EXPECT_EQ(sat(2).task.peer_stats(0x3B)->good_ranges, 0u);
}

// Disabled (low power): the radio sleeps; enabled again, the ranging resumes.
TEST_F(SbandTest, StopSleepsTheRadioAndStartResumes) {
  make(2);
  run_until(20'000'000);
  const uint32_t before = sat(0).task.peer_stats(0x3B)->good_ranges;
  EXPECT_GE(before, 3u);
  sat(0).task.stop();
  sat(0).paused = true;
  EXPECT_EQ(sat(0).drv.state(), swarmsat::drivers::Sx1280State::sleep);
  run_until(40'000'000);
  sat(0).paused = false;
  sat(0).task.start();
  run_until(60'000'000);
  EXPECT_GE(sat(0).task.peer_stats(0x3B)->good_ranges, before + 3);
}

TEST_F(SbandTest, StuckBusyIsCountedAndTheTaskKeepsRunning) {
  make(2);
  run_until(6'000'000);
  sat(1).model.set_busy_stuck(true);
  run_until(12'000'000);
  sat(1).model.set_busy_stuck(false);
  std::printf("stuck BUSY 6..12 s: %u BUSY timeouts, %u radio errors, %u init failures, %u bad ranges at the master\n",
              sat(1).drv.counters().busy_timeouts, sat(1).task.stats().radio_errors,
              sat(1).task.stats().radio_init_failures, sat(0).task.peer_stats(0x3B)->bad_ranges);
  const uint32_t good_before = sat(0).task.peer_stats(0x3B)->good_ranges;
  run_until(40'000'000);
  EXPECT_GT(sat(1).drv.counters().busy_timeouts, 0u);
  EXPECT_GT(sat(1).task.stats().radio_errors + sat(1).task.stats().radio_init_failures, 0u);
  EXPECT_GE(sat(0).task.peer_stats(0x3B)->bad_ranges, 1u);
  // Ranging resumed after the fault.
  EXPECT_GE(sat(0).task.peer_stats(0x3B)->good_ranges, good_before + 4u);
  // It kept running without spinning: a bounded number of runs.
  std::printf("petrie ran %u times in 40 s; littlefoot ranged it %u times after the fault\n", sat(1).runs,
              sat(0).task.peer_stats(0x3B)->good_ranges - good_before);
  EXPECT_LT(sat(1).runs, 20000u);
}

}  // namespace
