// The simulator's RF channel (issue 4, item 2; DESIGN.md §6): LoRa
// transmissions between nodes (satellites and ground stations), with a link
// budget, propagation delay, half-duplex radios, SNR-driven packet errors and
// collisions with a capture effect. docs/rf-channel.md has the model and the
// synchronisation contract; in short:
//
// - Transmissions on the same carrier (within kSameCarrierHz) form one
//   channel. A receiver hears a transmission only when it listens on that
//   carrier with the same SF and bandwidth for the whole arrival window
//   [start + delay, start + ToA + delay], delay = distance / c at the start.
// - Half-duplex: a node transmitting at any time in that window hears
//   nothing; start_tx() also ends the node's RX (the modem leaves RX to send).
// - Collisions: another transmission on the same carrier and SF whose
//   arrival window overlaps at that receiver corrupts the packet unless the
//   packet is at least kCaptureDb (6 dB) stronger than it (capture: the
//   stronger one is received, the weaker is not reported). Within 6 dB both
//   are lost: the receiver reports only the one that arrived first (it synced
//   on it), with crc_ok = false. Different SFs are treated as orthogonal; a
//   node's own back-to-back packets never collide with each other.
// - Errors: margin = lora_margin_db(); below −kDetectMarginDb (3 dB) nothing
//   is reported (the preamble is not detected); otherwise the packet is
//   reported with crc_ok = survived the PER draw and not collided. Sync
//   words are not matched here: the packet carries the transmitter's, and the
//   caller drops it when the receiver's RegSyncWord differs (the chip would
//   not report it); it still collides with others either way.
// - Randomness: one uniform per (transmission, receiver) from splitmix64 of
//   (seed, tx node, that node's transmission count, rx node): the outcome
//   does not depend on the order the caller interleaves nodes' calls in.
// - Injected loss (set_injected_loss, a scenario's "rf.injected_loss"): on
//   top of the physics, each reception that would be reported is dropped
//   with that probability (a second, independent draw per (transmission,
//   receiver)); the receiver hears nothing, as in a fade. For testing
//   protocols against a lossy link.
//
// Contract: all start_tx()/set_rx() with times <= t must have been made before
// advance_to(t); times passed in must be >= the last advance_to() time.
// Nodes can safely run ahead to min(T + min_lookahead_us(), next_event_us())
// where T is the channel's current time (see docs/rf-channel.md).
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <vector>

#include "port_host/sim/orbit/frames.hpp"
#include "port_host/sim/rf/lora_airtime.hpp"

