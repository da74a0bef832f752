#include "port_host/sim/rf_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "port_host/sim/orbit/frames.hpp"
#include "port_host/sim/orbit/gravity_field.hpp"
#include "port_host/sim/orbit/two_body_j2.hpp"
#include "port_host/sim/rf/link_budget.hpp"
#include "port_host/sim/rf/lora_phy.hpp"

namespace swarmsat::sim {
namespace {

using nlohmann::json;

constexpr size_t kMaxQueuedTx = 16;
constexpr double kBenchSpacingM = 10.0;
constexpr size_t kRangingFrameBytes = 4;  // as the SX1280 model assumes (its address)

bool has_device(const NodeSpec& n, const char* dev) {
  return std::find(n.devices.begin(), n.devices.end(), dev) != n.devices.end();
}

uint64_t delay_us(double delay_s) { return static_cast<uint64_t>(std::llround(delay_s * 1e6)); }

std::string to_hex(const std::vector<uint8_t>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  s.reserve(b.size() * 2);
  for (uint8_t x : b) {
    s.push_back(d[x >> 4]);
    s.push_back(d[x & 15]);
  }
  return s;
}

std::string fmt(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

orbit::ClassicalElements elements(const OrbitSpec& o) {
  orbit::ClassicalElements el;
  el.a_m = orbit::kWgs84A + o.altitude_km * 1e3;
  el.e = o.eccentricity;
  el.i_rad = o.inclination_deg * orbit::kDegToRad;
  el.raan_rad = o.raan_deg * orbit::kDegToRad;
  el.argp_rad = o.arg_perigee_deg * orbit::kDegToRad;
  el.true_anomaly_rad = o.true_anomaly_deg * orbit::kDegToRad;
  return el;
}

rf::LoraAirParams station_air(const GroundStationSpec& g) {
  rf::LoraAirParams p;
  p.spreading_factor = g.spreading_factor;
  p.bandwidth_hz = g.bandwidth_hz;
  p.coding_rate = g.coding_rate - 4;  // 4/5 .. 4/8 as 1 .. 4, the chip's encoding
  p.preamble_symbols = g.preamble_symbols;
  p.implicit_header = false;
  p.crc_on = true;
  p.low_data_rate = rf::lora_symbol_time_s(p) > 0.016;
  return p;
}

}  // namespace

RangingError sband_ranging_error(const SbandFrontEndSpec& s, uint64_t node_seed) {
  const uint64_t h1 = rf::splitmix64(node_seed ^ 0x5B4D0000A5A5ull);
  const uint64_t h2 = rf::splitmix64(h1);
  RangingError e;
  e.scale = s.has_ranging_scale ? s.ranging_scale : 1.0 + (2.0 * rf::unit_uniform(h1) - 1.0) * 1e-3;
  e.offset_m = s.has_ranging_offset ? s.ranging_offset_m : (2.0 * rf::unit_uniform(h2) - 1.0) * 20.0;
  return e;
}

// The deployment dispersion (OrbitSpec): Gaussian position and velocity
// errors per inertial axis on the elements' state, the same draw for the
// same scenario seed and node index whatever the other nodes are.
orbit::ClassicalElements dispersed(const orbit::ClassicalElements& el, const OrbitSpec& o, uint64_t seed, size_t index,
                                   double mu) {
  if (o.dispersion_pos_m <= 0 && o.dispersion_vel_mps <= 0) return el;
  uint64_t h = rf::splitmix64(seed * 0x9E3779B97F4A7C15ull + 0xD15Full + index);
  auto gauss = [&h]() {  // Box-Muller on two splitmix draws
    h = rf::splitmix64(h);
    const double u1 = (static_cast<double>(h >> 11) + 0.5) / 9007199254740992.0;
    h = rf::splitmix64(h);
    const double u2 = static_cast<double>(h >> 11) / 9007199254740992.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  };
  orbit::StateVector s = orbit::state_from_elements(el, mu);
  s.r = s.r + orbit::Vec3{gauss(), gauss(), gauss()} * o.dispersion_pos_m;
  s.v = s.v + orbit::Vec3{gauss(), gauss(), gauss()} * o.dispersion_vel_mps;
  return orbit::elements_from_state(s, mu);
}

Sx1280Model::Params sband_model_params(const SbandFrontEndSpec& s, uint64_t node_seed) {
  Sx1280Model::Params p;
  p.seed = rf::splitmix64(node_seed ^ 0x5B1D0000C3C3ull);
  const RangingError e = sband_ranging_error(s, node_seed);
  p.range_scale = e.scale;
  p.range_offset_m = e.offset_m;
  if (s.has_ranging_noise) p.noise.fixed_sigma_m = s.ranging_noise_m;
  return p;
}

struct RfWorld::Station {
  GroundStationSpec spec;
  orbit::GroundStation geo;
  rf::NodeId id = 0;
  size_t log_index = 0;
  GroundToolLink link;
  std::vector<std::pair<uint64_t, uint64_t>> tx_windows;  // scheduled [start, end]
  uint64_t next_tick_us = 0;
  StationSummary sum;
};

RfWorld::RfWorld(const Scenario& s, uint64_t end_us, const std::string& out_dir, LogFn log)
    : epoch_jd_(s.epoch_jd),
      end_us_(end_us),
      out_dir_(out_dir),
      log_(std::move(log)),
      n_nodes_(s.nodes.size()),
      listen_since_(s.nodes.size(), kNever),
      channel_(s.seed * 0x9E3779B97F4A7C15ull + 0x5F0, [this](rf::NodeId id, uint64_t t) { return position(id, t); },
               [this](rf::NodeId a, rf::NodeId b, uint64_t t) { return path(a, b, t); }),
      sband_seed_(s.seed * 0x9E3779B97F4A7C15ull + 0x5B0),
      sband_pa_db_(s.nodes.size(), 0.0),
      sband_fe_(s.nodes.size()),
      sband_models_(s.nodes.size(), nullptr),
      sband_listen_since_(s.nodes.size(), kNever),
      sband_(sband_seed_, [this](rf::NodeId id, uint64_t t) { return position(id, t); },
             [this](rf::NodeId a, rf::NodeId b, uint64_t t) { return path(a, b, t); }, rf::ChannelRadio::sx1280) {
  channel_.set_injected_loss(s.rf_injected_loss);
  const double duration_s = static_cast<double>(end_us) / 1e6;
  for (const NodeSpec& n : s.nodes) {
    const orbit::ClassicalElements el =
        dispersed(elements(n.orbit), n.orbit, s.seed, names_.size(), n.orbit.model == "truth" ? orbit::kEgm96Gm : orbit::kMuEarth);
    names_.push_back(n.name);
    if (!n.orbit.present) {
      orbits_.push_back(nullptr);
    } else if (n.orbit.model == "truth") {
      orbit::TruthConfig tc;
      tc.epoch_jd = s.epoch_jd;
      tc.gravity_degree = tc.gravity_order = n.orbit.gravity_degree;
      tc.atmosphere = n.orbit.atmosphere == "exponential" ? orbit::AtmosphereModel::kExponential
                                                          : orbit::AtmosphereModel::kHarrisPriester;
      tc.cd_area_over_mass = n.orbit.cd_area_over_mass;
      tc.cr_area_over_mass = n.orbit.cr_area_over_mass;
      orbits_.push_back(std::make_unique<orbit::Ephemeris>(el, duration_s + 60, tc));
    } else {
      orbits_.push_back(std::make_unique<orbit::Ephemeris>(el, duration_s + 60));
    }
    pa_db_.push_back(n.uhf.external_pa_db);
  }
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    if (has_device(s.nodes[i], "sx1280")) {
      const SbandFrontEndSpec& b = s.nodes[i].sband;
      sband_fe_[i] = {b.antenna_gain_dbi, b.cable_loss_db, b.noise_figure_db};
      sband_pa_db_[i] = b.external_pa_db;
      sband_.set_front_end(static_cast<rf::NodeId>(i), sband_fe_[i]);
    }
    if (!has_device(s.nodes[i], "sx1276")) continue;
    const UhfFrontEndSpec& u = s.nodes[i].uhf;
    channel_.set_front_end(static_cast<rf::NodeId>(i), {u.antenna_gain_dbi, u.cable_loss_db, u.noise_figure_db});
  }
  for (const GroundStationSpec& g : s.ground_stations) {
    auto st = std::make_unique<Station>();
    st->spec = g;
    st->geo = orbit::GroundStation{g.name, g.lat_deg, g.lon_deg, g.alt_m, g.min_elevation_deg, g.antenna_gain_dbi};
    st->id = static_cast<rf::NodeId>(n_nodes_ + stations_.size());
    st->log_index = n_nodes_ + stations_.size();
    st->sum.name = g.name;
    for (const std::string& name : names_) st->sum.heard_from.emplace_back(name, 0);
    st->next_tick_us = g.tool == "none" ? kNever : static_cast<uint64_t>(g.tick_s * 1e6);
    channel_.set_front_end(st->id, {g.antenna_gain_dbi, g.cable_loss_db, g.noise_figure_db});
    channel_.set_rx(st->id, g.frequency_hz, g.spreading_factor, g.bandwidth_hz, true, 0);
    stations_.push_back(std::move(st));
  }
}

RfWorld::~RfWorld() = default;

orbit::Vec3 RfWorld::position(rf::NodeId id, uint64_t t_us) const {
  if (id >= n_nodes_) return stations_[id - n_nodes_]->geo.eci(jd(t_us));
  if (orbits_[id]) return orbits_[id]->position_at(static_cast<double>(t_us) / 1e6);
  return {orbit::kWgs84A, kBenchSpacingM * static_cast<double>(id), 0.0};
}

bool RfWorld::path(rf::NodeId a, rf::NodeId b, uint64_t t_us) const {
  const bool sta = a >= n_nodes_, stb = b >= n_nodes_;
  if (sta && stb) return false;  // no ground-to-ground path over the horizon
  if (sta || stb) {
    const rf::NodeId sat = sta ? b : a;
    const Station& st = *stations_[(sta ? a : b) - n_nodes_];
    if (!orbits_[sat]) return false;
    return st.geo.visible(position(sat, t_us), jd(t_us));
  }
  const bool oa = orbits_[a] != nullptr, ob = orbits_[b] != nullptr;
  if (!oa && !ob) return true;  // two radios on the bench
  if (oa != ob) return false;
  return orbit::line_of_sight(position(a, t_us), position(b, t_us), orbit::kWgs84A);
}

void RfWorld::on_tx(size_t node, const Sx1276Model::TxFrame& f) {
  channel_.start_tx(static_cast<rf::NodeId>(node), f.start_us, f.frequency_hz, f.air, f.power_dbm + pa_db_[node],
                    f.payload, f.sync_word);
}

void RfWorld::on_rx_state(size_t node, uint64_t at_us, const Sx1276Model::RxState& st) {
  channel_.set_rx(static_cast<rf::NodeId>(node), st.frequency_hz, st.spreading_factor, st.bandwidth_hz,
                  st.listening, at_us);
  listen_since_[node] = st.listening ? at_us : kNever;
}

// --- S-band ---------------------------------------------------------------------

void RfWorld::attach_sband(size_t node, Sx1280Model* model) { sband_models_[node] = model; }

void RfWorld::on_sband_tx(size_t node, const Sx1280Model::TxFrame& f) {
  sband_.start_tx(static_cast<rf::NodeId>(node), f.start_us, f.frequency_hz, f.air, f.power_dbm + sband_pa_db_[node],
                  f.payload, f.sync_word);
}

void RfWorld::on_sband_rx_state(size_t node, uint64_t at_us, const Sx1280Model::RxState& st) {
  // A ranging slave does not demodulate LoRa packets: on the packet channel
  // it is not listening; ranging requests check sband_listen_since_.
  sband_.set_rx(static_cast<rf::NodeId>(node), st.frequency_hz, st.spreading_factor, st.bandwidth_hz,
                st.listening && !st.ranging_slave, at_us);
  sband_listen_since_[node] = st.listening ? at_us : kNever;
}

void RfWorld::on_ranging_request(size_t node, const Sx1280Model::RangingRequest& r) {
  // Every other S-band radio in reach gets the request at its end plus the
  // propagation delay at that instant; whether it answers is decided then.
  const orbit::Vec3 pm = position(static_cast<rf::NodeId>(node), r.end_us);
  for (size_t j = 0; j < n_nodes_; ++j) {
    if (j == node || sband_models_[j] == nullptr) continue;
    if (!path(static_cast<rf::NodeId>(node), static_cast<rf::NodeId>(j), r.start_us)) continue;
    RangingStep e;
    e.kind = RangingStep::Kind::arrival;
    e.distance_m = orbit::norm(position(static_cast<rf::NodeId>(j), r.end_us) - pm);
    e.delay_s = rf::propagation_delay_s(e.distance_m);
    e.at_us = r.end_us + delay_us(e.delay_s);
    e.seq = ranging_seq_++;
    e.master = node;
    e.slave = j;
    e.request = r;
    ranging_.push_back(e);
  }
}

uint64_t RfWorld::next_sband_event_us() const {
  uint64_t t = sband_.next_event_us();
  for (const RangingStep& e : ranging_) t = std::min(t, e.at_us);
  return t;
}

bool RfWorld::ranging_involves(size_t node) const {
  return std::any_of(ranging_.begin(), ranging_.end(),
                     [node](const RangingStep& e) { return e.master == node || e.slave == node; });
}

bool RfWorld::ranging_leg(size_t tx, size_t rx, double power_dbm, const rf::LoraAirParams& air, double frequency_hz,
                          double distance_m, uint64_t draw, double& rssi, double& snr) const {
  const rf::RadioFrontEnd& t = sband_fe_[tx];
  const rf::RadioFrontEnd& r = sband_fe_[rx];
  const rf::LinkEnds ends{power_dbm, t.antenna_gain_dbi, t.cable_loss_db, r.antenna_gain_dbi, r.cable_loss_db};
  rssi = rf::received_power_dbm(ends, distance_m, frequency_hz);
  snr = rf::snr_db(rssi, rf::noise_floor_dbm(air.bandwidth_hz, r.noise_figure_db));
  const double margin = rf::lora_margin_db(air.spreading_factor, rssi, snr,
                                           rf::sx1280_sensitivity_dbm(air.spreading_factor, air.bandwidth_hz));
  if (margin < -rf::RfChannel::kDetectMarginDb) return false;
  const double per = rf::lora_packet_error_probability(margin, kRangingFrameBytes);
  return rf::lora_packet_survives(per, rf::unit_uniform(rf::splitmix64(sband_seed_ ^ rf::splitmix64(draw))));
}

void RfWorld::ranging_arrival(const RangingStep& e) {
  Sx1280Model* slave = sband_models_[e.slave];
  const Sx1280Model::RangingRequest& r = e.request;
  // Listening (as a ranging slave, the model checks the settings) since
  // before the request's preamble arrived.
  const uint64_t since = sband_listen_since_[e.slave];
  if (since == kNever || since > r.start_us + delay_us(e.delay_s)) return;
  const uint64_t key = (uint64_t{e.master} << 48) ^ (uint64_t{e.slave} << 32) ^ r.exchange;
  double rssi_s = 0, snr_s = 0;
  if (!ranging_leg(e.master, e.slave, r.power_dbm + sband_pa_db_[e.master], r.air, r.frequency_hz, e.distance_m,
                   key << 1, rssi_s, snr_s))
    return;
  ++ranging_heard_;
  if (slave->ranging_request_arrived(e.at_us, r, snr_s, rssi_s) != Sx1280Model::SlaveOutcome::answered) return;
  RangingStep a = e;
  a.kind = RangingStep::Kind::answer;
  a.snr_slave_db = snr_s;
  if (!ranging_leg(e.slave, e.master, slave->tx_power_dbm() + sband_pa_db_[e.slave], r.air, r.frequency_hz,
                   e.distance_m, (key << 1) | 1, a.rssi_master_dbm, a.snr_master_db))
    return;  // the response is lost: the master times out
  a.at_us = slave->last_response_end_us() + delay_us(e.delay_s);
  a.seq = ranging_seq_++;
  ranging_.push_back(a);
}

void RfWorld::ranging_answer(const RangingStep& e) {
  // Several slaves answering one request: the master hears the strongest
  // only when it is kCaptureDb above every other one (at its own time).
  std::vector<RangingStep> all{e};
  std::erase_if(ranging_, [&](const RangingStep& o) {
    const bool same = o.kind == RangingStep::Kind::answer && o.master == e.master &&
                      o.request.exchange == e.request.exchange;
    if (same) all.push_back(o);
    return same;
  });
  if (all.size() > 1) {
    std::sort(all.begin(), all.end(),
              [](const RangingStep& x, const RangingStep& y) { return x.rssi_master_dbm > y.rssi_master_dbm; });
    if (all[0].rssi_master_dbm - all[1].rssi_master_dbm < rf::RfChannel::kCaptureDb) {
      ++ranging_collisions_;
      log_(e.at_us, e.master, names_[e.master], "radio",
           "ranging collision responses=" + std::to_string(all.size()));
      return;
    }
    if (all[0].slave != e.slave) {
      ranging_.push_back(all[0]);
      return;
    }
  }
  Sx1280Model* master = sband_models_[e.master];
  const bool ok = master->ranging_answer(
      e.at_us, {e.distance_m, e.snr_master_db, e.snr_slave_db, e.rssi_master_dbm, 0.0});
  log_(e.at_us, e.master, names_[e.master], "radio",
       "ranging " + std::string(ok ? "result" : "late") + " slave=" + names_[e.slave] +
           " distance_m=" + fmt(e.distance_m, 1) + (ok ? " measured_m=" + fmt(master->last_measured_m(), 1) : "") +
           " snr_m_db=" + fmt(e.snr_master_db, 1) + " snr_s_db=" + fmt(e.snr_slave_db, 1));
}

void RfWorld::start() {
  for (auto& sp : stations_) {
    Station& st = *sp;
    if (st.spec.tool == "none") continue;
    std::filesystem::create_directories(out_dir_ + "/ground");
    st.link.listen(out_dir_ + "/ground/" + st.spec.name + ".sock");
  }
  // Every socket exists before the run waits for any tool.
  for (auto& sp : stations_) {
    Station& st = *sp;
    if (st.spec.tool != "required") continue;
    std::fprintf(stderr, "swarmsat-sim: ground station %s waits for its tool on %s\n", st.spec.name.c_str(),
                 st.link.path().c_str());
    if (!st.link.accept(st.spec.connect_timeout_s))
      throw std::runtime_error("no ground tool connected to " + st.link.path() + " within " +
                               fmt(st.spec.connect_timeout_s, 0) + " s");
    connect_late(st, 0);
  }
}

void RfWorld::connect_late(Station& st, uint64_t t_us) {
  if (st.spec.tool == "none" || st.sum.tool_connected) return;
  if (!st.link.connected() && !st.link.accept(0)) return;
  st.sum.tool_connected = true;
  log_(t_us, st.log_index, st.spec.name, "ground", "tool connected");
  const GroundStationSpec& g = st.spec;
  station_exchange(st,
                   json{{"type", "hello"},
                        {"station", g.name},
                        {"t_us", t_us},
                        {"lat_deg", g.lat_deg},
                        {"lon_deg", g.lon_deg},
                        {"alt_m", g.alt_m},
                        {"min_elevation_deg", g.min_elevation_deg},
                        {"freq_hz", g.frequency_hz},
                        {"sf", g.spreading_factor},
                        {"bw_hz", g.bandwidth_hz},
                        {"cr", g.coding_rate},
                        {"tx_power_dbm", g.tx_power_dbm},
                        {"tick_s", g.tick_s}},
                   t_us);
}

uint64_t RfWorld::uhf_next_event_us() const {
  uint64_t t = channel_.next_event_us();
  for (const auto& st : stations_) t = std::min(t, st->next_tick_us);
  return t;
}

uint64_t RfWorld::next_event_us() const { return std::min(uhf_next_event_us(), next_sband_event_us()); }

uint64_t RfWorld::stations_earliest_us() const {
  // A station transmits only when its tool answers a message: a hello (at
  // a reception or tick), a reception, a tick.
  return stations_.empty() ? kNever : uhf_next_event_us();
}

std::vector<SatDelivery> RfWorld::advance_to(uint64_t t_us) {
  std::vector<SatDelivery> out;
  struct StationRx {
    Station* st;
    rf::RfPacket packet;
    double rssi, snr;
    bool crc_ok;
    uint64_t at_us;
  };
  std::vector<StationRx> heard;
  channel_.advance_to(t_us, [&](rf::NodeId rx, const rf::RfPacket& p, double rssi, double snr, bool ok,
                                const rf::RxInfo& info) {
    if (rx < n_nodes_)
      out.push_back({rx, info.at_us, p.payload, p.sync_word, rssi, snr, ok,
                     p.tx_node < n_nodes_ ? names_[p.tx_node] : stations_[p.tx_node - n_nodes_]->spec.name});
    else
      heard.push_back({stations_[rx - n_nodes_].get(), p, rssi, snr, ok, info.at_us});
  }, [&](rf::NodeId rx, const rf::RfPacket& p, uint64_t at_us) {
    // An uplink the satellite never heard (sent outside its window): logged,
    // so an operator can see it; teammates' beacons are only counted.
    if (rx < n_nodes_ && p.tx_node >= n_nodes_)
      log_(at_us, rx, names_[rx], "radio",
           "rx uhf not_listening from=" + stations_[p.tx_node - n_nodes_]->spec.name +
               " bytes=" + std::to_string(p.payload.size()));
  });
  // S-band: packets for the Simulator to deliver; ranging steps straight into
  // the models, in time order (an arrival adds an answer, maybe before t).
  sband_.advance_to(t_us, [&](rf::NodeId rx, const rf::RfPacket& p, double rssi, double snr, bool ok,
                              const rf::RxInfo& info) {
    out.push_back({rx, info.at_us, p.payload, p.sync_word, rssi, snr, ok, names_[p.tx_node], true});
  });
  for (;;) {
    auto next = std::min_element(ranging_.begin(), ranging_.end(), [](const RangingStep& a, const RangingStep& b) {
      return a.at_us != b.at_us ? a.at_us < b.at_us : a.seq < b.seq;
    });
    if (next == ranging_.end() || next->at_us > t_us) break;
    const RangingStep e = *next;
    ranging_.erase(next);
    if (e.kind == RangingStep::Kind::arrival)
      ranging_arrival(e);
    else
      ranging_answer(e);
  }
  // Tool exchanges after the channel is done: a station's answer is a new
  // transmission, which the channel takes only between advances.
  for (StationRx& h : heard) station_rx(*h.st, h.packet, h.rssi, h.snr, h.crc_ok, h.at_us);
  for (auto& sp : stations_) {
    Station& st = *sp;
    while (st.next_tick_us <= t_us) {
      const uint64_t tick = st.next_tick_us;
      st.next_tick_us += static_cast<uint64_t>(st.spec.tick_s * 1e6);
      connect_late(st, tick);
      if (st.link.connected()) station_exchange(st, json{{"type", "tick"}, {"t_us", tick}}, tick);
    }
  }
  return out;
}

void RfWorld::station_rx(Station& st, const rf::RfPacket& p, double rssi, double snr, bool crc_ok, uint64_t at_us) {
  ++st.sum.heard;
  if (!crc_ok) ++st.sum.crc_errors;
  const bool from_sat = p.tx_node < n_nodes_;
  double el = 0, range_km = 0;
  if (from_sat && orbits_[p.tx_node]) {
    const orbit::LookAngles la = st.geo.look(position(p.tx_node, p.start_us), jd(p.start_us));
    el = la.elevation_rad * orbit::kRadToDeg;
    range_km = la.range_m / 1e3;
  }
  const std::string from = from_sat ? names_[p.tx_node] : stations_[p.tx_node - n_nodes_]->spec.name;
  if (from_sat) ++st.sum.heard_from[p.tx_node].second;
  log_(at_us, st.log_index, st.spec.name, "radio",
       "rx uhf from=" + from + " bytes=" + std::to_string(p.payload.size()) + " rssi_dbm=" + fmt(rssi, 1) +
           " snr_db=" + fmt(snr, 1) + " crc=" + (crc_ok ? "ok" : "error") + " el_deg=" + fmt(el, 1) +
           " range_km=" + fmt(range_km, 1));
  connect_late(st, at_us);
  if (!st.link.connected()) return;
  station_exchange(st,
                   json{{"type", "rx"},
                        {"t_us", at_us},
                        {"station", st.spec.name},
                        {"rssi_dbm", std::round(rssi * 100) / 100},
                        {"snr_db", std::round(snr * 100) / 100},
                        {"crc_ok", crc_ok},
                        {"freq_hz", p.frequency_hz},
                        {"hex", to_hex(p.payload)},
                        {"truth", {{"node", from}, {"elevation_deg", std::round(el * 100) / 100},
                                   {"range_km", std::round(range_km * 10) / 10}}}},
                   at_us);
}

void RfWorld::station_exchange(Station& st, const json& msg, uint64_t t_us) {
  std::vector<GroundToolLink::TxRequest> txs;
  std::string why;
  const bool ok = st.link.exchange(msg, st.spec.reply_timeout_s, txs, why);
  for (const GroundToolLink::TxRequest& tx : txs) station_send(st, tx, t_us);
  if (!ok) {
    log_(t_us, st.log_index, st.spec.name, "ground", "tool " + why);
    std::fprintf(stderr, "swarmsat-sim: ground station %s: tool %s; going on without it\n", st.spec.name.c_str(),
                 why.c_str());
    st.sum.tool_connected = false;
    st.spec.tool = "none";  // no reconnection: the run stays reproducible from here on
    st.next_tick_us = kNever;
  }
}

void RfWorld::station_send(Station& st, const GroundToolLink::TxRequest& tx, uint64_t t_us) {
  json refused = {{"type", "refused"}, {"id", tx.id}};
  size_t queued = 0;
  for (const auto& w : st.tx_windows) queued += w.second > t_us;
  if (!tx.error.empty() || queued >= kMaxQueuedTx) {
    ++st.sum.refused;
    refused["reason"] = tx.error.empty() ? "queue_full" : tx.error;
    st.link.notify(refused);
    return;
  }
  const rf::LoraAirParams air = station_air(st.spec);
  const uint64_t toa = rf::lora_time_on_air_us(air, tx.bytes.size());
  uint64_t start = std::max(t_us + static_cast<uint64_t>(std::llround(tx.delay_ms * 1000.0)), channel_.now_us());
  // Half duplex: after every transmission already scheduled that it would overlap.
  for (bool moved = true; moved;) {
    moved = false;
    for (const auto& w : st.tx_windows)
      if (start <= w.second && start + toa >= w.first) {
        start = w.second + 1;
        moved = true;
      }
  }
  std::erase_if(st.tx_windows, [&](const auto& w) { return w.second < channel_.now_us(); });
  const uint64_t end = channel_.start_tx(st.id, start, st.spec.frequency_hz, air, st.spec.tx_power_dbm, tx.bytes);
  channel_.set_rx(st.id, st.spec.frequency_hz, st.spec.spreading_factor, st.spec.bandwidth_hz, true, end);
  st.tx_windows.emplace_back(start, end);
  ++st.sum.sent;
  log_(start, st.log_index, st.spec.name, "radio",
       "tx uhf bytes=" + std::to_string(tx.bytes.size()) + " toa_us=" + std::to_string(end - start) +
           " hex=" + to_hex(tx.bytes));
  json sent = {{"type", "sent"}, {"t_us", start}, {"end_us", end}};
  if (tx.id >= 0) sent["id"] = tx.id;
  station_exchange(st, sent, start);
}

void RfWorld::finish(uint64_t t_us) {
  for (auto& sp : stations_) {
    if (!sp->link.connected()) continue;
    sp->link.notify(json{{"type", "end"}, {"t_us", t_us}});
    sp->link.close();
  }
}

std::vector<StationSummary> RfWorld::station_summaries() const {
  std::vector<StationSummary> v;
  for (const auto& st : stations_) v.push_back(st->sum);
  return v;
}

}  // namespace swarmsat::sim
