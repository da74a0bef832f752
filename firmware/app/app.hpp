// The App owns every object of the flight software: scheduler, tasks, mode
// machine, boot record. A board composes hal/ objects into a Board and hands
// it here; nothing in firmware/ knows which target it runs on.
#pragma once
#include <cstdint>
#include <optional>

#include "firmware/app/board.hpp"
#include "firmware/app/boot_record.hpp"
#include "firmware/app/command_handler.hpp"
#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/app/selftest.hpp"
#include "firmware/app/task_table.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/ads122c04/ads122c04.hpp"
#include "firmware/drivers/i2c_guard/i2c_device_guard.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"
#include "firmware/tasks/beacon_task.hpp"
#include "firmware/tasks/dosimeter_task.hpp"
#include "firmware/tasks/downlink_task.hpp"
#include "firmware/tasks/log_task.hpp"
#include "firmware/app/flight_log.hpp"
#include "firmware/tasks/health_task.hpp"
#include "firmware/tasks/heartbeat_task.hpp"
#include "firmware/tasks/mode_task.hpp"
#include "firmware/tasks/nav_task.hpp"
#include "firmware/tasks/sband_task.hpp"
#include "firmware/tasks/power_task.hpp"

namespace swarmsat::app {

struct RunOutcome {
  bool selftest_passed = false;
  bool clean_shutdown = false;
  // Process/semihosting exit code a port may use: 0 when all was well.
  int exit_code() const { return !selftest_passed ? 3 : (clean_shutdown ? 0 : 4); }
};

class App final : public CommandPlant {
 public:
  App(const Board& board, const AppConfig& cfg);
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // boot(), then step() until the platform signals shutdown, then shutdown().
  RunOutcome run();

  // Loads and bumps the boot record, runs the self-test, picks the first mode.
  void boot();
  // One scheduler step; false once shutdown was signalled.
  bool step() { return sched_.step(); }
  // Marks the boot record clean and prints the final task statistics.
  void shutdown();

  Mode mode() const override { return mode_; }
  ModeReason mode_reason() const override { return reason_; }
  uint64_t mode_entered_us() const override { return mode_entered_us_; }
  // Refused with invalid_argument when the mode table forbids the
  // transition, and with busy when a ground command would take the satellite
  // out of low power while the filtered battery is below the entry threshold
  // (the precedence in firmware/app/power_policy.hpp).
  Status request_mode(Mode to, ModeReason why) override;

  // Ground commands (CommandPlant): parameters live in the App's own cfg_.
  // beacon_period_s re-grids the beacon task at once (from the beacon of the
  // window the command came in, in the modes whose beacon period is the
  // configured one); window_length_s applies from the next window.
  Status set_parameter(comms::ParamId id, uint32_t value) override;
  void fill_snapshot(comms::TelemetrySnapshot& s) const override;
  // Marks the boot record clean (a reset the ground asked for is not an
  // unexpected one: the next boot resumes the mode), then resets the board.
  void commanded_reset() override;
  // Enters downlink mode and starts the session (refused without a log or a
  // radio, or when the mode table forbids downlink from here).
  Result<uint32_t> start_downlink(const comms::DownlinkRequest& req, uint32_t session,
                                  uint64_t now_us) override;
  // Forwarded to the S-band task's calibrators (not_supported without one).
  Status set_range_calibration(const comms::RangeCalibrationArgs& fit) override;

