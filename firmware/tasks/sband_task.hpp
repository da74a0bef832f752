// The S-band task (issue 7 items 3-6): owns the SX1280 and shares it, as
// V-R3x did, between two-way ranging and the authenticated crosslink.
// docs/sband.md.
//
// Every `cycle_ms` (5 s) the leader broadcasts a RangingSchedule and then
// ranges as master with each listed teammate in its own slot; a teammate
// that hears the schedule goes slave (address = its id) in its own slot
// only. Slots are timed from the end of the schedule frame (its reception
// at the teammates), plus a configured offset, so no clock sync is needed.
// Between slots the radio listens (RX continuous) for crosslink frames:
// state shares (TeamKnowledge), acks, relays (forwarded once, hop limit
// decremented, duplicates suppressed; every new one goes to the ground
// sink), bulk chunks (reassembled and acked per burst; the link test's
// bytes checked) and range calibrations (a teammate's fit of the pair is
// adopted while ours has none). It shares its own fits, and runs the bulk
// link test when configured. Transmissions are queued and only started when
// their time on air ends before the next ranging slot.
//
// Never blocks: every radio operation is started and the task returns,
// waiting on the SX1280's DIO1 or its next deadline through the scheduler.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/console.hpp"
#include "firmware/comms/bulk_transfer.hpp"
#include "firmware/comms/crosslink_frame.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/sx1280/sx1280.hpp"
#include "firmware/log/log_record.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/range_calibration.hpp"
#include "firmware/nav/team_knowledge.hpp"
#include "firmware/tasks/beacon_task.hpp"

namespace swarmsat::tasks {

inline constexpr size_t kSbandMaxMembers = 8;  // the swarm, this satellite included

struct SbandConfig {
  uint8_t members[kSbandMaxMembers] = {0x3A, 0x3B, 0x3C};  // the swarm, in handover order
  uint8_t member_count = 3;
  uint8_t own_id = 0x3A;
  uint8_t leader = 0;           // the preferred leader; 0: the lowest id of the swarm
  uint32_t cycle_ms = 5000;     // one schedule (and one exchange per teammate) per cycle
  uint16_t slot_ms = 0;         // 0: sband_slot_ms(ranging, tolerance_ms)
  uint16_t tolerance_ms = 20;   // timing slack either side of an exchange (propagation, wake latency)
  uint16_t schedule_offset_ms = 50;  // first slot starts this long after the schedule frame's end
  uint8_t silent_cycles = 3;    // no schedule heard this many cycles: the next in order leads
  bool chaser = false;          // no GPS: ranges update the own filter (relative navigation)
  uint32_t stats_period_ms = 60000;
  uint8_t relay_hops = 2;       // hop limit of relays this satellite originates
  // Crosslink TX turns: after each schedule's ranging window, members take
  // turns of this length in the configured order (a 255-byte frame is 10.6 ms
  // at SF5 / 1625 kHz), timed from the window's end as every member sees it.
  uint16_t turn_ms = 20;
  uint32_t first_cycle_ms = 1000;  // the leader's first schedule, after start (teammates boot)
  drivers::Sx1280LoraConfig lora = drivers::sx1280_crosslink_config();
  drivers::Sx1280RangingConfig ranging = drivers::sx1280_ranging_config();
  nav::TeamConfig team{};
  nav::RangeCalibrationConfig calibration{.sigma_raw_m = 3.0};
  // Share the latest raw GPS fix instead of the filter's estimate: the
  // baseline the thesis compares state sharing with (docs/navigation.md).
  bool share_fixes = false;
  uint32_t team_report_s = 60;      // TEAM lines: each teammate's prediction, for the ground and the simulator
  uint32_t calibration_share_s = 600;  // our fit with each teammate, once converged, this often (0: never)
  // The bulk link test: every bulk_period_s (first at bulk_first_s) a
  // transfer of bulk_bytes to bulk_peer (0: none; 0xFF: each teammate in turn).
  uint8_t bulk_peer = 0;
  uint32_t bulk_bytes = 32768;
  uint32_t bulk_period_s = 1800;
  uint32_t bulk_first_s = 600;
  comms::BulkSenderConfig bulk{};
};

// The duration of one ranging exchange at `rc` (two 4-byte legs, the
// slave's turnaround and the master's 4 ms deadline margin of docs/sx1280.md),
// and the slot that holds it with `tolerance_ms` either side, rounded up to
// 10 ms. At SF10 / 812.5 kHz: 78 ms and 130 ms.
uint32_t sband_exchange_us(const drivers::Sx1280RangingConfig& rc);
uint16_t sband_slot_ms(const drivers::Sx1280RangingConfig& rc, uint16_t tolerance_ms);

// The own estimate and the GPS time, from the nav task (an adapter in the App).
class SbandNavSource {
 public:
  // The own orbit filter (nullptr or not initialised: nothing is shared).
  virtual const nav::OrbitEkf<float>* own_filter() const = 0;
  // GPS seconds at spacecraft time now_us; false while unknown.
  virtual bool gps_time_s(uint64_t now_us, double& t_s) const = 0;
  // The chaser's filter, updated with ranges whenever it is not null (then
  // no calibration pairs are taken: that filter is not independent of the
  // ranges). Null for a satellite with GPS. Mutable: the task propagates it
  // forward to each exchange (never back) and updates it.
  virtual nav::OrbitEkf<float>* relative_filter() { return nullptr; }
  // GPS seconds since which the relative filter has had no other source (the
  // last GPS fix it took): a teammate's surprise over an interval that began
  // before is not applied (the fixes corrected that part already).
  virtual double relative_since_s() const { return 0; }
  // The latest raw GPS fix as an inertial state with its sigmas (for
  // SbandConfig::share_fixes); false when there is none.
  virtual bool latest_fix(nav::SharedState& out) const {
    (void)out;
    return false;
  }

