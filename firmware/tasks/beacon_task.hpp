// Beacon: every beacon period (30 s, V-R3x) the 45-byte V-R3x beacon on the
// UHF radio, then a command window (10 s) listening for uplinks. An uplink
// that earns a reply (an accepted command) is answered inside the window:
// RX stops, the reply goes out, and RX resumes until the window's end, which
// a reply never moves. The task never blocks: it starts a transmission or
// reception, returns, and is woken by the radio's DIO0 (TxDone, RxDone) or by
// its timeout. Quiet in deploy mode, and in downlink mode, where the downlink
// task has the radio (the reply to the command that started the session ends
// the window at once, handing the radio over).
//
//   idle --period--> transmitting --TxDone--> listening --window end--> idle
//                                              |     ^
//                                   reply to send     TxDone / TX timeout
//                                              v     |
//                                              replying
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/board.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_auth.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"
#include "firmware/tasks/dosimeter_task.hpp"

namespace swarmsat::tasks {

// The orbit filter's status for the 'N' summary (the nav task gives it).
class NavStatusSource {
 public:
  // False while there is no estimate to report.
  virtual bool nav_summary(uint64_t now_us, comms::NavSummary& out) const = 0;

 protected:
  ~NavStatusSource() = default;
};

// The swarm's crosslink and ranging state for the flown 0x3A..0x3C and
// 0xFA..0xFC summaries (docs/formats/beacon.md): the S-band task's.
class SwarmStatusSource {
 public:
  // Teammates with something to report, in a stable order; at most `max`.
  virtual size_t teammates(uint8_t* ids, size_t max) const = 0;
  virtual bool range_summary(uint8_t peer, comms::RangeSummary& out) const = 0;
  virtual bool crosslink_summary(uint8_t peer, comms::CrosslinkSummary& out) const = 0;

 protected:
  ~SwarmStatusSource() = default;
};

// One beacon's rotating summary: 'H' health, 'C' commands, 'R' radiation,
// 'N' navigation, 'r' ranging with `peer`, 'x' crosslink with `peer`.
inline constexpr size_t kMaxBeaconTeammates = 3;  // the flown selectors: 0x3A..0x3C

struct SummarySlot {
  char kind = 'H';
  uint8_t peer = 0;
};
// The rotation by packet id over what is available: 'H', 'C', 'R' (a valid
// dosimeter reading), 'N' (a filter estimate), then 'r' and 'x' for each
// teammate whose id has a flown selector (0x3A..0x3C), in the order given.
SummarySlot summary_slot(uint32_t packet_id, bool radiation, bool navigating, const uint8_t* peers, size_t n_peers);

// Receives what the radio heard in a command window (authentication and
// dispatch live behind it).
class UplinkSink {
 public:
  // One packet heard in a window (never a teammate's beacon). Returns the
  // length of a reply written to reply[0..reply_cap) for the radio to send
  // now, or 0 for none (a rejected frame gets no reply).
  virtual size_t on_uplink(const uint8_t* data, size_t len, float rssi_dbm, uint64_t now_us,
                           uint8_t* reply, size_t reply_cap) = 0;
  // The reply returned by the last on_uplink() has left the radio (sent) or
  // could not be sent (TX failed to start or no TxDone by its timeout).
  virtual void on_reply_done(bool sent, uint64_t now_us) = 0;

 protected:
  ~UplinkSink() = default;
};

struct BeaconStats {
  uint32_t sent = 0;
  uint32_t tx_failures = 0;     // start or TxDone failed / timed out
  uint32_t radio_failures = 0;  // init failed (no radio answering)
  uint32_t uplinks = 0;           // packets heard in windows, teammates' beacons aside
  uint32_t teammate_beacons = 0;  // 45-byte broadcasts (byte 0 = 0xFF) heard in windows
  uint32_t uplink_crc_errors = 0;
  uint32_t windows = 0;
  uint32_t replies_sent = 0;
  uint32_t reply_failures = 0;   // a reply whose TX did not start or finish
  int32_t last_uplink_rssi_dbm = -137;
};

class BeaconTask final : public core::Task {
 public:
  BeaconTask(drivers::Sx1276& radio, core::Scheduler& sched, const app::ModeControl& modes,
             const app::Telemetry& tlm, const uint32_t& boot_count, const app::AppConfig& cfg,
             app::Console& console)
      : radio_(radio), sched_(sched), modes_(modes), tlm_(tlm), boot_count_(boot_count),
        cfg_(cfg), console_(console) {}
  const char* name() const override { return "beacon"; }
  void run(const core::RunContext& ctx) override;
  // The scheduler id of this task (for its event waits); set once by the App.
  void bind(core::TaskId id) { id_ = id; }
  void set_uplink_sink(UplinkSink* sink) { sink_ = sink; }
  // The command counters the beacon reports (state_errors, the 'C' summary).
  void set_command_counters(const comms::CommandAuthenticator* auth) { auth_ = auth; }
  // The dosimeter whose latest reading the 'R' summary carries (rotating
  // 'H', 'C', 'R' by packet id mod 3 while it has a valid reading; 'H' and
  // 'C' alternate otherwise).
  void set_dosimeter(const DosimeterTask* d) { dosimeter_ = d; }
  // The orbit filter whose status the 'N' summary carries (rotating in once
  // it has an estimate).
  void set_nav(const NavStatusSource* n) { nav_ = n; }
  void set_swarm(const SwarmStatusSource* s) { swarm_ = s; }
  const BeaconStats& stats() const { return stats_; }
  // Not using the radio (no beacon, window or reply in progress): the
  // downlink task may take it.
  bool radio_idle() const { return state_ == State::idle; }
  // The beacon as it would be sent now (pure: for tests and the ground).
  comms::Beacon build(uint64_t now_us) const;

 private:
  enum class State : uint8_t { idle, transmitting, listening, replying };
  void start_beacon(uint64_t now_us);
  bool on_packet(uint64_t now_us);
  void start_reply(size_t len, uint64_t now_us);
  void finish_reply(const core::RunContext& ctx);
  void listen_until_window_end(uint64_t now_us, bool restart_rx);
  void end_window();
  void report(const char* what, uint64_t now_us, uint32_t value);

  drivers::Sx1276& radio_;
  core::Scheduler& sched_;
  const app::ModeControl& modes_;
  const app::Telemetry& tlm_;
  const uint32_t& boot_count_;
  const app::AppConfig& cfg_;
  app::Console& console_;
  UplinkSink* sink_ = nullptr;
  const comms::CommandAuthenticator* auth_ = nullptr;
  const DosimeterTask* dosimeter_ = nullptr;
  const NavStatusSource* nav_ = nullptr;
  const SwarmStatusSource* swarm_ = nullptr;
  core::TaskId id_ = 0;
  State state_ = State::idle;
  bool radio_ready_ = false;
  uint32_t packet_id_ = 0;
  uint64_t window_end_us_ = 0;
  BeaconStats stats_;
  uint8_t reply_[comms::kReplyMaxSize] = {};
};

}  // namespace swarmsat::tasks