  const BootRecord& boot_record() const { return record_; }
  const SelfTestResult& selftest() const { return selftest_; }
  const Telemetry& telemetry() const { return tlm_; }
  const core::Scheduler& scheduler() const { return sched_; }
  // The power task and its low-power policy.
  const tasks::PowerTask& power() const { return power_; }
  // The dosimeter task, when the board has the dosimeter's ADC; its sink
  // (the flight log) is set with set_dosimeter_sink().
  const tasks::DosimeterTask* dosimeter() const { return dosimeter_ ? &*dosimeter_ : nullptr; }
  // The flight log, when the board has its flash.
  const FlightLog* flight_log() const { return log_ ? &*log_ : nullptr; }
  void set_dosimeter_sink(tasks::DosimeterSink* sink) {
    if (dosimeter_) dosimeter_->set_sink(sink);
  }
  core::TaskId task_id(TaskIndex t) const { return ids_[t]; }
  // The beacon task, when the board has a UHF radio.
  const tasks::BeaconTask* beacon() const { return beacon_ ? &*beacon_ : nullptr; }
  // The ground-command handler, when the board has a UHF radio.
  const CommandHandler* commands() const { return commands_ ? &*commands_ : nullptr; }
  CommandHandler* commands() { return commands_ ? &*commands_ : nullptr; }
  const AppConfig& config() const { return cfg_; }
  // The bulk downlink, when the board has the radio and the log flash.
  const tasks::DownlinkTask* downlink() const { return downlink_ ? &*downlink_ : nullptr; }
  // Navigation (GPS + orbit EKF), when the board has the GPS UART.
  const tasks::NavTask* nav() const { return nav_ ? &*nav_ : nullptr; }
  const tasks::SbandTask* sband() const { return sband_ ? &*sband_ : nullptr; }
  static constexpr core::TaskId kNoTask = 0xFF;
  uint32_t refused_transitions() const { return refused_transitions_; }

  // Mode entry/exit actions (see kModeHooks in app.cpp).
  void count_entry();
  void count_exit();
  void enter_safe();
  void leave_downlink();

 private:
  void enter_mode(Mode to, ModeReason why);
  void apply_task_rates(Mode m);
  void persist();
  uint32_t period_us(Mode m, TaskIndex t) const;

  Board board_;
  AppConfig cfg_;
  core::Scheduler sched_;
  Console console_;
  BootRecordStore boot_store_;
  BootRecord record_{};
  SelfTestResult selftest_{};
  Telemetry tlm_{};
  Mode mode_ = Mode::deploy;
  ModeReason reason_ = ModeReason::first_boot;
  uint64_t mode_entered_us_ = 0;
  uint32_t refused_transitions_ = 0;
  bool mode_set_ = false;

  tasks::HealthTask health_;
  tasks::ModeTask mode_task_;
  tasks::HeartbeatTask heartbeat_;
  tasks::PowerTask power_;
  std::optional<drivers::I2cDeviceGuard> dosimeter_i2c_;  // the ADC's fault isolation
  std::optional<drivers::Ads122c04> dosimeter_adc_;  // only on boards with the dosimeter
  std::optional<tasks::DosimeterTask> dosimeter_;
  std::optional<FlightLog> log_;  // only on boards with the log flash
  std::optional<tasks::LogTask> log_task_;
  std::optional<drivers::Sx1276> uhf_;        // only on boards with the radio
  std::optional<tasks::BeaconTask> beacon_;
  NoCommandStorage no_command_store_;
  std::optional<CommandHandler> commands_;
  uint8_t downlink_key_[32] = {};
  std::optional<tasks::DownlinkTask> downlink_;  // radio and log flash
  std::optional<tasks::NavTask> nav_;             // only on boards with the GPS UART
  comms::KeyRef ground_key() const;
  // The S-band task's view of the nav task: the own estimate and GPS time,
  // and, in a chaser's chaser phase (GPS off), the filter for its ranges.
  struct SbandNav final : tasks::SbandNavSource {
    App* app = nullptr;
    const nav::OrbitEkf<float>* own_filter() const override { return app->nav_ ? &app->nav_->filter() : nullptr; }
    bool gps_time_s(uint64_t now_us, double& t_s) const override {
      return app->nav_ && app->nav_->gps_time_s(now_us, t_s);
    }
    nav::OrbitEkf<float>* relative_filter() override { return app->nav_ ? app->nav_->chaser_filter() : nullptr; }
    double relative_since_s() const override { return app->nav_ ? app->nav_->last_fix_gps_s() : 0.0; }
    bool latest_fix(nav::SharedState& out) const override {
      if (!app->nav_ || !app->nav_->latest_fix(out.t_s, out.r, out.v)) return false;
      const nav::EkfConfig& c = app->nav_->filter().config();
      out.pos_sigma_m = static_cast<float>(c.sigma_pos_m);
      out.vel_sigma_mps = static_cast<float>(c.sigma_vel_mps);
      return true;
    }
  };
  SbandNav sband_nav_;
  uint8_t crosslink_key_[32] = {};
  std::optional<drivers::Sx1280> sband_radio_;  // only on boards with the S-band radio
  std::optional<tasks::SbandTask> sband_;
  core::TaskId ids_[kTaskCount] = {};
};

}  // namespace swarmsat::app