 protected:
  ~SbandNavSource() = default;
};

// Where the ranging results go (the flight log's ranging record).
class RangeSink {
 public:
  virtual void on_range(const flight_log::RangeRecord& r, uint64_t now_us) = 0;

 protected:
  ~RangeSink() = default;
};

// Relays for the ground (the UHF side downlinks them) and bulk chunks.
class RelaySink {
 public:
  virtual void on_ground_relay(const comms::RelayMessage& m, uint8_t via, uint64_t now_us) = 0;
  virtual void on_bulk_chunk(const comms::BulkChunk& c, uint8_t from, uint64_t now_us) = 0;

 protected:
  ~RelaySink() = default;
};

struct SbandPeerStats {
  uint8_t id = 0;
  uint32_t good_ranges = 0, bad_ranges = 0;
  int32_t last_raw = 0;
  int32_t last_fei_hz = 0;
  uint32_t good_frames = 0;
  uint64_t last_frame_ms = 0;  // GPS ms if known, else spacecraft ms
  float last_rssi_dbm = 0;
  uint32_t calibrations_heard = 0;
};

struct SbandStats {
  uint32_t radio_init_failures = 0, radio_errors = 0;
  uint32_t cycles = 0, schedules_sent = 0, schedules_heard = 0, schedules_ignored = 0;
  uint32_t leader_changes = 0, step_downs = 0, takeovers = 0;
  uint32_t master_exchanges = 0, master_results = 0, master_failures = 0;
  uint32_t slave_windows = 0, slave_responses = 0, slave_timeouts = 0, slots_missed = 0;
  uint32_t calibration_pairs = 0, relative_updates = 0;
  uint32_t frames_rx = 0, frames_rejected = 0, crc_errors = 0, replays_acked = 0;
  uint32_t frames_tx = 0, tx_failures = 0, tx_deferred = 0, tx_queue_full = 0;
  uint32_t acks_sent = 0, acks_received = 0, states_sent = 0, resends = 0, states_received = 0;
  uint32_t relays_forwarded = 0, relays_duplicate = 0, relays_to_ground = 0, relays_originated = 0;
  uint32_t bulk_chunks = 0, calibrations_heard = 0, calibrations_sent = 0, calibrations_adopted = 0;
  uint32_t bulk_sessions = 0, bulk_complete = 0, bulk_failed = 0, bulk_received = 0, quiet_deferrals = 0;
  uint32_t rejected_by_reason[comms::kCrosslinkRejectCount] = {};
};

class SbandTask final : public core::Task, public SwarmStatusSource {
 public:
  static constexpr size_t kTxQueue = 4;
  static constexpr size_t kRelaySeen = 16;

