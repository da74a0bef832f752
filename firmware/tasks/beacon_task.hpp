// Beacon: every beacon period (30 s, V-R3x) the 45-byte V-R3x beacon on the
// UHF radio, then a command window (10 s) listening for uplinks. The task
// never blocks: it starts the transmission, returns, and is woken by the
// radio's DIO0 (TxDone, RxDone) or by its timeout. Quiet in deploy mode.
#pragma once
#include <cstdint>

#include "firmware/app/board.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"

namespace swarmsat::tasks {

// Receives what the radio heard in a command window (authentication and
// dispatch live behind it).
class UplinkSink {
 public:
  virtual void on_uplink(const uint8_t* data, size_t len, float rssi_dbm, uint64_t now_us) = 0;

 protected:
  ~UplinkSink() = default;
};

struct BeaconStats {
  uint32_t sent = 0;
  uint32_t tx_failures = 0;     // start or TxDone failed / timed out
  uint32_t radio_failures = 0;  // init failed (no radio answering)
  uint32_t uplinks = 0;         // packets heard in windows
  uint32_t uplink_crc_errors = 0;
  uint32_t windows = 0;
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
  const BeaconStats& stats() const { return stats_; }
  // The beacon as it would be sent now (pure: for tests and the ground).
  comms::Beacon build(uint64_t now_us) const;

 private:
  enum class State : uint8_t { idle, transmitting, listening };
  void start_beacon(uint64_t now_us);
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
  core::TaskId id_ = 0;
  State state_ = State::idle;
  bool radio_ready_ = false;
  uint32_t packet_id_ = 0;
  uint64_t window_end_us_ = 0;
  BeaconStats stats_;
};

}  // namespace swarmsat::tasks