namespace swarmsat::sim::rf {

using NodeId = uint32_t;

// The channel's hash for its per-(transmission, receiver) draws.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Its top 53 bits as a uniform number in [0, 1).
inline double unit_uniform(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Which chip family the channel's radios are: it sets the time on air
// (lora_time_on_air_us or sx1280_time_on_air_us), the sensitivity table of
// the margin (sx1276_sensitivity_dbm or sx1280_sensitivity_dbm) and the
// lookahead. The UHF channel is sx1276, the S-band channel sx1280; they are
// separate RfChannel objects, so they never interfere.
enum class ChannelRadio : uint8_t { sx1276, sx1280 };

// A node's radio front end (antenna and losses are both directions).
struct RadioFrontEnd {
  double antenna_gain_dbi = 0.0;
  double cable_loss_db = 0.0;
  double noise_figure_db = 6.0;
};

// One transmission as the channel keeps it, and as receivers get it.
struct RfPacket {
  NodeId tx_node = 0;
  uint64_t tx_seq = 0;       // this node's transmission count (0, 1, ...)
  uint64_t start_us = 0;     // at the transmitter
  uint64_t end_us = 0;       // start + time on air, at the transmitter
  double frequency_hz = 0;
  LoraAirParams air;
  uint16_t sync_word = 0x12;  // SX1276 RegSyncWord, or the SX1280's 0x0944/0x0945
  double power_dbm = 0;      // at the transmitter's pin
  std::vector<uint8_t> payload;
};

// What a receiver got (also passed to the callback's arguments).
struct RxInfo {
  uint64_t at_us = 0;        // end of the packet at the receiver
  double distance_m = 0;     // at the transmission's start (true range, for ranging)
  double delay_s = 0;        // distance / c
};

class RfChannel {
 public:
  static constexpr uint64_t kNoEvent = std::numeric_limits<uint64_t>::max();
  static constexpr double kCaptureDb = 6.0;
  static constexpr double kDetectMarginDb = 3.0;
  static constexpr double kSameCarrierHz = 1000.0;

  // Position of a node (ECI, metres) at a simulated time; must be defined for
  // every node passed to start_tx/set_rx.
  using PositionFn = std::function<orbit::Vec3(NodeId, uint64_t t_us)>;
  // Optional extra gate (Earth blockage, a ground station's elevation mask):
  // false = no path from tx to rx at time t. Default: always a path.
  using PathFn = std::function<bool(NodeId tx, NodeId rx, uint64_t t_us)>;
  using RxCallback = std::function<void(NodeId receiver, const RfPacket& packet, double rssi_dbm,
                                        double snr_db, bool crc_ok, const RxInfo& info)>;

  RfChannel(uint64_t seed, PositionFn position, PathFn path = {}, ChannelRadio radio = ChannelRadio::sx1276);
  ChannelRadio radio() const { return radio_; }
  // The time on air of a packet on this channel.
  uint64_t time_on_air_us(const LoraAirParams& air, size_t payload_len) const;

  void set_front_end(NodeId node, const RadioFrontEnd& fe);
  const RadioFrontEnd& front_end(NodeId node);

  // A transmission starts at start_us; its time on air comes from
  // time_on_air_us(air, payload.size()). Ends the node's RX. Returns the
  // end time at the transmitter.
  uint64_t start_tx(NodeId node, uint64_t start_us, double frequency_hz, const LoraAirParams& air,
                    double power_dbm, std::vector<uint8_t> payload, uint16_t sync_word = 0x12);

  // The node's receiver state from now_us on: listening on (freq, sf, bw), or
  // not (sleep, standby, TX, another modem...).
  void set_rx(NodeId node, double frequency_hz, int spreading_factor, double bandwidth_hz,
              bool listening, uint64_t now_us);

  // Earliest time a reception may be reported (advance_to may then report
  // nothing, e.g. no one was listening); kNoEvent if none is pending.
  uint64_t next_event_us() const;

  // Reports, in time order (then tx node, tx seq, rx node), every reception
  // ending at or before t_us.
  // `missed`, when given, hears of every packet in reach of a receiver that
  // was not listening throughout (see not_listening()).
  using MissCallback = std::function<void(NodeId receiver, const RfPacket& packet, uint64_t at_us)>;
  void advance_to(uint64_t t_us, const RxCallback& cb, const MissCallback& missed = {});

  uint64_t now_us() const { return now_us_; }

  // The smallest delay from any transmission's start to any reception being
  // reported: the time on air of the shortest SX1276 packet at the fastest
  // setting (SF6, 500 kHz, CR 4/5, 6-symbol preamble, implicit header, no
  // CRC, 1 byte: 2336 µs) plus the smallest propagation delay (0: co-located
  // nodes are allowed).
  static uint64_t min_lookahead_us();
  // The same for a channel of `radio`: for the SX1280 the shortest packet at
  // SF5, 1625 kHz, CR 4/5, a 1-symbol preamble, implicit header, no CRC, 1
  // byte (15.25 symbols: 300 µs).
  static uint64_t min_lookahead_us(ChannelRadio radio);

  // Probability in [0, 1] that a reception is dropped on top of the physics.
  void set_injected_loss(double probability) { injected_loss_ = probability; }
  double injected_loss() const { return injected_loss_; }

  // Counters.
  uint64_t transmissions() const { return tx_count_; }
  uint64_t receptions_ok() const { return rx_ok_; }
  uint64_t receptions_crc_error() const { return rx_crc_error_; }
  uint64_t lost_collision() const { return lost_collision_; }
  uint64_t lost_half_duplex() const { return lost_half_duplex_; }
  uint64_t lost_injected() const { return lost_injected_; }
  // Packets in reach of a node (a path existed) that it did not hear whole
  // because it was not listening on their carrier and modulation throughout.
  uint64_t not_listening(NodeId node) const {
    auto it = nodes_.find(node);
    return it == nodes_.end() ? 0 : it->second.not_listening;
  }

 private:
  struct RxState {
    uint64_t since_us = 0;
    bool listening = false;
    double frequency_hz = 0;
    int sf = 0;
    double bw_hz = 0;
  };
  struct Node {
    RadioFrontEnd fe;
    uint64_t tx_seq = 0;
    std::vector<RxState> rx_history;               // increasing since_us
    std::vector<std::pair<uint64_t, uint64_t>> tx_windows;  // [start, end] of own TX
    uint64_t not_listening = 0;
  };
  struct Tx {
    RfPacket packet;
    uint64_t retire_us = 0;  // after this no arrival window of it is open anywhere
  };
  struct Pending {
    uint64_t at_us;
    uint64_t arrive_us;
    uint64_t tx_id;
    NodeId rx;
    double distance_m;
  };

  Node& node(NodeId id);
  bool listening_throughout(const Node& n, uint64_t from, uint64_t to, const RfPacket& p) const;
  static bool transmitting_during(const Node& n, uint64_t from, uint64_t to);
  double rx_power_dbm(const RfPacket& p, NodeId rx, double distance_m);
  double uniform(const RfPacket& p, NodeId rx, uint64_t salt = 0) const;
  void prune();

  uint64_t seed_;
  ChannelRadio radio_;
  PositionFn position_;
  PathFn path_;
  uint64_t now_us_ = 0;
  uint64_t next_tx_id_ = 0;
  std::map<NodeId, Node> nodes_;
  std::map<uint64_t, Tx> txs_;  // by global transmission id
  std::vector<Pending> pending_;

  double injected_loss_ = 0;
  uint64_t tx_count_ = 0, rx_ok_ = 0, rx_crc_error_ = 0, lost_collision_ = 0, lost_half_duplex_ = 0;
  uint64_t lost_injected_ = 0;
};

}  // namespace swarmsat::sim::rf
