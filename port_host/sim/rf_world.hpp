// The radio world of a run: where every node is (truth orbits, ground sites,
// the bench), who can see whom (Earth blockage, elevation masks), the shared
// RF channel, and the ground stations with their operator sockets.
// The Simulator feeds it the satellites' transmissions and receiver states
// from their SX1276 models and asks it what arrives when; docs/rf-channel.md
// has the synchronisation argument the Simulator's horizons rely on.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "port_host/sim/devices/sx1276_model.hpp"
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
  uint8_t sync_word = 0x12;
  double rssi_dbm = 0, snr_db = 0;
  bool crc_ok = true;
  std::string from;
};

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
};

}  // namespace swarmsat::sim
