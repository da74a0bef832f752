#include "firmware/tasks/beacon_task.hpp"

namespace swarmsat::tasks {
namespace {

// 2S Li-ion: 7.0 V empty .. 8.4 V full, linear (the power model refines it).
double battery_percent(uint32_t mv) {
  if (mv <= 7000) return 0;
  if (mv >= 8400) return 100;
  return (mv - 7000) * 100.0 / 1400.0;
}

comms::MissionPhase phase_of(app::Mode m) {
  switch (m) {
    case app::Mode::deploy: return comms::MissionPhase::init;
    case app::Mode::nominal:
    case app::Mode::downlink: return comms::MissionPhase::cruise;
    case app::Mode::low_power:
    case app::Mode::safe: return comms::MissionPhase::late;
  }
  return comms::MissionPhase::init;
}

}  // namespace

comms::Beacon BeaconTask::build(uint64_t now_us) const {
  comms::Beacon b;
  b.satellite_id = cfg_.satellite_id;
  b.packet_id = packet_id_;
  b.boot_count = boot_count_;
  b.time_ms = now_us / 1000;
  b.timeouts = stats_.tx_failures;
  b.gs_messages_received = stats_.uplinks;
  b.err_beacon = stats_.tx_failures + stats_.radio_failures;
  b.phase = phase_of(modes_.mode());
  // The power task's state (firmware/app/power_policy.hpp): the policy's
  // battery latch, not the mode (a ground-commanded low power on a good
  // battery is not a low battery); the charger current only while charging.
  b.low_battery = tlm_.battery_low;
  b.solar_charging = tlm_.solar_charging;
  b.solar_current_ma = tlm_.solar_charging ? tlm_.solar_ma : 0;
  b.battery_percent =
      battery_percent(tlm_.battery_filtered_mv ? tlm_.battery_filtered_mv : tlm_.battery_mv);
  b.last_gs_rssi_dbm = stats_.last_uplink_rssi_dbm;
  b.crc_errors = stats_.uplink_crc_errors;
  // Ground-command rejections, all reasons (DESIGN.md §7: beaconed); by
  // reason in the 'C' summary.
  b.state_errors = auth_ ? auth_->rejections().total : 0;
  // Dosimeter readings that failed (the flown "radiation" task nibble).
  b.err_radiation = dosimeter_ ? dosimeter_->stats().failed_readings : 0;
  // Rotating summaries by packet id over those available (summary_slot).
  const bool radiation = dosimeter_ && dosimeter_->has_valid_reading();
  comms::NavSummary nav;
  const bool navigating = nav_ != nullptr && nav_->nav_summary(now_us, nav);
  uint8_t peers[kMaxBeaconTeammates];
  const size_t n_peers = swarm_ != nullptr ? swarm_->teammates(peers, kMaxBeaconTeammates) : 0;
  const SummarySlot pick = summary_slot(packet_id_, radiation, navigating, peers, n_peers);
  const char slot = pick.kind;
  comms::RangeSummary range;
  comms::CrosslinkSummary xl;
  if (slot == 'r' && swarm_->range_summary(pick.peer, range)) {
    b.summary = comms::Summary::ranging_with(pick.peer, range);
  } else if (slot == 'x' && swarm_->crosslink_summary(pick.peer, xl)) {
    b.summary = comms::Summary::crosslink_with(pick.peer, xl);
  } else if (slot == 'r') {
    b.summary = comms::Summary::ranging_with(pick.peer, comms::RangeSummary{});  // nothing yet: zeros
  } else if (slot == 'x') {
    b.summary = comms::Summary::crosslink_with(pick.peer, comms::CrosslinkSummary{});
  } else if (slot == 'N') {
    b.summary = comms::Summary::of(nav);
  } else if (slot == 'H') {
    comms::HealthSummary h;
    h.overruns = tlm_.total_overruns;
    h.cpu_permille = tlm_.cpu_permille;
    h.worst_run_us = tlm_.worst_run_us;
    h.reset_cause = tlm_.reset_cause;
    h.mode = static_cast<uint8_t>(modes_.mode());
    b.summary = comms::Summary::of(h);
  } else if (slot == 'C') {
    comms::CommandSummary c;
    if (auth_) {
      const comms::RejectionCounters& r = auth_->rejections();
      c.malformed = r.of(comms::Reject::malformed);
      c.wrong_satellite = r.of(comms::Reject::wrong_satellite);
      c.bad_tag = r.of(comms::Reject::bad_tag);
      c.replay = r.of(comms::Reject::replay);
      c.unknown_command = r.of(comms::Reject::unknown_command);
      c.bad_length = r.of(comms::Reject::bad_length);
      c.out_of_bounds = r.of(comms::Reject::out_of_bounds);
      c.storage_error = r.of(comms::Reject::storage_error);
      c.accepted = auth_->accepted();
    }
    b.summary = comms::Summary::of(c);
  } else {
    b.summary = comms::Summary::of(radiation_summary_of(*dosimeter_->latest()));
  }
  return b;
}

SummarySlot summary_slot(uint32_t packet_id, bool radiation, bool navigating, const uint8_t* peers, size_t n_peers) {
  SummarySlot order[4 + 2 * kMaxBeaconTeammates];
  uint32_t n = 0;
  order[n++] = {'H', 0};
  order[n++] = {'C', 0};
  if (radiation) order[n++] = {'R', 0};
  if (navigating) order[n++] = {'N', 0};
  for (size_t i = 0; i < n_peers && n + 2 <= sizeof(order) / sizeof(order[0]); ++i) {
    if (comms::summary_kind_for(peers[i]) != comms::SummaryKind::range) continue;  // no flown selector
    order[n++] = {'r', peers[i]};
    order[n++] = {'x', peers[i]};
  }
  return order[packet_id % n];
}

void BeaconTask::report(const char* what, uint64_t now_us, uint32_t value) {
  LineWriter<120> w;
  w.str("BEACON").kv("event", what).kv("n", stats_.sent).kv("value", value);
  w.kv("t_ms", now_us / 1000);
  console_.line(w);
}

void BeaconTask::start_beacon(uint64_t now_us) {
  if (!radio_ready_) {
    const Status s = radio_.init(drivers::sx1276_beacon_config());
    if (s != Status::ok) {
      ++stats_.radio_failures;
      return;  // tried again next period; counted in the beacon's error nibble
    }
    radio_ready_ = true;
  } else if (!(radio_.config() == drivers::sx1276_beacon_config()) &&
             radio_.configure(drivers::sx1276_beacon_config()) != Status::ok) {
    ++stats_.radio_failures;  // the downlink's setting could not be undone
    radio_ready_ = false;
    return;
  }
  uint8_t packet[comms::kBeaconSize];
  if (comms::encode_beacon(build(now_us), packet) != Status::ok) {
    ++stats_.tx_failures;
    return;
  }
  const Result<uint32_t> toa = radio_.start_tx(packet, sizeof(packet));
  if (!toa.ok()) {
    ++stats_.tx_failures;
    return;
  }
  ++packet_id_;
  state_ = State::transmitting;
  sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_timeout_us());
}