  SbandTask(drivers::Sx1280& radio, core::Scheduler& sched, SbandNavSource& nav, app::Console& console,
            const char* node, comms::KeyRef crosslink_key, uint32_t epoch, const SbandConfig& cfg);
  const char* name() const override { return "sband"; }
  void run(const core::RunContext& ctx) override;
  void bind(core::TaskId id) { id_ = id; }
  // The first run, 1 ms from now (the task is not periodic: each run
  // re-arms its own DIO1-or-deadline wait). Call once after bind().
  void start() { sched_.wait_event(id_, radio_.dio1_event(), 1000); }
  // The task is being disabled (low power, safe): the radio goes to sleep
  // (it listens at ~7 mA otherwise), pending slots and queued frames are
  // dropped, a bulk session is abandoned. start() takes it up again.
  void stop();
  void set_range_sink(RangeSink* s) { range_sink_ = s; }
  void set_relay_sink(RelaySink* s) { relay_sink_ = s; }

  // Originates a relay for the ground (kind, bytes), flooded over
  // relay_hops crosslink hops. False if it does not fit or the queue is full.
  bool send_relay(uint8_t kind, const uint8_t* data, size_t len, uint64_t now_us);

  // SwarmStatusSource.
  size_t teammates(uint8_t* ids, size_t max) const override;
  bool range_summary(uint8_t peer, comms::RangeSummary& out) const override;
  bool crosslink_summary(uint8_t peer, comms::CrosslinkSummary& out) const override;

  // When the task wants to run next (it also waits for DIO1): for tests.
  uint64_t next_wake_us() const { return wake_at_us_; }
  uint8_t leader() const { return leader_; }
  bool leading() const { return leader_ == cfg_.own_id; }
  uint16_t slot_ms() const { return slot_ms_; }
  const SbandStats& stats() const { return stats_; }
  const SbandPeerStats* peer_stats(uint8_t id) const;
  const nav::TeamKnowledge& team() const { return team_; }
  const nav::RangeCalibrator* calibrator(uint8_t peer) const;
  // A fit for the ranging with `peer` (set_range_calibration from the
  // ground): invalid_argument for no such teammate or an unsound fit.
  Status set_range_fit(uint8_t peer, const nav::RangeFit& fit);
  const comms::CrosslinkReceiver& receiver() const { return rx_; }
  const comms::BulkSender& bulk_sender() const { return bulk_tx_; }
  // The receiving session from a teammate (nullptr: not a teammate).
  const comms::BulkReceiver* bulk_receiver(uint8_t from) const;
  const SbandConfig& config() const { return cfg_; }

 private:
  enum class Radio : uint8_t { off, rx, tx, master, slave };
  struct Slot {
    uint64_t start_us = 0;
    uint8_t peer = 0;  // master: the slave; slave: the leader
    bool master = false;
  };
  enum class TxKind : uint8_t { schedule, queued, bulk };
  struct TxItem {
    uint8_t len = 0;
    bool immediate = false;  // not held for our turn (the ack that ends a bulk burst)
    uint8_t bytes[comms::kCrosslinkMaxFrame] = {};
  };

  void handle_radio(uint64_t now_us);
  void arm_wake(uint64_t now_us, uint64_t wake_us);
  void plan(uint64_t now_us);
  void on_frame(const uint8_t* buf, size_t len, float rssi, uint64_t now_us);
  void on_schedule(const comms::CrosslinkFrame& f, uint64_t now_us);
  void on_relay(const comms::CrosslinkFrame& f, uint64_t now_us);
  void on_range_result(const drivers::Sx1280RangingResult& r, uint8_t peer, uint64_t now_us);
  void send_schedule(uint64_t now_us);
  void tick_team(uint64_t now_us);
  void check_leader(uint64_t now_us);
  void set_header(comms::CrosslinkType type, uint8_t destination, uint8_t flags, uint64_t sequence);
  bool begin_frame(comms::CrosslinkType type, uint8_t destination, uint8_t flags = 0);
  bool queue(const comms::CrosslinkFrame& f, bool front = false, bool immediate = false);
  bool queue_bytes(const uint8_t* b, size_t len, bool front = false, bool immediate = false);
  bool start_bulk_chunk(uint64_t now_us);
  void tick_bulk(uint64_t now_us);
  void on_bulk_frame(const comms::CrosslinkFrame& f, uint64_t now_us);
  void on_calibration(const comms::CrosslinkFrame& f);
  void share_calibrations(uint64_t now_us);
  void team_lines(uint64_t now_us);
  bool own_state(nav::SharedState& own, double sig[8]) const;
  bool start_tx_item(uint64_t now_us);
  void listen(uint64_t now_us);
  void start_slot(uint64_t now_us);
  uint64_t next_slot_us() const;
  bool ends_before_slot(uint64_t now_us, uint32_t toa_us) const;
  uint64_t ranging_busy_until_us() const;
  uint64_t next_turn_us(uint64_t now_us, uint32_t toa_us) const;
  void update_env(double t_s);
  uint32_t lora_toa_us(size_t len) const;
  void tx_failed(uint64_t now_us);
  size_t own_index() const;
  size_t rank(uint8_t id) const;
  bool member(uint8_t id) const;
  SbandPeerStats* peer_stats_mut(uint8_t id);
  double gps_s(uint64_t now_us, bool& known) const;
  uint64_t frame_ms(uint64_t now_us) const;
  void stats_line(uint64_t now_us);

