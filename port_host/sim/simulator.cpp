#include "port_host/sim/simulator.hpp"

#include "hal/wire/board_map.hpp"

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {
namespace {

struct RxCounters {
  uint32_t &rx, &crc_errors, &missed;
};

// A packet the channel reported, into a node's radio on `band` (deliver()):
// not when the receiver's sync word differs (the chip would not report it);
// counted and logged.
template <class Deliver>
void put_packet(EventLog& log, size_t index, const std::string& name, const SatDelivery& d, const char* band,
                uint16_t rx_sync_word, Deliver deliver, RxCounters c) {
  const std::string what = "from=" + d.from + " bytes=" + std::to_string(d.payload.size());
  const std::string rx = std::string("rx ") + band + " ";
  if (rx_sync_word != d.sync_word) {
    log.add(d.at_us, index, name, "radio", rx + "ignored sync_word " + what);
    return;
  }
  if (!deliver()) {
    ++c.missed;
    return;
  }
  ++c.rx;
  if (!d.crc_ok) ++c.crc_errors;
  char buf[96];
  std::snprintf(buf, sizeof buf, " rssi_dbm=%.1f snr_db=%.1f crc=%s", d.rssi_dbm, d.snr_db, d.crc_ok ? "ok" : "error");
  log.add(d.at_us, index, name, "radio", rx + what + buf);
}

}  // namespace

bool SimSummary::ok() const {
  for (const NodeSummary& n : nodes)
    if (n.exit_code != 0 || n.watchdog_resets || n.runaways || !n.clean_shutdown) return false;
  return !nodes.empty();
}

uint64_t SimSummary::total_overruns() const {
  uint64_t t = 0;
  for (const NodeSummary& n : nodes)
    for (const auto& [name, ts] : n.tasks) t += ts.overruns;
  return t;
}

Simulator::Simulator(Scenario scenario, SimOptions options)
    : scenario_(std::move(scenario)), opt_(std::move(options)) {
  if (opt_.launch.empty()) opt_.launch = scenario_.launch;
  end_us_ = static_cast<uint64_t>(scenario_.duration_s * 1e6 + 0.5);
  // The radio world also holds the truth orbits, which the power model needs.
  bool world = !scenario_.ground_stations.empty();
  for (const NodeSpec& spec : scenario_.nodes)
    world = world || spec.orbit.present || spec.has_power ||
            std::find(spec.devices.begin(), spec.devices.end(), "sx1276") != spec.devices.end() ||
            std::find(spec.devices.begin(), spec.devices.end(), "sx1280") != spec.devices.end();
  if (world)
    rf_ = std::make_unique<RfWorld>(scenario_, end_us_, opt_.out_dir,
                                    [this](uint64_t t, size_t index, const std::string& who, const std::string& kind,
                                           const std::string& text) { log_.add(t, index, who, kind, text); });
  for (size_t i = 0; i < scenario_.nodes.size(); ++i) {
    auto n = std::make_unique<Node>(nullptr);
    Node* raw = n.get();
    n->console = ConsoleUart([this, raw](const std::string& l) { on_console_line(*raw, l); });
    n->index = i;
    n->spec = scenario_.nodes[i];
    n->seed = static_cast<uint32_t>((scenario_.seed * 1000003u + i * 7919u) & 0xFFFFFFFFu);
    n->nvm = std::make_unique<StorageDevice>(
        NorGeometry{hal::wire::board::kNvmSize, 512, 8192}, StorageTiming{}, n->seed);
    // Battery through the PyCubed divider (316k over 110k) at ADC channel 0.
    n->adc_mv[0] = static_cast<uint32_t>(n->spec.battery_v * 1000.0 * 110.0 / 426.0 + 0.5);
    if (n->spec.has_power) {
      n->power = std::make_unique<power::PowerModel>(n->spec.power, n->seed);
      n->sum.has_power = true;
      n->sum.battery_v_min = 1e9;
    }
    // EN_GPS powers the receiver: its load on the power model (tracking
    // current; acquisition is not modelled apart) and the receiver model.
    n->gpio.on_write(hal::wire::board::kGpsEnablePin, [this, raw](bool level) {
      if (raw->power) {
        advance_power(*raw, raw->local_us);
        raw->power->loads().set_gps(level ? power::GpsState::tracking : power::GpsState::off);
      }
      if (raw->gps) raw->gps->set_power(raw->local_us, level);
      if (raw->power || raw->gps) log(*raw, "power", std::string("gps ") + (level ? "on" : "off"));
    });
    n->sum.name = n->spec.name;
    n->sum.kind = n->spec.kind;
    for (const std::string& dev : n->spec.devices)
      if (dev == "sx1276") attach_uhf_radio(*n);
      else if (dev == "sx1280") attach_sband_radio(*n);
      else if (dev == "dosimeter") attach_dosimeter(*n);
      else if (dev == "spi_nor") attach_log_flash(*n);
      else if (dev == "gps") attach_gps(*n);
    nodes_.push_back(std::move(n));
  }
}

Simulator::~Simulator() {
  for (auto& n : nodes_) stop(*n);
}

void Simulator::attach_dosimeter(Node& n) {
  namespace hb = hal::wire::board;
  auto model = std::make_unique<DosimeterModel>(n.seed);
  const size_t index = n.index;
  // The dose rate where the satellite is (the South Atlantic Anomaly, the
  // polar horns: docs/dosimeter.md); on the bench, sea level.
  model->set_environment(
      [this, index](uint64_t t_us) {
        if (!rf_ || !rf_->has_orbit(index)) return dose_rate_gy_per_s(0, 0, 0);
        const double jd = rf_->epoch_jd() + static_cast<double>(t_us) / 86400e6;
        const orbit::Geodetic g =
            orbit::ecef_to_geodetic(orbit::eci_to_ecef(rf_->position_of(index, t_us), orbit::gmst_rad(jd)));
        return dose_rate_gy_per_s(g.lat_rad * orbit::kRadToDeg, g.lon_rad * orbit::kRadToDeg, g.alt_m / 1e3);
      },
      {});
  n.devices.attach_i2c(hb::kDosimeterI2cBus, hb::kDosimeterI2cAddress, std::move(model));
}

void Simulator::attach_log_flash(Node& n) {
  namespace hb = hal::wire::board;
  SpiNorModelConfig cfg;
  cfg.size = 1u << 20;  // the PyCubed's 1 MiB W25Q80-class part (16 MiB per node adds up in a swarm)
  cfg.seed = n.seed;
  auto model = std::make_unique<SpiNorModel>(cfg);
  n.log_flash = model.get();
  n.devices.attach_spi(hb::kLogFlashSpiBus, hb::kLogFlashCs, std::move(model));
}

// The S1216 on the node's GPS UART (docs/gps-model.md): powered by EN_GPS,
// fixes from the node's truth orbit (a bench node sits at the origin of its
// bench: no fix is meaningful there, so the receiver needs an orbit).
void Simulator::attach_gps(Node& n) {
  namespace hb = hal::wire::board;
  GpsReceiverConfig cfg;
  cfg.pos_sigma_m = n.spec.gps.pos_sigma_m;
  cfg.vel_sigma_mps = n.spec.gps.vel_sigma_mps;
  cfg.ttff_s = n.spec.gps.ttff_s;
  cfg.cocom_limits = n.spec.gps.cocom_limits;
  cfg.latency_s = n.spec.gps.latency_s;
  cfg.outages = n.spec.gps.outages;
  cfg.seed = n.seed ^ 0x6E55u;
  Node* raw = &n;
  const size_t index = n.index;
  n.gps = std::make_unique<GpsReceiverModel>(
      cfg,
      [this, index](uint64_t t_us) {
        GpsTruth t;
        t.jd_utc = rf_ ? rf_->epoch_jd() + static_cast<double>(t_us) / 86400e6 : 2461406.5;
        if (!rf_ || !rf_->has_orbit(index)) return t;
        const orbit::StateVector s = rf_->ecef_state_of(index, t_us);
        t.r_ecef = s.r;
        t.v_ecef = s.v;
        return t;
      },
      [this, raw](uint64_t, const std::vector<uint8_t>& bytes) {
        std::vector<uint8_t>& q = raw->uart_rx[hb::kGpsUart];
        q.insert(q.end(), bytes.begin(), bytes.end());
        const auto ev = raw->uart_event.find(hb::kGpsUart);
        if (ev != raw->uart_event.end()) raw->pending |= ev->second;
        ++raw->gps_fixes_delivered;
      });
  n.gps->set_fix_listener([raw](const GpsReceiverModel::FixError& e) {
    raw->sum.gps_pos_err_m.add(e.pos_err_m);
    raw->sum.gps_vel_err_mps.add(e.vel_err_mps);
    const auto ms = static_cast<int64_t>(std::llround(e.gps_s * 1000.0));
    raw->gps_fix_err_m[ms] = e.pos_err_m;
    // NAV lines name a fix of the last seconds: ten minutes is plenty.
    raw->gps_fix_err_m.erase(raw->gps_fix_err_m.begin(), raw->gps_fix_err_m.lower_bound(ms - 600000));
  });
  n.devices.add_timed(*n.gps);  // EN_GPS drives it (the constructor's pin handler)
}

// The log flash of every node as it is at the end: what the satellite holds,
// for checking a downlink against (tests/sim/check_downlink_run.cpp).
void Simulator::write_flash_images() {
  for (auto& np : nodes_) {
    if (np->log_flash == nullptr) continue;
    const std::string dir = opt_.out_dir + "/flash";
    std::filesystem::create_directories(dir);
    const std::vector<uint8_t> cells = np->log_flash->image().cells;
    std::ofstream out(dir + "/" + np->spec.name + ".bin", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(cells.data()), static_cast<std::streamsize>(cells.size()));
    if (!out) throw std::runtime_error("cannot write " + dir + "/" + np->spec.name + ".bin");
  }
}

void Simulator::attach_uhf_radio(Node& n) {
  namespace hb = hal::wire::board;
  auto model = std::make_unique<Sx1276Model>();
  n.uhf = model.get();
  Node* raw = &n;
  // DIO0 is an input of the node: its edges raise the node's event bits.
  model->set_dio0_listener([raw](uint64_t, bool level) {
    raw->pending |= raw->gpio.drive_input(hb::kUhfDio0Pin, level);
  });
  model->set_tx_listener([this, raw](const Sx1276Model::TxFrame& f) {
    ++raw->sum.radio_tx;
    log(*raw, "radio", "tx uhf freq_hz=" + std::to_string(f.frequency_hz) +
                           " bytes=" + std::to_string(f.payload.size()) +
                           " toa_us=" + std::to_string(f.end_us - f.start_us));
    rf_->on_tx(raw->index, f);
  });
  model->set_rx_listener([this, raw](uint64_t at_us, const Sx1276Model::RxState& st) {
    rf_->on_rx_state(raw->index, at_us, st);
  });
  model->set_mode_listener([this, raw](uint64_t at_us) { set_radio_load(*raw, at_us); });
  n.gpio.on_write(hb::kUhfResetPin, [raw](bool level) { raw->uhf->set_reset_line(raw->local_us, level); });
  n.devices.add_timed(*model);
  n.devices.attach_spi(hb::kRadioSpiBus, hb::kUhfCs, std::move(model));
}

// The SX1280 in the second radio slot (docs/sx1280.md, "Integration"): SPI
// bus 0 CS 1, NRESET an output of the node, BUSY and DIO1 inputs; its
// packets and ranging exchanges go through the RF world's S-band channel.
void Simulator::attach_sband_radio(Node& n) {
  namespace hb = hal::wire::board;
  auto model = std::make_unique<Sx1280Model>(sband_model_params(n.spec.sband, n.seed));
  n.sband = model.get();
  n.sum.has_sband = true;
  Node* raw = &n;
  model->set_busy_listener([raw](uint64_t, bool level) {
    raw->pending |= raw->gpio.drive_input(hb::kSbandBusyPin, level);
  });
  model->set_dio1_listener([raw](uint64_t, bool level) {
    raw->pending |= raw->gpio.drive_input(hb::kSbandDio1Pin, level);
  });
  model->set_tx_listener([this, raw](const Sx1280Model::TxFrame& f) {
    ++raw->sum.sband_tx;
    log_.add(f.start_us, raw->index, raw->spec.name, "radio",
             "tx sband freq_hz=" + std::to_string(f.frequency_hz) + " bytes=" + std::to_string(f.payload.size()) +
                 " toa_us=" + std::to_string(f.end_us - f.start_us));
    rf_->on_sband_tx(raw->index, f);
  });
  model->set_ranging_request_listener([this, raw](const Sx1280Model::RangingRequest& r) {
    ++raw->sum.ranging_requests;
    log_.add(r.start_us, raw->index, raw->spec.name, "radio",
             "tx sband ranging_request sf=" + std::to_string(r.air.spreading_factor) +
                 " bw_hz=" + std::to_string(static_cast<uint32_t>(r.air.bandwidth_hz)));
    rf_->on_ranging_request(raw->index, r);
  });
  model->set_rx_listener([this, raw](uint64_t at_us, const Sx1280Model::RxState& st) {
    rf_->on_sband_rx_state(raw->index, at_us, st);
  });
  model->set_mode_listener([this, raw](uint64_t at_us) { set_sband_load(*raw, at_us); });
  n.gpio.mark_model_driven(hb::kSbandBusyPin);
  n.gpio.mark_model_driven(hb::kSbandDio1Pin);
  n.gpio.on_write(hb::kSbandResetPin, [raw](bool level) { raw->sband->set_reset_line(raw->local_us, level); });
  rf_->attach_sband(n.index, model.get());
  n.devices.add_timed(*model);
  n.devices.attach_spi(hb::kRadioSpiBus, hb::kSbandCs, std::move(model));
}

uint64_t Simulator::horizon(const Node& n) const {
  // Nothing outside a node can reach it yet (no shared devices such as a
  // radio channel exist), so a node may run ahead of the common clock up to
  // a quantum (which keeps the log buffer small and progress visible), but
  // never past a fault for it or its own devices' next event (a transmission
  // ending): those it must meet in lockstep.
  if (n.shutting_down) return n.local_us;
  uint64_t h = std::min(end_us_, now_us_ + opt_.quantum_us);
  for (size_t i = next_fault_; i < scenario_.faults.size(); ++i)
    if (scenario_.faults[i].node == n.spec.name) {
      h = std::min(h, fault_us(scenario_.faults[i]));
      break;
    }
  h = std::min(h, n.devices.next_event_us());
  // A listening radio: nothing may arrive before a known reception ends, and
  // a transmission nobody has started yet (no earlier than when the other
  // radios can next act) needs at least the shortest time on air to arrive,
  // and must have begun after this radio started listening to be heard
  // (docs/rf-channel.md, "lookahead in the simulator").
  if (rf_ && n.uhf) {
    const uint64_t since = rf_->listening_since(n.index);
    if (since != RfWorld::kNever) {
      uint64_t others = rf_->stations_earliest_us();
      for (const auto& k : nodes_)
        if (k.get() != &n && k->uhf) others = std::min(others, radio_base_us(*k));
      uint64_t bound = rf_->next_reception_us();
      if (others != kNever) bound = std::min(bound, std::max(since, others) + rf::RfChannel::min_lookahead_us());
      h = std::min(h, bound);
    }
  }
  // The same on S-band, and a ranging exchange the node is in must meet it
  // in lockstep: the slave's response and the master's result are put into
  // the models at their arrival times.
  if (rf_ && n.sband) {
    if (rf_->ranging_involves(n.index)) h = std::min(h, rf_->next_sband_event_us());
    const uint64_t since = rf_->sband_listening_since(n.index);
    if (since != RfWorld::kNever) {
      uint64_t others = kNever;
      for (const auto& k : nodes_)
        if (k.get() != &n && k->sband) others = std::min(others, radio_base_us(*k));
      uint64_t bound = rf_->next_sband_event_us();
      if (others != kNever)
        bound = std::min(bound, std::max(since, others) + rf::RfChannel::min_lookahead_us(rf::ChannelRadio::sx1280));
      h = std::min(h, bound);
    }
  }
  return std::max(h, n.local_us);
}

void Simulator::advance_power(Node& n, uint64_t t_us) {
  if (!n.power) return;
  const double t_s = static_cast<double>(t_us) / 1e6;
  if (rf_->has_orbit(n.index))
    n.power->advance(t_s, [this, &n](double ts) { return rf_->position_of(n.index, static_cast<uint64_t>(ts * 1e6)); },
                     rf_->epoch_jd());
  else
    n.power->advance_unlit(t_s);
  const double v = n.power->battery_v();
  n.sum.battery_v_min = std::min(n.sum.battery_v_min, v);
  while (n.next_power_sample_us <= t_us) {
    n.power_samples.push_back({static_cast<double>(n.next_power_sample_us) / 1e6, v, n.power->soc(),
                               n.power->solar_current_ma(), n.mode_index});
    n.next_power_sample_us += 60000000;
  }
  // The pack collapsed: the board loses power until the battery recovers.
  if (n.power->brown_out() && !n.browned_out && n.state != Node::State::off &&
      n.state != Node::State::finished && !n.shutting_down)
    n.browned_out = true;
}

void Simulator::set_radio_load(Node& n, uint64_t t_us) {
  if (!n.power || !n.uhf) return;
  advance_power(n, t_us);
  using power::RadioState;
  RadioState st = RadioState::standby;
  switch (n.uhf->mode()) {
    case Sx1276Model::Mode::sleep: st = RadioState::sleep; break;
    case Sx1276Model::Mode::tx: st = RadioState::tx; break;
    case Sx1276Model::Mode::rx_continuous:
    case Sx1276Model::Mode::rx_single:
    case Sx1276Model::Mode::cad: st = RadioState::rx; break;
    default: st = RadioState::standby; break;
  }
  if (n.uhf->in_reset()) st = RadioState::sleep;  // held in reset: no oscillator, ~sleep current
  n.power->loads().set_sx1276(st, n.uhf->tx_power_dbm());
}

void Simulator::set_sband_load(Node& n, uint64_t t_us) {
  if (!n.power || !n.sband) return;
  advance_power(n, t_us);
  using power::RadioState;
  using Mode = Sx1280Model::Mode;
  const Mode m = n.sband->mode();
  // Held in reset: no oscillator, ~sleep current.
  const RadioState st = n.sband->in_reset() || m == Mode::sleep ? RadioState::sleep
                        : m == Mode::tx                         ? RadioState::tx
                        : m == Mode::rx                         ? RadioState::rx
                                                                : RadioState::standby;
  n.power->loads().set_sx1280(st, n.sband->tx_power_dbm());
}

uint64_t Simulator::radio_base_us(const Node& k) const {
  // The earliest time node k could start a transmission on its own.
  uint64_t t = kNever;
  switch (k.state) {
    case Node::State::running:
    case Node::State::blocked: return k.local_us;
    case Node::State::finished: return kNever;
    case Node::State::off: t = k.power_on_at; break;
    case Node::State::waiting:
      t = (k.pending & k.wait_mask) ? k.local_us : k.wait_until;
      t = std::min(t, k.devices.next_event_us());
      if (k.wdt_started) t = std::min(t, k.wdt_last_kick + k.wdt_timeout_us);
      t = std::min(t, rf_->next_reception_us());  // a packet may wake it
      if (k.sband) t = std::min(t, rf_->next_sband_event_us());
      break;
  }
  for (size_t i = next_fault_; i < scenario_.faults.size(); ++i)
    if (scenario_.faults[i].node == k.spec.name) {
      t = std::min(t, fault_us(scenario_.faults[i]));
      break;
    }
  return t;
}

void Simulator::deliver_rf() {
  for (SatDelivery& d : rf_->advance_to(now_us_)) {
    Node& n = *nodes_[d.node];
    if (d.sband) {
      deliver_sband(n, d);
      continue;
    }
    if (!n.uhf || n.state == Node::State::off || n.state == Node::State::finished) continue;
    put_packet(log_, n.index, n.spec.name, d, "uhf", n.uhf->reg(0x39),  // RegSyncWord
               [&] { return n.uhf->deliver(d.at_us, d.payload, d.rssi_dbm, d.snr_db, d.crc_ok); },
               {n.sum.radio_rx, n.sum.radio_rx_crc_errors, n.sum.radio_missed});
  }
}

void Simulator::deliver_sband(Node& n, const SatDelivery& d) {
  if (!n.sband || n.state == Node::State::off || n.state == Node::State::finished) return;
  const uint16_t sync = static_cast<uint16_t>((n.sband->reg(0x0944) << 8) | n.sband->reg(0x0945));
  put_packet(log_, n.index, n.spec.name, d, "sband", sync,
             [&] { return n.sband->deliver(d.at_us, d.payload, d.rssi_dbm, d.snr_db, d.crc_ok); },
             {n.sum.sband_rx, n.sum.sband_rx_crc_errors, n.sum.sband_missed});
}

void Simulator::log(const Node& n, const std::string& kind, const std::string& text) {
  log_.add(n.local_us, n.index, n.spec.name, kind, text);
}

// --- the clock ----------------------------------------------------------------

uint64_t Simulator::fault_us(const Fault& f) { return static_cast<uint64_t>(f.at_s * 1e6 + 0.5); }

void Simulator::apply_faults() {
  while (next_fault_ < scenario_.faults.size() &&
         fault_us(scenario_.faults[next_fault_]) <= now_us_) {
    const Fault& f = scenario_.faults[next_fault_++];
    for (auto& np : nodes_) {
      Node& n = *np;
      if (n.spec.name != f.node || n.state == Node::State::off) continue;
      n.local_us = std::max(n.local_us, now_us_);
      if (f.kind == "reset") {
        restart(n, hal::ResetCause::external, "reset_line");
      } else if (f.kind == "i2c_sda_low" || f.kind == "i2c_sda_release") {
        I2cBusModel* bus = n.devices.i2c_bus(static_cast<uint8_t>(f.bus));
        if (bus == nullptr) {
          log(n, "fault", "i2c bus=" + std::to_string(f.bus) + " has no device: " + f.kind + " ignored");
        } else if (f.kind == "i2c_sda_low") {
          bus->hold_sda_low(f.sda == "releasable" ? SdaFault::releasable : SdaFault::latched, f.pulses);
          log(n, "fault", "i2c sda_low bus=" + std::to_string(f.bus) + " kind=" + f.sda);
        } else {
          bus->clear_sda_fault();
          log(n, "fault", "i2c sda_released bus=" + std::to_string(f.bus));
        }
      } else {
        log(n, "power", "off off_s=" + std::to_string(static_cast<uint64_t>(f.off_s)));
        power_off(n, now_us_ + static_cast<uint64_t>(f.off_s * 1e6 + 0.5));
      }
    }
  }
}

// The board loses power (a cut, a brown-out) until back_on_at: the node's
// process ends wherever it is, its radio goes dark, its log flash is torn
// mid-operation, its loads go to zero.
void Simulator::power_off(Node& n, uint64_t back_on_at) {
  if (n.uhf) n.uhf->set_reset_line(n.local_us, false);
  if (n.sband) n.sband->set_reset_line(n.local_us, false);
  // A latched-up device is power-cycled with the board.
  n.devices.for_each_i2c_bus([](I2cBusModel& bus) { bus.clear_sda_fault(); });
  if (n.log_flash) n.log_flash->cut_power_at(n.local_us, SpiNorCutMode::scatter);
  if (n.power) {
    advance_power(n, n.local_us);
    n.power->loads().power_off();
  }
  n.state = Node::State::finished;
  n.console.flush();
  stop(n);
  n.state = Node::State::off;
  n.power_on_at = back_on_at;
}

uint64_t Simulator::next_time() const {
  uint64_t t = rf_ ? rf_->next_event_us() : kNever;
  if (next_fault_ < scenario_.faults.size()) t = std::min(t, fault_us(scenario_.faults[next_fault_]));
  for (const auto& np : nodes_) {
    const Node& n = *np;
    if (n.state == Node::State::waiting)
      t = std::min(t, (n.pending & n.wait_mask) ? now_us_ : n.wait_until);
    if (n.state == Node::State::blocked) t = std::min(t, n.blocked.next_check);
    if (n.state == Node::State::waiting || n.state == Node::State::blocked)
      t = std::min(t, n.devices.next_event_us());
    if (n.state == Node::State::off) t = std::min(t, n.power_on_at);
    if (n.state == Node::State::waiting && n.wdt_started)
      t = std::min(t, n.wdt_last_kick + n.wdt_timeout_us + 1);
  }
  return t;
}

void Simulator::progress(bool final) {
  if (!opt_.progress) return;
  const double w = wall_now();
  if (!final && w - last_progress_ < 5.0) return;
  last_progress_ = w;
  const double sim_s = static_cast<double>(now_us_) / 1e6;
  const double el = w - wall_start_;
  std::fprintf(stderr, "swarmsat-sim: %s t=%.0f/%.0f s (%.0f%%) %.0fx real time\n",
               scenario_.name.c_str(), sim_s, scenario_.duration_s,
               100.0 * sim_s / scenario_.duration_s, el > 0 ? sim_s / el : 0.0);
}

const SimSummary& Simulator::run() {
  std::filesystem::create_directories(opt_.out_dir);
  if (!log_.open(opt_.out_dir + "/events.log"))
    throw std::runtime_error("cannot write " + opt_.out_dir + "/events.log");
  ::signal(SIGPIPE, SIG_IGN);
  wall_start_ = last_progress_ = wall_now();
  if (rf_) rf_->start();
  for (auto& n : nodes_) launch(*n, hal::ResetCause::power_on);

  while (true) {
    const uint64_t t = std::min(next_time(), end_us_);
    if (t > now_us_) now_us_ = t;
    apply_faults();
    if (rf_) deliver_rf();
    // Every node due at this instant is woken first and then served in
    // scenario order: the nodes compute in parallel, yet each request is
    // answered in a fixed order, so the log does not depend on scheduling.
    std::vector<Node*> woken;
    for (auto& np : nodes_) {
      Node& n = *np;
      // The node's own devices reach this instant first: a radio's TxDone
      // raises DIO0, whose edge may be what the node waits for.
      if (n.state == Node::State::waiting || n.state == Node::State::blocked)
        n.devices.advance_to(now_us_);
      if (n.state == Node::State::waiting && n.wdt_started &&
          now_us_ > n.wdt_last_kick + n.wdt_timeout_us) {
        ++n.sum.watchdog_resets;
        n.local_us = std::max(n.local_us, n.wdt_last_kick + n.wdt_timeout_us);
        restart(n, hal::ResetCause::watchdog, "watchdog");
        continue;
      }
      if (n.browned_out && n.state != Node::State::off && n.state != Node::State::finished) {
        log(n, "power", "brown_out battery_v=" + std::to_string(n.power->battery_v()));
        ++n.sum.brown_outs;
        power_off(n, now_us_ + 60000000);  // looked at again every minute
        continue;
      }
      if (n.state == Node::State::off && n.power_on_at <= now_us_ && n.browned_out) {
        advance_power(n, now_us_);
        if (n.power->brown_out()) {
          n.power_on_at = now_us_ + 60000000;
          continue;
        }
        n.browned_out = false;
      }
      if (n.state == Node::State::off && n.power_on_at <= now_us_) {
        n.local_us = std::max(n.local_us, n.power_on_at);
        n.power_on_at = kNever;
        log(n, "power", "on");
        if (n.log_flash) n.log_flash->power_on(n.local_us);
        ++n.sum.restarts;
        n.sum.exit_code = -1;
        launch(n, hal::ResetCause::power_on);
        continue;
      }
      if (n.state == Node::State::blocked && n.blocked.next_check <= now_us_) {
        if (n.blocked.check(now_us_)) {
          n.state = Node::State::running;
          n.horizon_us = std::max(n.horizon_us, n.local_us);
          woken.push_back(&n);
        }
      } else if (n.state == Node::State::waiting &&
                 ((n.pending & n.wait_mask) || n.wait_until <= now_us_)) {
        send_wake(n, 0);
        woken.push_back(&n);
      }
    }
    for (Node* n : woken) serve(*n);
    log_.flush_before(now_us_);
    progress(false);
    if (opt_.max_speed > 0) {  // paced for a person at a ground station
      const double ahead = static_cast<double>(now_us_) / 1e6 / opt_.max_speed - (wall_now() - wall_start_);
      if (ahead > 0) std::this_thread::sleep_for(std::chrono::duration<double>(std::min(ahead, 1.0)));
    }
    if (woken.empty() && now_us_ >= end_us_) break;
    bool any = false;
    for (auto& np : nodes_) any = any || np->state != Node::State::finished;
    if (!any) break;
  }

  // The end: every node is told to shut down and may finish its work (its
  // last storage writes take their time on the node's own clock).
  for (auto& np : nodes_) {
    Node& n = *np;
    n.shutting_down = true;
    if (n.state == Node::State::off) {
      log(n, "exit", "why=powered_off_at_end");
      n.state = Node::State::finished;
    }
    while (n.state != Node::State::finished) {
      if (n.state == Node::State::waiting) {
        send_wake(n, hal::kEventShutdown);
        serve(n);
      } else if (n.state == Node::State::blocked) {
        if (n.blocked.check(std::max(now_us_, n.blocked.next_check))) {
          n.state = Node::State::running;
          serve(n);
        }
      } else if (n.state == Node::State::running) {
        serve(n);
      }
    }
  }
  progress(true);
  if (rf_) {
    rf_->finish(end_us_);
    summary_.stations = rf_->station_summaries();
    const rf::RfChannel& c = rf_->channel();
    summary_.rf = {c.transmissions(), c.receptions_ok(), c.receptions_crc_error(), c.lost_collision(),
                   c.lost_half_duplex(), c.lost_injected()};
    for (auto& np : nodes_) {
      np->sum.radio_not_listening = static_cast<uint32_t>(c.not_listening(static_cast<rf::NodeId>(np->index)));
      np->sum.sband_not_listening =
          static_cast<uint32_t>(rf_->sband_channel().not_listening(static_cast<rf::NodeId>(np->index)));
      if (np->sband) np->sum.ranging_answered = np->sband->ranging_results();
    }
  }
  for (auto& np : nodes_) {
    Node& n = *np;
    if (!n.power) continue;
    advance_power(n, end_us_);
    n.sum.battery_v_end = n.power->battery_v();
    n.sum.soc_end = n.power->soc();
  }
  write_power_plot();
  write_nav_plot();
  finish_rtn_report();
  write_range_plot();
  write_swarm_plot();
  write_flash_images();
  summary_.scenario = scenario_.name;
  summary_.seed = scenario_.seed;
  summary_.simulated_s = static_cast<double>(end_us_) / 1e6;
  summary_.wall_s = wall_now() - wall_start_;
  summary_.nodes.clear();
  for (auto& np : nodes_) {
    np->devices.for_each_i2c_bus([&](const I2cBusModel& bus) {
      np->sum.i2c_stuck += bus.stats().stuck;
      np->sum.i2c_recovery_attempts += bus.stats().recovery_attempts;
      np->sum.i2c_recoveries += bus.stats().recoveries;
    });
    if (np->gps) {
      np->sum.has_gps = true;
      np->sum.gps_epochs = np->gps->stats().epochs;
      np->sum.gps_fixes = np->gps->stats().fixes;
      np->sum.gps_commands = np->gps->stats().commands;
    }
    summary_.nodes.push_back(np->sum);
  }
  log_.close();
  return summary_;
}

}  // namespace swarmsat::sim
