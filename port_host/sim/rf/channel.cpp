#include "port_host/sim/rf/channel.hpp"

#include <algorithm>
#include <cmath>

#include "port_host/sim/rf/link_budget.hpp"
#include "port_host/sim/rf/lora_phy.hpp"

namespace swarmsat::sim::rf {
namespace {

// The fastest setting's shortest frame: CR 4/5, implicit header, no CRC.
LoraAirParams shortest_packet(int sf, double bw_hz, int preamble) {
  LoraAirParams p;
  p.spreading_factor = sf;
  p.bandwidth_hz = bw_hz;
  p.coding_rate = 1;
  p.preamble_symbols = preamble;
  p.implicit_header = true;
  p.crc_on = false;
  p.low_data_rate = false;
  return p;
}

bool same_carrier(double a, double b) { return std::abs(a - b) <= RfChannel::kSameCarrierHz; }

uint64_t delay_us(double distance_m) {
  return static_cast<uint64_t>(std::llround(propagation_delay_s(distance_m) * 1e6));
}

}  // namespace

RfChannel::RfChannel(uint64_t seed, PositionFn position, PathFn path, ChannelRadio radio)
    : seed_(seed), radio_(radio), position_(std::move(position)), path_(std::move(path)) {}

uint64_t RfChannel::time_on_air_us(const LoraAirParams& air, size_t payload_len) const {
  return radio_ == ChannelRadio::sx1280 ? sx1280_time_on_air_us(air, payload_len)
                                        : lora_time_on_air_us(air, payload_len);
}

RfChannel::Node& RfChannel::node(NodeId id) { return nodes_[id]; }

void RfChannel::set_front_end(NodeId id, const RadioFrontEnd& fe) { node(id).fe = fe; }

const RadioFrontEnd& RfChannel::front_end(NodeId id) { return node(id).fe; }

uint64_t RfChannel::min_lookahead_us() {
  return lora_time_on_air_us(shortest_packet(6, 500e3, 6), 1);  // + 0 µs of propagation
}

uint64_t RfChannel::min_lookahead_us(ChannelRadio radio) {
  if (radio == ChannelRadio::sx1276) return min_lookahead_us();
  return sx1280_time_on_air_us(shortest_packet(5, 1625e3, 1), 1);
}

uint64_t RfChannel::start_tx(NodeId id, uint64_t start_us, double frequency_hz, const LoraAirParams& air,
                             double power_dbm, std::vector<uint8_t> payload, uint16_t sync_word) {
  Node& n = node(id);
  // The modem leaves RX to transmit.
  if (!n.rx_history.empty() && n.rx_history.back().listening) {
    RxState off = n.rx_history.back();
    off.listening = false;
    off.since_us = start_us;
    set_rx(id, off.frequency_hz, off.sf, off.bw_hz, false, start_us);
  }
  const uint64_t tx_id = next_tx_id_++;
  Tx tx;
  tx.packet.tx_node = id;
  tx.packet.tx_seq = n.tx_seq++;
  tx.packet.start_us = start_us;
  tx.packet.end_us = start_us + time_on_air_us(air, payload.size());
  tx.packet.frequency_hz = frequency_hz;
  tx.packet.air = air;
  tx.packet.sync_word = sync_word;
  tx.packet.power_dbm = power_dbm;
  tx.packet.payload = std::move(payload);
  n.tx_windows.emplace_back(start_us, tx.packet.end_us);
  ++tx_count_;

  const orbit::Vec3 p_tx = position_(id, start_us);
  uint64_t max_delay = 0;
  for (const auto& [rx_id, rx_node] : nodes_) {
    (void)rx_node;
    if (rx_id == id) continue;
    const double d = orbit::norm(position_(rx_id, start_us) - p_tx);
    const uint64_t dl = delay_us(d);
    max_delay = std::max(max_delay, dl);
    pending_.push_back({tx.packet.end_us + dl, start_us + dl, tx_id, rx_id, d});
  }
  tx.retire_us = tx.packet.end_us + max_delay + 1;
  const uint64_t end = tx.packet.end_us;
  txs_.emplace(tx_id, std::move(tx));
  return end;
}

void RfChannel::set_rx(NodeId id, double frequency_hz, int sf, double bw_hz, bool listening, uint64_t now_us) {
  Node& n = node(id);
  RxState s{now_us, listening, frequency_hz, sf, bw_hz};
  auto it = std::upper_bound(n.rx_history.begin(), n.rx_history.end(), now_us,
                             [](uint64_t t, const RxState& r) { return t < r.since_us; });
  if (it != n.rx_history.begin()) {
    const RxState& prev = *(it - 1);
    const bool same = prev.listening == listening &&
                      (!listening || (prev.frequency_hz == frequency_hz && prev.sf == sf && prev.bw_hz == bw_hz));
    if (same && it == n.rx_history.end()) return;  // no change
  }
  n.rx_history.insert(it, s);
}

bool RfChannel::listening_throughout(const Node& n, uint64_t from, uint64_t to, const RfPacket& p) const {
  auto matches = [&](const RxState& r) {
    return r.listening && same_carrier(r.frequency_hz, p.frequency_hz) && r.sf == p.air.spreading_factor &&
           std::abs(r.bw_hz - p.air.bandwidth_hz) <= 1.0;
  };
  const RxState* at_from = nullptr;
  for (const RxState& r : n.rx_history) {
    if (r.since_us <= from) {
      at_from = &r;
    } else if (r.since_us < to) {
      if (!matches(r)) return false;
    } else {
      break;
    }
  }
  return at_from != nullptr && matches(*at_from);
}

bool RfChannel::transmitting_during(const Node& n, uint64_t from, uint64_t to) {
  for (const auto& [s, e] : n.tx_windows) {
    if (s <= to && e >= from) return true;
  }
  return false;
}

double RfChannel::rx_power_dbm(const RfPacket& p, NodeId rx, double distance_m) {
  const RadioFrontEnd& t = node(p.tx_node).fe;
  const RadioFrontEnd& r = node(rx).fe;
  LinkEnds ends{p.power_dbm, t.antenna_gain_dbi, t.cable_loss_db, r.antenna_gain_dbi, r.cable_loss_db};
  return received_power_dbm(ends, distance_m, p.frequency_hz);
}

double RfChannel::uniform(const RfPacket& p, NodeId rx, uint64_t salt) const {
  uint64_t h = splitmix64(seed_ ^ salt);
  h = splitmix64(h ^ p.tx_node);
  h = splitmix64(h ^ p.tx_seq);
  h = splitmix64(h ^ (static_cast<uint64_t>(rx) << 1));
  return unit_uniform(h);
}

uint64_t RfChannel::next_event_us() const {
  uint64_t best = kNoEvent;
  for (const Pending& p : pending_) best = std::min(best, p.at_us);
  return best;
}

void RfChannel::advance_to(uint64_t t_us, const RxCallback& cb, const MissCallback& missed) {
  std::vector<Pending> due;
  std::vector<Pending> keep;
  for (const Pending& p : pending_) (p.at_us <= t_us ? due : keep).push_back(p);
  pending_ = std::move(keep);
  std::sort(due.begin(), due.end(), [&](const Pending& a, const Pending& b) {
    const RfPacket& pa = txs_.at(a.tx_id).packet;
    const RfPacket& pb = txs_.at(b.tx_id).packet;
    if (a.at_us != b.at_us) return a.at_us < b.at_us;
    if (pa.tx_node != pb.tx_node) return pa.tx_node < pb.tx_node;
    if (pa.tx_seq != pb.tx_seq) return pa.tx_seq < pb.tx_seq;
    return a.rx < b.rx;
  });

  for (const Pending& pd : due) {
    const RfPacket& pkt = txs_.at(pd.tx_id).packet;
    Node& rx = node(pd.rx);
    if (transmitting_during(rx, pd.arrive_us, pd.at_us)) {
      ++lost_half_duplex_;
      continue;
    }
    if (path_ && !path_(pkt.tx_node, pd.rx, pkt.start_us)) continue;
    if (!listening_throughout(rx, pd.arrive_us, pd.at_us, pkt)) {
      ++rx.not_listening;  // in reach, but the receiver was off, elsewhere or late
      if (missed) missed(pd.rx, pkt, pd.at_us);
      continue;
    }

    const double rssi = rx_power_dbm(pkt, pd.rx, pd.distance_m);
    const double snr = snr_db(rssi, noise_floor_dbm(pkt.air.bandwidth_hz, rx.fe.noise_figure_db));
    const int sf = pkt.air.spreading_factor;
    const double bw = pkt.air.bandwidth_hz;
    const auto sensitivity =
        radio_ == ChannelRadio::sx1280 ? sx1280_sensitivity_dbm(sf, bw) : sx1276_sensitivity_dbm(sf, bw);
    const double margin = lora_margin_db(sf, rssi, snr, sensitivity);
    if (margin < -kDetectMarginDb) continue;  // preamble not detected

    // Collisions at this receiver: an overlapping arrival on the same carrier
    // and SF that is not at least kCaptureDb weaker than this one.
    bool collided = false;  // corrupted by an interferer within kCaptureDb
    bool captured_away = false;  // an interferer >= kCaptureDb stronger took the receiver
    bool synced_first = true;    // this arrival began before every within-6-dB interferer
    for (const auto& [oid, o] : txs_) {
      const RfPacket& op = o.packet;
      // A transmitter sends one packet at a time: its own back-to-back packets
      // never interfere (their arrival windows can touch by a microsecond of
      // changing delay, which is not an overlap on the air).
      if (oid == pd.tx_id || op.tx_node == pd.rx || op.tx_node == pkt.tx_node) continue;
      if (!same_carrier(op.frequency_hz, pkt.frequency_hz) ||
          op.air.spreading_factor != pkt.air.spreading_factor)
        continue;
      if (path_ && !path_(op.tx_node, pd.rx, op.start_us)) continue;
      const double od = orbit::norm(position_(pd.rx, op.start_us) - position_(op.tx_node, op.start_us));
      const uint64_t odl = delay_us(od);
      const uint64_t oa = op.start_us + odl, oe = op.end_us + odl;
      if (!(oa < pd.at_us && oe > pd.arrive_us)) continue;
      const double diff = rssi - rx_power_dbm(op, pd.rx, od);
      if (diff >= kCaptureDb) continue;  // captured: this one survives
      if (diff <= -kCaptureDb) {
        captured_away = true;
        break;
      }
      collided = true;
      if (oa < pd.arrive_us || (oa == pd.arrive_us && oid < pd.tx_id)) synced_first = false;
    }
    if (captured_away || collided) ++lost_collision_;
    // One report per receiver for a pile-up: the packet the receiver synced
    // on (the first to arrive), with a CRC error.
    if (captured_away || (collided && !synced_first)) continue;

    if (injected_loss_ > 0 && uniform(pkt, pd.rx, 0x1055u) < injected_loss_) {
      ++lost_injected_;
      continue;  // faded out: the receiver hears nothing
    }
    const double per = lora_packet_error_probability(margin, pkt.payload.size());
    const bool survived = lora_packet_survives(per, uniform(pkt, pd.rx));
    const bool crc_ok = survived && !collided;
    (crc_ok ? rx_ok_ : rx_crc_error_)++;
    cb(pd.rx, pkt, rssi, snr, crc_ok, RxInfo{pd.at_us, pd.distance_m, propagation_delay_s(pd.distance_m)});
  }
  now_us_ = std::max(now_us_, t_us);
  prune();
}

void RfChannel::prune() {
  uint64_t horizon = now_us_;
  for (const Pending& p : pending_) horizon = std::min(horizon, p.arrive_us);
  for (auto it = txs_.begin(); it != txs_.end();) {
    if (it->second.retire_us < horizon) {
      it = txs_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto& [id, n] : nodes_) {
    (void)id;
    std::erase_if(n.tx_windows, [&](const auto& w) { return w.second < horizon; });
    // Keep the state in effect at the horizon and everything after.
    size_t first = 0;
    for (size_t i = 0; i < n.rx_history.size(); ++i) {
      if (n.rx_history[i].since_us <= horizon) first = i;
    }
    if (first > 0) n.rx_history.erase(n.rx_history.begin(), n.rx_history.begin() + static_cast<long>(first));
  }
}

}  // namespace swarmsat::sim::rf