  drivers::Sx1280& radio_;
  core::Scheduler& sched_;
  SbandNavSource& nav_;
  app::Console& console_;
  const char* node_;
  SbandConfig cfg_;
  comms::KeyRef key_;
  comms::CrosslinkReceiver rx_;
  comms::CrosslinkSequencer seq_;
  nav::TeamKnowledge team_;
  nav::RangeCalibrator cal_[kSbandMaxMembers];
  SbandPeerStats peers_[kSbandMaxMembers];  // by member index
  RangeSink* range_sink_ = nullptr;
  RelaySink* relay_sink_ = nullptr;
  core::TaskId id_ = 0;
  uint16_t slot_ms_ = 0;
  uint32_t exchange_us_ = 0;

  Radio radio_state_ = Radio::off;
  uint64_t radio_retry_us_ = 0;
  uint64_t op_deadline_us_ = 0;
  uint64_t last_poll_us_ = 0;  // the last run that asked the chip what it finished
  uint8_t op_peer_ = 0;
  TxKind tx_kind_ = TxKind::queued;
  uint64_t bulk_seq_pending_ = 0;

  uint8_t leader_ = 0;
  uint64_t last_schedule_us_ = 0;  // heard (or sent, when leading)
  uint64_t next_cycle_us_ = 0;
  uint32_t schedule_seq_ = 0;
  Slot slots_[kSbandMaxMembers];
  size_t slot_count_ = 0;
  size_t slot_next_ = 0;
  uint64_t window_end_us_ = 0;  // end of the last slot of the current schedule

  TxItem txq_[kTxQueue];
  size_t tx_head_ = 0, tx_count_ = 0;
  TxItem last_state_;  // the last state share as sent, for an identical resend
  bool have_last_state_ = false;
  nav::SharedState last_shared_{};
  uint16_t last_share_seq_ = 0;

  struct Seen {
    uint8_t origin = 0;
    uint64_t id = 0;
  };
  Seen seen_[kRelaySeen];
  size_t seen_next_ = 0;

  comms::BulkSender bulk_tx_;
  comms::BulkReceiver bulk_rx_[kSbandMaxMembers];  // by member index: senders' sessions may interleave
  uint64_t next_bulk_us_ = 0;
  uint32_t bulk_count_ = 0;
  uint32_t bulk_rotation_ = 0;  // bulk_peer 0xFF: the member index to try next
  bool bulk_reported_ = true;
  uint64_t quiet_until_us_ = 0;  // a teammate's bulk burst is on the air
  uint64_t next_team_report_us_ = 0;
  uint64_t next_cal_share_us_ = 0;

  nav::ForceEnv env_{};
  double env_time_s_ = -1e18;
  uint64_t next_tick_us_ = 0;
  uint64_t next_stats_us_ = 0;
  uint64_t wake_at_us_ = 0;
  bool started_ = false;
  SbandStats stats_;
  uint8_t rxbuf_[comms::kCrosslinkMaxFrame] = {};
  uint8_t txbuf_[comms::kCrosslinkMaxFrame] = {};
  comms::CrosslinkFrame frame_{};
};

}  // namespace swarmsat::tasks
