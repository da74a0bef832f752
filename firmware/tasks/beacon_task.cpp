#include "firmware/tasks/beacon_task.hpp"

namespace swarmsat::tasks {
namespace {

// Our own rotating summary (a selector the flown layout leaves free): the
// scheduler's health, so a ground station sees overruns and load.
constexpr uint8_t kSelectorHealth = 0x48;  // 'H'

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
  b.low_battery = modes_.mode() == app::Mode::low_power;
  b.battery_percent = battery_percent(tlm_.battery_mv);
  b.last_gs_rssi_dbm = stats_.last_uplink_rssi_dbm;
  b.crc_errors = stats_.uplink_crc_errors;
  uint8_t raw[comms::kBeaconSummarySize] = {};
  const uint32_t ovr = tlm_.total_overruns > 0xFFFF ? 0xFFFF : tlm_.total_overruns;
  raw[0] = static_cast<uint8_t>(ovr >> 8);
  raw[1] = static_cast<uint8_t>(ovr);
  raw[2] = static_cast<uint8_t>(tlm_.cpu_permille >> 8);
  raw[3] = static_cast<uint8_t>(tlm_.cpu_permille);
  raw[4] = static_cast<uint8_t>(tlm_.worst_run_us >> 24);
  raw[5] = static_cast<uint8_t>(tlm_.worst_run_us >> 16);
  raw[6] = static_cast<uint8_t>(tlm_.worst_run_us >> 8);
  raw[7] = static_cast<uint8_t>(tlm_.worst_run_us);
  raw[8] = static_cast<uint8_t>(modes_.mode());
  b.summary = comms::Summary::unknown(kSelectorHealth, raw);
  return b;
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

void BeaconTask::run(const core::RunContext& ctx) {
  switch (state_) {
    case State::idle:
      if (ctx.reason == core::Wake::periodic && modes_.mode() != app::Mode::deploy)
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

    case State::listening: {
      if (ctx.reason == core::Wake::event) {
        uint8_t buf[255];
        const Result<drivers::Sx1276Packet> p = radio_.read_packet(buf, sizeof(buf));
        if (p.ok()) {
          ++stats_.uplinks;
          stats_.last_uplink_rssi_dbm = static_cast<int32_t>(p.value().rssi_dbm);
          if (sink_) sink_->on_uplink(buf, p.value().length, p.value().rssi_dbm, ctx.now_us);
        } else if (p.status() == Status::crc_error) {
          ++stats_.uplink_crc_errors;
        }
      }
      if (ctx.now_us >= window_end_us_ || ctx.reason != core::Wake::event) {
        end_window();
        return;
      }
      sched_.wait_event(id_, radio_.dio0_event(),
                        static_cast<uint32_t>(window_end_us_ - ctx.now_us));
      return;
    }
  }
}

}  // namespace swarmsat::tasks
