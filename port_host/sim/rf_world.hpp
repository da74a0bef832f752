// The radio world of a run: where every node is (truth orbits, ground sites,
// the bench), who can see whom (Earth blockage, elevation masks), the shared
// RF channels, and the ground stations with their operator sockets.
// The Simulator feeds it the satellites' transmissions and receiver states
// from their SX1276 models (UHF) and SX1280 models (S-band) and asks it what
// arrives when; docs/rf-channel.md has the synchronisation argument the
// Simulator's horizons rely on. The two bands are separate channels: they
// never interfere, and ground stations are on UHF only. S-band ranging
// exchanges are carried here too (the slave's answer and the master's
// result are put into the models directly, at their arrival times).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "port_host/sim/devices/sx1276_model.hpp"
#include "port_host/sim/devices/sx1280_model.hpp"
#include "port_host/sim/ground_tool_link.hpp"
#include "port_host/sim/orbit/ephemeris.hpp"
#include "port_host/sim/orbit/ground_station.hpp"
#include "port_host/sim/rf/channel.hpp"
#include "port_host/sim/scenario.hpp"

namespace swarmsat::sim {

// A packet that reached a satellite's antenna and must go into its radio.
struct SatDelivery {
  size_t node = 0;
  uint64_t at_us = 0;
  std::vector<uint8_t> payload;
  uint16_t sync_word = 0x12;
  double rssi_dbm = 0, snr_db = 0;
  bool crc_ok = true;
  std::string from;
  bool sband = false;  // for the node's SX1280 (else its SX1276)
};

// A unit's ranging error (Sx1280Model::Params range_scale / range_offset_m):
// the scenario's sband.ranging_scale / ranging_offset_m where given, else a
// draw from the node's seed: scale 1 + U(-1e-3, 1e-3), offset U(-20, 20) m.
struct RangingError {
  double scale = 1.0, offset_m = 0.0;
};
RangingError sband_ranging_error(const SbandFrontEndSpec& s, uint64_t node_seed);

// The SX1280 model's parameters for a node (seed, ranging error).
Sx1280Model::Params sband_model_params(const SbandFrontEndSpec& s, uint64_t node_seed);

struct StationSummary {
  std::string name;
  uint64_t heard = 0, crc_errors = 0, sent = 0, refused = 0;
  std::vector<std::pair<std::string, uint64_t>> heard_from;  // by sender, scenario order
  bool tool_connected = false;
};

class RfWorld {
 public:
  using LogFn = std::function<void(uint64_t t_us, size_t index, const std::string& who,
                                   const std::string& kind, const std::string& text)>;
  static constexpr uint64_t kNever = ~uint64_t{0};

  RfWorld(const Scenario& s, uint64_t end_us, const std::string& out_dir, LogFn log);
  ~RfWorld();

  // Satellites' radios (node = the scenario index).
  void on_tx(size_t node, const Sx1276Model::TxFrame& f);
  void on_rx_state(size_t node, uint64_t at_us, const Sx1276Model::RxState& st);
  // Since when the node's radio has listened without a change, or kNever.
  uint64_t listening_since(size_t node) const { return listen_since_[node]; }

  // S-band (SX1280): a node's model (owned by the caller) must be attached
  // before the run so ranging requests can reach it; its transmissions,
  // receiver states and ranging requests come through these.
  void attach_sband(size_t node, Sx1280Model* model);
  void on_sband_tx(size_t node, const Sx1280Model::TxFrame& f);
  void on_sband_rx_state(size_t node, uint64_t at_us, const Sx1280Model::RxState& st);
  void on_ranging_request(size_t node, const Sx1280Model::RangingRequest& r);
  // Since when the node's SX1280 has listened (LoRa or as a ranging slave)
  // without a change, or kNever.
  uint64_t sband_listening_since(size_t node) const { return sband_listen_since_[node]; }
  // Earliest S-band packet reception or ranging step, or kNever.
  uint64_t next_sband_event_us() const;
  // A ranging exchange the node is in (master or slave) is under way here.
  bool ranging_involves(size_t node) const;
  const rf::RfChannel& sband_channel() const { return sband_; }
  // Ranging exchanges: requests that reached a slave's antenna within the
  // link budget, responses lost to collisions between slaves.
  uint64_t ranging_heard() const { return ranging_heard_; }
  uint64_t ranging_collisions() const { return ranging_collisions_; }

