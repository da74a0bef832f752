#include "firmware/app/app.hpp"

#include "firmware/app/command_key.hpp"
#include "firmware/core/invariant.hpp"

namespace swarmsat::app {
namespace {

PowerPolicyConfig power_config(const AppConfig& c) {
  return {c.low_power_enter_mv, c.low_power_enter_s, c.low_power_exit_mv, c.low_power_exit_s};
}

}  // namespace

App::App(const Board& board, const AppConfig& cfg)
    : board_(board),
      cfg_(cfg),
      sched_(board_.clock, board_.power),
      console_(board_.console),
      boot_store_(board_.nvm, board_.boot_record_base),
      health_(board_, sched_, tlm_),
      mode_task_(*this, cfg_),
      heartbeat_(console_, cfg_.name, record_.boot_count, *this, tlm_),
      power_(board_, *this, tlm_, power_config(cfg_)) {
  if (board_.dosimeter) {
    dosimeter_i2c_.emplace(board_.dosimeter->bus, board_.dosimeter->address);
    dosimeter_adc_.emplace(*dosimeter_i2c_, board_.dosimeter->address);
    dosimeter_.emplace(*dosimeter_adc_, sched_, console_, cfg_.name);
    dosimeter_->set_guard(&*dosimeter_i2c_);
  }
  if (board_.log_flash) {
    log_.emplace(*board_.log_flash);
    log_task_.emplace(*log_, tlm_, *this);
    if (dosimeter_) dosimeter_->set_sink(&*log_);
  }
  if (board_.uhf) {
    uhf_.emplace(board_.uhf->spi, board_.uhf->reset, board_.uhf->dio0, board_.clock);
    beacon_.emplace(*uhf_, sched_, *this, tlm_, record_.boot_count, cfg_, console_);
    const comms::KeyRef key = ground_key();
    hal::Storage& store = board_.command_store ? *board_.command_store : no_command_store_;
    commands_.emplace(key, store, board_.command_store_base, cfg_.satellite_id, *this);
    beacon_->set_uplink_sink(&*commands_);
    beacon_->set_command_counters(&commands_->authenticator());
    if (dosimeter_) beacon_->set_dosimeter(&*dosimeter_);
    if (log_) {
      comms::derive_downlink_key(key, downlink_key_);
      downlink_.emplace(*uhf_, sched_, *this, log_->store(), &*beacon_, cfg_.satellite_id,
                        comms::KeyRef{downlink_key_, sizeof(downlink_key_)}, console_);
      downlink_->set_uplink_sink(&*commands_);
    }
  }
  if (board_.gps_uart) {
    nav_.emplace(*board_.gps_uart, *this, console_, cfg_.name);
    nav::EkfConfig ec;
    ec.sigma_pos_m = cfg_.gps_sigma_cm / 100.0;
    ec.sigma_vel_mps = cfg_.gps_sigma_cm / 1000.0;  // a tenth of it per second
    nav_->set_filter_config(ec);
    nav_->set_chaser(cfg_.chaser_after_s, board_.gps_enable);
    if (log_) nav_->set_sink(&*log_);
    if (beacon_) beacon_->set_nav(&*nav_);
  }
  if (board_.sband) {
    // The swarm key is the command key for now (one key per swarm); the
    // crosslink key is derived from it, apart from the command and downlink keys.
    const comms::KeyRef key = ground_key();
    if (comms::derive_crosslink_key(key, crosslink_key_) == Status::ok) {
      sband_nav_.app = this;
      sband_radio_.emplace(board_.sband->spi, board_.sband->reset, board_.sband->busy, board_.sband->dio1,
                           board_.clock);
      tasks::SbandConfig sc;
      sc.member_count = cfg_.swarm_size <= tasks::kSbandMaxMembers ? cfg_.swarm_size : tasks::kSbandMaxMembers;
      for (uint8_t i = 0; i < sc.member_count; ++i) sc.members[i] = cfg_.swarm[i];
      sc.own_id = cfg_.satellite_id;
      sc.leader = cfg_.sband_leader;
      sc.calibration.sigma_raw_m = cfg_.range_sigma_cm / 100.0;
      sc.team.tolerance_m = cfg_.share_tolerance_cm / 100.0;
      sc.share_fixes = cfg_.sband_share_fixes;
      sc.bulk_peer = cfg_.sband_bulk_peer;
      sc.bulk_bytes = cfg_.sband_bulk_bytes;
      sc.bulk_period_s = cfg_.sband_bulk_period_s;
      // The sequence's epoch is the boot count: fresh after every reboot.
      sband_.emplace(*sband_radio_, sched_, sband_nav_, console_, cfg_.name,
                     comms::KeyRef{crosslink_key_, sizeof(crosslink_key_)}, record_.boot_count, sc);
      if (beacon_) beacon_->set_swarm(&*sband_);
    }
  }
  core::Task* const tasks[kTaskCount] = {&health_,   &mode_task_, &heartbeat_, beacon_ ? &*beacon_ : nullptr,
                                         &power_, dosimeter_ ? &*dosimeter_ : nullptr,
                                         log_task_ ? &*log_task_ : nullptr, downlink_ ? &*downlink_ : nullptr,
                                         nav_ ? &*nav_ : nullptr, sband_ ? &*sband_ : nullptr};
  for (uint8_t t = 0; t < kTaskCount; ++t) {
    ids_[t] = kNoTask;
    if (!tasks[t]) continue;  // this board lacks the hardware
    Result<core::TaskId> id = sched_.add(*tasks[t], kTaskPriority[t]);
    SWARMSAT_INVARIANT(id.ok());  // kTaskCount <= Scheduler::kMaxTasks
    ids_[t] = id.value();
  }
  if (beacon_) beacon_->bind(ids_[kTaskBeacon]);
  if (dosimeter_) dosimeter_->bind(ids_[kTaskDosimeter]);
  if (downlink_) downlink_->bind(ids_[kTaskDownlink]);
  if (sband_) sband_->bind(ids_[kTaskSband]);
}

uint32_t App::period_us(Mode m, TaskIndex t) const {
  const uint32_t ms = kTaskPeriodMs[static_cast<uint8_t>(m)][t];
  uint64_t us = uint64_t{ms} * 1000;
  if (ms == kConfigured)
    us = t == kTaskHeartbeat   ? uint64_t{cfg_.heartbeat_period_s} * 1000000
         : t == kTaskBeacon    ? uint64_t{cfg_.beacon_period_s} * 1000000
         : t == kTaskPower     ? uint64_t{cfg_.battery_sample_s} * 1000000
         : t == kTaskDosimeter ? uint64_t{cfg_.dosimeter_period_s} * 1000000
         : t == kTaskLog       ? uint64_t{cfg_.log_period_s} * 1000000
                               : uint64_t{cfg_.health_period_ms} * 1000;
  // The scheduler's periods are 32-bit microseconds (71 min); longer ones
  // saturate rather than wrap into a fast rate.
  return us > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<uint32_t>(us);
}

void App::apply_task_rates(Mode m) {
  for (uint8_t t = 0; t < kTaskCount; ++t) {
    if (ids_[t] == kNoTask) continue;
    if (kTaskPeriodMs[static_cast<uint8_t>(m)][t] == kEventDriven) {
      // Enabled, no period: its first run arms its own waits (start()).
      const bool was = sched_.enabled(ids_[t]);
      sched_.set_enabled(ids_[t], true);
      if (!was && t == kTaskSband && sband_) sband_->start();
      continue;
    }
    const uint32_t p = period_us(m, static_cast<TaskIndex>(t));
    if (t == kTaskSband && sband_ && p == 0 && sched_.enabled(ids_[t])) sband_->stop();  // its radio sleeps
    const uint32_t phase =
        t == kTaskBeacon && p != 0 ? static_cast<uint32_t>(uint64_t{cfg_.beacon_offset_s} * 1000000 % p) : 0;
    if (p != sched_.period_us(ids_[t])) sched_.set_periodic(ids_[t], p, phase);
    sched_.set_enabled(ids_[t], p != 0);
  }
}

void App::persist() {
  record_.last_mode = mode_;
  record_.last_reason = reason_;
  if (boot_store_.save(record_) != Status::ok) ++tlm_.boot_record_failures;
}

void App::boot() {
  const hal::ResetCause cause = board_.reset.cause();
  Result<BootRecord> loaded = boot_store_.load();
  const bool first_boot = !loaded.ok();
  const BootRecord previous = loaded.value_or(BootRecord{});

  record_ = previous;
  record_.boot_count = previous.boot_count + 1;
  record_.reset_cause = cause;
  tlm_.reset_cause = static_cast<uint8_t>(cause);
  record_.clean_shutdown = false;  // until a clean shutdown says otherwise

  selftest_ = run_selftest(cfg_.inject_selftest_fault);
  if (board_.gps_enable) {  // off until a mode says otherwise
    (void)board_.gps_enable->configure(hal::PinMode::output, hal::Edge::none);
    board_.gps_enable->write(false);
  }
  if (log_) {
    const Status ls = log_->start(cause);
    LineWriter<120> w;
    w.str("LOG").kv("node", cfg_.name).kv("status", static_cast<uint32_t>(ls));
    w.kv("records", log_->store().last_seq()).kv("mount_reads", log_->store().mount_report().storage_reads);
    console_.line(w);
  }

  Mode first = Mode::nominal;
  ModeReason why = ModeReason::boot;
  if (!selftest_.passed()) {
    first = Mode::safe;
    why = ModeReason::selftest_failed;
  } else if (first_boot) {
    first = Mode::deploy;
    why = ModeReason::first_boot;
  } else if (previous.last_mode == Mode::deploy) {
    first = Mode::deploy;  // the deployer wait restarts; never transmit early
    why = previous.clean_shutdown ? ModeReason::boot : ModeReason::unexpected_reset;
  } else if (!previous.clean_shutdown) {
    first = Mode::safe;
    why = ModeReason::unexpected_reset;
  } else if (previous.last_mode == Mode::safe || previous.last_mode == Mode::low_power) {
    first = previous.last_mode;
    why = previous.last_reason;
  }

  board_.watchdog.start(cfg_.watchdog_timeout_ms);
  LineWriter<160> w;
  w.str("BOOT").kv("node", cfg_.name).kv("boot", record_.boot_count);
  w.kv("reset", hal::to_string(cause)).kv("prev_clean", previous.clean_shutdown ? 1 : 0);
  w.kv("record", first_boot ? "new" : "loaded");
  w.kv("selftest", selftest_.passed() ? "pass" : "FAIL").kv("failed_checks", selftest_.failed);
  console_.line(w);

  enter_mode(first, why);
  // Low power resumed for the battery stays until the battery has recovered.
  power_.policy().assume_low(mode_ == Mode::low_power && reason_ == ModeReason::battery_low);
  if (!power_config(cfg_).valid()) {
    LineWriter<120> p;
    p.str("POWER").kv("node", cfg_.name).kv("event", "config_invalid");
    p.kv("enter_mv", power_.policy().config().enter_mv).kv("exit_mv", power_.policy().config().exit_mv);
    console_.line(p);
  }

  // The used-up command sequences, before the first window can open.
  if (commands_) (void)commands_->load();
  // A satellite must never fly on the public test key: say so at every boot.
  if (!cfg_.command_key.data && command_key_is_test_key()) {
    LineWriter<64> k;
    k.str("KEY test").kv("node", cfg_.name);
    console_.line(k);
  }
}

// Entry and exit actions, the behaviour half of the mode table. Later issues
// hang their work here (radios quiet in safe, GPS off in low power).
struct ModeHooks {
  void (App::*entry)();
  void (App::*exit)();
};

void App::count_entry() { ++tlm_.mode_entries[static_cast<uint8_t>(mode_)]; }
void App::count_exit() { ++tlm_.mode_exits[static_cast<uint8_t>(mode_)]; }
void App::enter_safe() {
  count_entry();
  LineWriter<96> w;
  w.str("SAFE").kv("node", cfg_.name).kv("reason", to_string(reason_));
  console_.line(w);
}

// Whatever takes the satellite out of downlink (a command, the battery, the
// session's own end) stops the session and frees the radio.
void App::leave_downlink() {
  count_exit();
  if (downlink_) downlink_->abort();
}

inline constexpr ModeHooks kModeHooks[kModeCount] = {
    /* deploy    */ {&App::count_entry, &App::count_exit},
    /* nominal   */ {&App::count_entry, &App::count_exit},
    /* low_power */ {&App::count_entry, &App::count_exit},
    /* downlink  */ {&App::count_entry, &App::leave_downlink},
    /* safe      */ {&App::enter_safe, &App::count_exit},
};

void App::enter_mode(Mode to, ModeReason why) {
  const Mode from = mode_;
  const bool initial = !mode_set_;
  if (!initial) (this->*kModeHooks[static_cast<uint8_t>(from)].exit)();
  mode_set_ = true;
  mode_ = to;
  reason_ = why;
  mode_entered_us_ = board_.clock.now_us();
  apply_task_rates(to);
  // The GPS receiver is the largest load after the radios (~25 mA): on while
  // the mission flies (nominal, downlink), off in deploy, low power and safe,
  // and off for good once a chaser's nav task has switched it off.
  const bool chasing = nav_ && nav_->chasing();
  if (board_.gps_enable) board_.gps_enable->write((to == Mode::nominal || to == Mode::downlink) && !chasing);
  persist();
  (this->*kModeHooks[static_cast<uint8_t>(to)].entry)();
  LineWriter<160> w;
  w.str("MODE").kv("from", initial ? "boot" : to_string(from)).kv("to", to_string(to)).kv("reason", to_string(why));
  w.kv("t_s", mode_entered_us_ / 1000000);
  console_.line(w);
}

Status App::request_mode(Mode to, ModeReason why) {
  if (to == mode_) return Status::ok;
  if (!transition_allowed(mode_, to)) {
    ++refused_transitions_;
    return Status::invalid_argument;
  }
  if (why == ModeReason::ground_command && mode_ == Mode::low_power &&
      !power_.policy().allows_ground_exit()) {
    ++tlm_.ground_exits_refused;
    LineWriter<120> w;
    w.str("POWER").kv("node", cfg_.name).kv("event", "ground_exit_refused").kv("to", to_string(to));
    w.ch(' ').str("vbat=").fixed(power_.policy().filtered_mv(), 3);
    console_.line(w);
    return Status::busy;
  }
  enter_mode(to, why);
  return Status::ok;
}

Status App::set_parameter(comms::ParamId id, uint32_t value) {
  switch (id) {
    case comms::ParamId::beacon_period_s: {
      cfg_.beacon_period_s = value;
      const core::TaskId b = ids_[kTaskBeacon];
      if (b == kNoTask) return Status::ok;
      const uint32_t p = period_us(mode_, kTaskBeacon);
      const uint32_t old = sched_.period_us(b);
      if (p == 0 || p == old) return Status::ok;  // this mode's beacon rate is fixed
      // Anchor the new grid on the beacon whose window this command came in,
      // so the next beacon goes one new period after it: never inside the
      // window still open (window max 20 s < period min 30 s).
      const uint64_t next = sched_.next_due(b);
      const uint64_t last = (old != 0 && next != core::Scheduler::kNever && next >= old)
                                ? next - old
                                : board_.clock.now_us();
      sched_.set_periodic(b, p, static_cast<uint32_t>(last % p));
      return Status::ok;
    }
    case comms::ParamId::window_length_s:
      cfg_.command_window_s = value;  // read when the next window opens
      return Status::ok;
  }
  return Status::invalid_argument;
}

void App::fill_snapshot(comms::TelemetrySnapshot& s) const {
  s.mode = static_cast<uint8_t>(mode_);
  s.mode_reason = static_cast<uint8_t>(reason_);
  s.reset_cause = static_cast<uint8_t>(record_.reset_cause);
  s.boot_count = record_.boot_count;
  s.battery_mv = tlm_.battery_mv;
  s.total_overruns = sched_.total_overruns();
  s.cpu_permille = comms::saturate_u16(tlm_.cpu_permille);
  s.beacon_period_s = comms::saturate_u16(cfg_.beacon_period_s);
  s.window_length_s = comms::saturate_u16(cfg_.command_window_s);
  if (beacon_) {
    s.beacons_sent = beacon_->stats().sent;
    s.last_uplink_rssi_dbm = static_cast<int16_t>(beacon_->stats().last_uplink_rssi_dbm);
  }
}

// The key ground commands are signed with: the configured one (tests, the
// simulator) or the build's (app::command_key()). It also stands for the
// swarm key, from which the crosslink key is derived.
comms::KeyRef App::ground_key() const { return cfg_.command_key.data ? cfg_.command_key : command_key(); }

Status App::set_range_calibration(const comms::RangeCalibrationArgs& fit) {
  if (!sband_) return Status::not_supported;
  return sband_->set_range_fit(fit.peer, range_fit_of(fit));
}

Result<uint32_t> App::start_downlink(const comms::DownlinkRequest& req, uint32_t session,
                                     uint64_t now_us) {
  if (!downlink_ || !downlink_->can_start()) return Status::not_supported;
  const Status s = request_mode(Mode::downlink, ModeReason::ground_command);
  if (s != Status::ok) return s;
  const Status started = downlink_->start(req, session, now_us);
  if (started != Status::ok) return started;
  const flight_log::LogStore& store = log_->store();
  return store.has_records() ? store.last_seq() : 0u;
}

void App::commanded_reset() {
  record_.clean_shutdown = true;
  persist();
  LineWriter<80> w;
  w.str("REBOOT").kv("node", cfg_.name).kv("reason", "ground_command");
  console_.line(w);
  board_.reset.reset_now();
}

void App::shutdown() {
  record_.clean_shutdown = true;
  persist();
  for (core::TaskId id = 0; id < sched_.size(); ++id) {
    const core::TaskStats& s = sched_.stats(id);
    LineWriter<160> w;
    w.str("STATS").kv("node", cfg_.name).kv("task", sched_.name(id)).kv("runs", s.runs);
    w.kv("overruns", s.overruns).kv("worst_us", s.worst_us).kv("event_wakes", s.event_wakes);
    w.kv("timeouts", s.timeouts);
    console_.line(w);
  }
  LineWriter<80> w;
  w.str("SHUTDOWN").kv("node", cfg_.name).kv("clean", 1).kv("boot", record_.boot_count);
  console_.line(w);
}

RunOutcome App::run() {
  boot();
  while (step()) {
  }
  shutdown();
  RunOutcome out;
  out.selftest_passed = selftest_.passed();
  out.clean_shutdown = tlm_.boot_record_failures == 0;
  return out;
}

}  // namespace swarmsat::app
