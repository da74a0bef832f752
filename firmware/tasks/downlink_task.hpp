// Bulk downlink (issue 5 item 5): streams a requested range of flight-log
// records to the ground at the UHF high-rate setting, in bursts of numbered
// packets, each burst answered by a signed bitmap so only what the ground
// missed is sent again. The protocol and its frames: docs/formats/downlink.md
// (codecs in firmware/comms/downlink_frame).
//
// A session starts with an accepted downlink_start command (the App puts the
// satellite in downlink mode and calls start()); the beacon task hands the
// radio over after the command's reply. Then, until the session ends:
//
//   burst: resend the packets not yet acknowledged, then new ones built from
//          the log cursor, up to burst_packets, back to back;
//   ack slot: listen ack_window_ms for the ground's ack of this burst; a
//          command heard there goes to the command handler (its reply is sent
//          at once), so the ground can steer or stop the session; no ack:
//          send a 9-byte poll and listen again, up to max_polls times.
//
// It ends (and asks for nominal mode) when the packet flagged end-of-range and
// everything before it is acknowledged (downlink_done), when max_polls polls
// in a row go unanswered or session_limit_s has passed (downlink_timeout),
// or on an ack with the stop flag (ground_command); and it stops at once
// when anything else takes the satellite out of downlink mode (abort()).
// Nothing is kept across sessions: the ground resumes by asking for what it
// still lacks (the coverage fields make that exact).
//
// The task never blocks: it starts a transmission or reception and waits on
// the radio's DIO0 with a timeout, like the beacon task.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"
#include "firmware/log/log_store.hpp"
#include "firmware/tasks/beacon_task.hpp"

namespace swarmsat::tasks {

struct DownlinkConfig {
  uint8_t burst_packets = 16;     // 1 .. comms::kDownlinkMaxBurst
  uint32_t ack_window_ms = 1000;  // listening for an ack after a burst or poll
  uint8_t max_polls = 4;          // unanswered polls in a row before giving up
  uint32_t session_limit_s = 1800;
  drivers::Sx1276Config radio = drivers::sx1276_downlink_config();
};

struct DownlinkStats {
  uint32_t sessions = 0;
  uint32_t sessions_done = 0;
  uint32_t sessions_timed_out = 0;
  uint32_t sessions_stopped = 0;   // by an ack's stop flag
  uint32_t sessions_aborted = 0;   // the mode changed under it
  uint32_t bursts = 0;
  uint32_t packets_sent = 0;       // data packets, resends included
  uint32_t packets_resent = 0;
  uint32_t records_sent = 0;       // in first transmissions
  uint32_t record_bytes_sent = 0;  // likewise
  uint32_t acks = 0;
  uint32_t bad_acks = 0;           // wrong tag, session or burst
  uint32_t polls = 0;
  uint32_t tx_failures = 0;
  uint32_t log_errors = 0;         // the log store returned an error
  uint32_t commands_heard = 0;     // other frames handed to the command handler
};

class DownlinkTask final : public core::Task {
 public:
  // `downlink_key` is the derived key (comms::derive_downlink_key), owned by
  // the caller. `beacon` may be null (no beacon task: the radio is ours).
  DownlinkTask(drivers::Sx1276& radio, core::Scheduler& sched, app::ModeControl& modes,
               flight_log::LogStore& log, const BeaconTask* beacon, uint8_t satellite_id,
               comms::KeyRef downlink_key, app::Console& console, const DownlinkConfig& cfg = {})
      : radio_(radio), sched_(sched), modes_(modes), log_(log), beacon_(beacon),
        satellite_id_(satellite_id), key_(downlink_key), console_(console), cfg_(cfg) {}
  const char* name() const override { return "downlink"; }
  void run(const core::RunContext& ctx) override;
  void bind(core::TaskId id) { id_ = id; }
  // Commands heard in the ack slot go here (the command handler).
  void set_uplink_sink(UplinkSink* sink) { sink_ = sink; }

  // Whether a session could start now (the log is mounted).
  bool can_start() const { return log_.mounted(); }
  // A new session for `req` (replacing any running one); `session` is the
  // downlink_start's sequence number. The first burst goes out once the
  // radio is free (after the start command's reply).
  Status start(const comms::DownlinkRequest& req, uint32_t session, uint64_t now_us);
  // Ends the session at once (the mode is leaving downlink): radio to
  // standby, nothing more is sent.
  void abort();

  bool active() const { return active_; }
  uint32_t session() const { return session_; }
  const DownlinkStats& stats() const { return stats_; }

 private:
  enum class State : uint8_t { idle, sending, listening, polling, replying };
  struct Slot {
    bool used = false;      // holds a packet not yet acknowledged
    bool end = false;       // the packet flagged end-of-range
    uint32_t order = 0;     // build order: resends go out in it
    uint8_t sent = 0;       // transmissions so far
    uint8_t len = 0;
    uint8_t bytes[comms::kDownlinkMaxPacket] = {};
  };

  bool take_radio();
  void start_burst(uint64_t now_us);
  bool build_packet(Slot& s);
  void send_next(uint64_t now_us);
  void listen(uint64_t now_us, uint64_t until_us, bool restart_rx);
  void on_ack_slot(const core::RunContext& ctx);
  bool on_packet(uint64_t now_us);
  void apply_ack(const comms::DownlinkAck& a, uint64_t now_us);
  void send_poll(uint64_t now_us);
  bool finish_tx_or_wait(const core::RunContext& ctx, bool& ok);
  void finish(app::ModeReason why, uint64_t now_us);
  void release_radio();
  void report(const char* what, uint64_t now_us);
  bool all_acked() const;

  drivers::Sx1276& radio_;
  core::Scheduler& sched_;
  app::ModeControl& modes_;
  flight_log::LogStore& log_;
  const BeaconTask* beacon_;
  uint8_t satellite_id_;
  comms::KeyRef key_;
  app::Console& console_;
  DownlinkConfig cfg_;
  UplinkSink* sink_ = nullptr;
  core::TaskId id_ = 0;

  State state_ = State::idle;
  bool active_ = false;
  bool fresh_ = false;        // started, first burst not yet sent
  bool in_sink_ = false;      // inside the command handler's call
  bool radio_taken_ = false;
  uint32_t session_ = 0;
  comms::DownlinkRequest req_{};
  flight_log::LogCursor cursor_;
  flight_log::LogRecord pending_{};
  bool has_pending_ = false;
  bool end_built_ = false;
  uint32_t covers_from_ = 0;
  uint32_t next_order_ = 0;
  uint64_t started_us_ = 0;
  uint64_t listen_until_us_ = 0;
  uint16_t burst_ = 0;
  uint8_t burst_slots_[comms::kDownlinkMaxBurst] = {};  // slot of each packet in the burst
  uint8_t burst_len_ = 0;
  uint8_t burst_pos_ = 0;                                // next to send
  uint8_t polls_ = 0;
  Slot slots_[comms::kDownlinkMaxBurst];
  uint8_t poll_[comms::kDownlinkPollSize] = {};
  uint8_t reply_[comms::kReplyMaxSize] = {};
  DownlinkStats stats_;
};

}  // namespace swarmsat::tasks