  // Ground stations: sockets, required tools, hello. Throws on setup failure.
  void start();
  // Earliest time something happens in the world (a reception, a tick).
  uint64_t next_event_us() const;
  uint64_t next_reception_us() const { return channel_.next_event_us(); }
  // Earliest time a ground station may act on its own (start a transmission).
  uint64_t stations_earliest_us() const;
  // Everything up to t: receptions (satellites' are returned for the
  // Simulator to put into their radios), station tool exchanges, ticks.
  std::vector<SatDelivery> advance_to(uint64_t t_us);
  void finish(uint64_t t_us);

  const rf::RfChannel& channel() const { return channel_; }
  // A node's truth position (ECI, metres) and whether it has an orbit.
  bool has_orbit(size_t node) const { return orbits_[node] != nullptr; }
  orbit::Vec3 position_of(size_t node, uint64_t t_us) const { return position(static_cast<rf::NodeId>(node), t_us); }
  // Position and velocity (ECI) of a node with an orbit (has_orbit).
  orbit::StateVector state_of(size_t node, uint64_t t_us) const {
    return orbits_[node]->state_at(static_cast<double>(t_us) / 1e6);
  }
  // The same in the Earth-fixed frame (GMST; velocity relative to the
  // rotating Earth), as a GPS receiver reports it.
  orbit::StateVector ecef_state_of(size_t node, uint64_t t_us) const {
    const orbit::StateVector s = state_of(node, t_us);
    const double g = orbit::gmst_rad(epoch_jd_ + static_cast<double>(t_us) / 86400e6);
    const orbit::Vec3 r = orbit::eci_to_ecef(s.r, g), v = orbit::eci_to_ecef(s.v, g);
    return {r, {v.x + orbit::kEarthRotationRate * r.y, v.y - orbit::kEarthRotationRate * r.x, v.z}};
  }
  double epoch_jd() const { return epoch_jd_; }
  std::vector<StationSummary> station_summaries() const;
  bool has_stations() const { return !stations_.empty(); }

 private:
  struct Station;
  orbit::Vec3 position(rf::NodeId id, uint64_t t_us) const;
  bool path(rf::NodeId a, rf::NodeId b, uint64_t t_us) const;
  double jd(uint64_t t_us) const { return epoch_jd_ + static_cast<double>(t_us) / 86400e6; }
  void station_rx(Station& st, const rf::RfPacket& p, double rssi, double snr, bool crc_ok, uint64_t at_us);
  void station_exchange(Station& st, const nlohmann::json& msg, uint64_t t_us);
  void station_send(Station& st, const GroundToolLink::TxRequest& tx, uint64_t t_us);
  void connect_late(Station& st, uint64_t t_us);
  // A ranging request on its way to a slave (arrival), or the slave's
  // response on its way to the master (answer).
  struct RangingStep {
    enum class Kind : uint8_t { arrival, answer } kind = Kind::arrival;
    uint64_t at_us = 0;
    uint64_t seq = 0;  // order of creation: ties at one time go in this order
    size_t master = 0, slave = 0;
    Sx1280Model::RangingRequest request;
    double distance_m = 0, delay_s = 0;
    double snr_slave_db = 0;                     // answer: the request at the slave
    double snr_master_db = 0, rssi_master_dbm = 0;  // answer: the response at the master
  };
  void ranging_arrival(const RangingStep& e);
  void ranging_answer(const RangingStep& e);
  // One leg of a ranging exchange between two nodes: received power and SNR
  // at `rx`, and whether the leg survives (detection, the PER draw).
  bool ranging_leg(size_t tx, size_t rx, double power_dbm, const rf::LoraAirParams& air, double frequency_hz,
                   double distance_m, uint64_t draw, double& rssi, double& snr) const;
  uint64_t uhf_next_event_us() const;

  double epoch_jd_;
  uint64_t end_us_;
  std::string out_dir_;
  LogFn log_;
  size_t n_nodes_;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<orbit::Ephemeris>> orbits_;  // null: on the bench
  std::vector<double> pa_db_;
  std::vector<uint64_t> listen_since_;
  std::vector<std::unique_ptr<Station>> stations_;
  rf::RfChannel channel_;
  // S-band
  uint64_t sband_seed_;
  std::vector<double> sband_pa_db_;
  std::vector<rf::RadioFrontEnd> sband_fe_;
  std::vector<Sx1280Model*> sband_models_;
  std::vector<uint64_t> sband_listen_since_;
  std::vector<RangingStep> ranging_;  // pending, any order
  uint64_t ranging_seq_ = 0;
  uint64_t ranging_heard_ = 0, ranging_collisions_ = 0;
  rf::RfChannel sband_;
};

}  // namespace swarmsat::sim