void BeaconTask::end_window() {
  (void)radio_.standby();
  sched_.cancel_wait(id_);
  state_ = State::idle;
}

// Listens until the window's end (fixed when the window opened; a reply
// never moves it). restart_rx after the radio left RX for a reply.
void BeaconTask::listen_until_window_end(uint64_t now_us, bool restart_rx) {
  if (now_us >= window_end_us_ || (restart_rx && radio_.start_rx_continuous() != Status::ok)) {
    end_window();
    return;
  }
  state_ = State::listening;
  sched_.wait_event(id_, radio_.dio0_event(), static_cast<uint32_t>(window_end_us_ - now_us));
}

bool BeaconTask::on_packet(uint64_t now_us) {
  uint8_t buf[255];
  const Result<drivers::Sx1276Packet> p = radio_.read_packet(buf, sizeof(buf));
  if (!p.ok()) {
    if (p.status() == Status::crc_error) ++stats_.uplink_crc_errors;
    return false;
  }
  const size_t len = p.value().length;
  if (comms::is_broadcast_beacon(buf, len)) {
    ++stats_.teammate_beacons;  // counted apart, never authenticated
    return false;
  }
  ++stats_.uplinks;
  stats_.last_uplink_rssi_dbm = static_cast<int32_t>(p.value().rssi_dbm);
  if (sink_ == nullptr) return false;
  const size_t n = sink_->on_uplink(buf, len, p.value().rssi_dbm, now_us, reply_, sizeof(reply_));
  if (n == 0) return false;
  start_reply(n, now_us);
  return true;
}

void BeaconTask::start_reply(size_t len, uint64_t now_us) {
  // start_tx() leaves RX itself (standby first).
  if (!radio_.start_tx(reply_, len).ok()) {
    ++stats_.reply_failures;
    sink_->on_reply_done(false, now_us);
    listen_until_window_end(now_us, true);
    return;
  }
  state_ = State::replying;
  sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_timeout_us());
}

void BeaconTask::finish_reply(const core::RunContext& ctx) {
  const Status s = radio_.finish_tx();
  if (s == Status::busy) {
    // Woken before TxDone: wait again, bounded by the driver's TX deadline.
    if (ctx.reason != core::Wake::periodic)
      sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_wait_left_us(ctx.now_us));
    return;
  }
  if (s == Status::ok) {
    ++stats_.replies_sent;
  } else {
    ++stats_.reply_failures;
    report("reply_failed", ctx.now_us, static_cast<uint32_t>(s));
  }
  sink_->on_reply_done(s == Status::ok, ctx.now_us);
  if (modes_.mode() == app::Mode::downlink) {
    end_window();  // the command started a downlink session: its radio now
    return;
  }
  listen_until_window_end(ctx.now_us, true);
}

void BeaconTask::run(const core::RunContext& ctx) {
  switch (state_) {
    case State::idle:
      if (ctx.reason == core::Wake::periodic && modes_.mode() != app::Mode::deploy &&
          modes_.mode() != app::Mode::downlink)
        start_beacon(ctx.now_us);
      return;

    case State::transmitting: {
      const Status s = radio_.finish_tx();
      if (s == Status::busy) return;  // woken early; the wait stays armed
      if (s != Status::ok) {
        ++stats_.tx_failures;
        report("tx_failed", ctx.now_us, static_cast<uint32_t>(s));
        end_window();
        return;
      }
      ++stats_.sent;
      if (cfg_.command_window_s == 0 || radio_.start_rx_continuous() != Status::ok) {
        end_window();
        return;
      }
      ++stats_.windows;
      window_end_us_ = ctx.now_us + uint64_t{cfg_.command_window_s} * 1000000;
      state_ = State::listening;
      sched_.wait_event(id_, radio_.dio0_event(), cfg_.command_window_s * 1000000);
      return;
    }

    case State::listening:
      // A beacon slot that falls inside an open window (a period shortened
      // by a mode change) is skipped; the window's wait stays armed.
      if (ctx.reason == core::Wake::periodic) return;
      if (ctx.reason == core::Wake::timeout) {
        end_window();
        return;
      }
      // RX continuous stays in RX after a packet: only the wait is re-armed.
      if (!on_packet(ctx.now_us)) listen_until_window_end(ctx.now_us, false);
      return;

    case State::replying:
      finish_reply(ctx);
      return;
  }
}

}  // namespace swarmsat::tasks
