// The ground-command handler (DESIGN.md §7, issue 4 item 5): the beacon
// task's uplink sink. Each packet heard in a command window goes through the
// CommandAuthenticator (which persists the sequence before accepting); an
// accepted command acts on the App through CommandPlant and is answered with
// a signed reply (comms::encode_reply) that the beacon task transmits inside
// the window. A rejected frame changes nothing but its counter and gets no
// reply. What each command does: docs/formats/commands.md ("Handling").
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/app/mode_control.hpp"
#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_auth.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/comms/telemetry_snapshot.hpp"
#include "firmware/tasks/beacon_task.hpp"
#include "firmware/nav/range_calibration.hpp"
#include "hal/storage.hpp"

namespace swarmsat::app {

// The command's fit in the calibrator's terms: a = 1 + ppb 1e-9, b in m,
// the variances from the sigmas, no correlation.
nav::RangeFit range_fit_of(const comms::RangeCalibrationArgs& a);

// What ground commands act on, besides the mode machine: the parameters, the
// telemetry a snapshot reports and the reset. The App implements it.
class CommandPlant : public ModeControl {
 public:
  // A parameter already checked against comms::kParamTable.
  virtual Status set_parameter(comms::ParamId id, uint32_t value) = 0;
  // The App's share of a snapshot: mode, boot, power, beacon and scheduler
  // figures, parameters. The handler adds uptime, its counters and the time
  // offset.
  virtual void fill_snapshot(comms::TelemetrySnapshot& s) const = 0;
  // A confirmed ground reboot: persist what must survive, then reset. Does
  // not return on a board; on the simulator bus it returns and the simulator
  // restarts the node.
  virtual void commanded_reset() = 0;
  // downlink_start: enter downlink mode and stream `req` as session
  // `session` (the command's sequence). Returns the log's newest sequence
  // number (0 when empty), or an error when there is no log, the mode table
  // forbids downlink from here, or the battery policy refuses it.
  virtual Result<uint32_t> start_downlink(const comms::DownlinkRequest& req, uint32_t session,
                                          uint64_t now_us) = 0;
  // set_range_calibration: the ranging fit with a teammate, from the
  // ground. An error when there is no S-band task or no such teammate, or
  // the fit is refused as unsound.
  virtual Status set_range_calibration(const comms::RangeCalibrationArgs& fit) = 0;

 protected:
  ~CommandPlant() = default;
};

// A board that gives the command sequence no storage: every read fails, so
// the sequence store never becomes ready and every authentic command is
// refused with storage_error, rather than accepted without replay protection.
class NoCommandStorage final : public hal::Storage {
 public:
  hal::StorageGeometry geometry() const override { return {0, 0, 0}; }
  Status read(uint32_t, uint8_t*, size_t) override { return Status::not_supported; }
  Status program(uint32_t, const uint8_t*, size_t) override { return Status::not_supported; }
  Status erase(uint32_t) override { return Status::not_supported; }
};

struct CommandHandlerStats {
  uint32_t replies = 0;           // replies handed to the radio
  uint32_t replies_unsent = 0;    // built but not sent (TX failed), or not built
  uint32_t commanded_resets = 0;  // resets requested after a good reboot_confirm
};

class CommandHandler final : public tasks::UplinkSink {
 public:
  // `key` must outlive the handler (the build-time key). The sequence store
  // takes two erase units of `store` from `store_base`.
  CommandHandler(comms::KeyRef key, hal::Storage& store, uint32_t store_base, uint8_t satellite_id,
                 CommandPlant& plant)
      : key_(key), sequences_(store, store_base), auth_(key, sequences_, satellite_id),
        plant_(plant) {}
  CommandHandler(const CommandHandler&) = delete;
  CommandHandler& operator=(const CommandHandler&) = delete;

  // Reads the persisted sequence (at boot). Until it succeeds every
  // authentic command is refused with storage_error.
  Status load() { return sequences_.load(); }

  size_t on_uplink(const uint8_t* data, size_t len, float rssi_dbm, uint64_t now_us, uint8_t* reply,
                   size_t reply_cap) override;
  // After a good reboot_confirm's reply has left (or failed): the reset.
  void on_reply_done(bool sent, uint64_t now_us) override;

  // The full snapshot (selector 0) as it would be sent at now_us.
  comms::TelemetrySnapshot snapshot(uint64_t now_us) const;

  const comms::CommandAuthenticator& authenticator() const { return auth_; }
  const SequenceStore& sequences() const { return sequences_; }
  const comms::RebootArming& reboot_arming() const { return arming_; }
  // unix ms - spacecraft ms from the last accepted time_sync; 0 before one.
  int64_t time_offset_ms() const { return time_offset_ms_; }
  bool time_synced() const { return time_synced_; }
  bool reset_pending() const { return reset_pending_; }
  const CommandHandlerStats& stats() const { return stats_; }

 private:
  // Acts on an accepted command; fills the result and any reply data.
  void act(const comms::CommandFrame& f, uint64_t now_us, comms::AckResult& result, uint8_t* data,
           size_t& data_len);

  comms::KeyRef key_;
  SequenceStore sequences_;
  comms::CommandAuthenticator auth_;
  CommandPlant& plant_;
  comms::RebootArming arming_;
  int64_t time_offset_ms_ = 0;
  bool time_synced_ = false;
  bool reset_pending_ = false;
  CommandHandlerStats stats_;
};

}  // namespace swarmsat::app
