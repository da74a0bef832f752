// The simulator's RF channel (issue 4, item 2): link budget, LoRa PHY
// (sensitivity, SNR limit, packet error curve) and the channel (timing,
// half-duplex, collisions and capture, determinism). docs/rf-channel.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include "port_host/sim/rf/channel.hpp"
#include "port_host/sim/rf/link_budget.hpp"
#include "port_host/sim/rf/lora_airtime.hpp"
#include "port_host/sim/rf/lora_phy.hpp"

namespace {

namespace rf = swarmsat::sim::rf;
using swarmsat::sim::orbit::Vec3;

constexpr double kF = 915e6;
constexpr double kPi = 3.14159265358979323846;

// --- link budget -------------------------------------------------------------

TEST(LinkBudget, FreeSpacePathLossAt915MHz1000km) {
  EXPECT_NEAR(rf::free_space_path_loss_db(1000e3, kF), 151.68, 0.05);
  // +20 dB per decade of distance and of frequency.
  EXPECT_NEAR(rf::free_space_path_loss_db(100e3, kF), 131.68, 0.05);
  EXPECT_NEAR(rf::free_space_path_loss_db(1000e3, 10 * kF) - rf::free_space_path_loss_db(1000e3, kF), 20.0,
              1e-9);
}

TEST(LinkBudget, NoiseFloorAt125kHzNf6) {
  EXPECT_NEAR(rf::noise_floor_dbm(125e3, 6.0), -117.03, 0.01);
  EXPECT_NEAR(rf::noise_floor_dbm(500e3, 6.0), -111.01, 0.01);
}

TEST(LinkBudget, ReceivedPowerAndSnr) {
  rf::LinkEnds e{30.0, 2.0, 1.0, 3.0, 0.5};  // 1 W, +2 dBi, 1 dB cable; +3 dBi, 0.5 dB cable
  const double p = rf::received_power_dbm(e, 1000e3, kF);
  EXPECT_NEAR(p, 30 + 2 + 3 - 1 - 0.5 - 151.68, 0.05);
  EXPECT_NEAR(rf::snr_db(p, rf::noise_floor_dbm(125e3, 6)), p + 117.03, 0.01);
  EXPECT_NEAR(rf::propagation_delay_s(299792458.0), 1.0, 1e-15);
}

// --- LoRa PHY ----------------------------------------------------------------

TEST(LoraPhy, Sx1276SensitivityTable) {
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(7, 125e3), -123);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(12, 125e3), -136);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(11, 125e3), -133);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(9, 250e3), -125);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(12, 250e3), -133);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(7, 500e3), -116);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(10, 500e3), -125);
  EXPECT_EQ(rf::sx1276_sensitivity_dbm(6, 500e3), -111);
  EXPECT_FALSE(rf::sx1276_sensitivity_dbm(7, 62.5e3).has_value());
  EXPECT_FALSE(rf::sx1276_sensitivity_dbm(13, 125e3).has_value());
  EXPECT_FALSE(rf::sx1276_sensitivity_dbm(5, 125e3).has_value());
}

TEST(LoraPhy, SnrLimitPerSf) {
  EXPECT_DOUBLE_EQ(rf::lora_snr_limit_db(7), -7.5);
  EXPECT_DOUBLE_EQ(rf::lora_snr_limit_db(8), -10.0);
  EXPECT_DOUBLE_EQ(rf::lora_snr_limit_db(10), -15.0);
  EXPECT_DOUBLE_EQ(rf::lora_snr_limit_db(12), -20.0);
  EXPECT_DOUBLE_EQ(rf::lora_snr_limit_db(6), -5.0);
}

TEST(LoraPhy, PacketErrorIsMonotoneAndScaledForLength) {
  double prev = 1.0;
  for (double m = -6.0; m <= 6.0; m += 0.05) {
    const double per = rf::lora_packet_error_probability(m, 45);
    EXPECT_LE(per, prev) << m;
    EXPECT_GE(per, 0.0);
    EXPECT_LE(per, 1.0);
    prev = per;
  }
  EXPECT_NEAR(rf::lora_packet_error_probability(0.0, 32), 0.5, 1e-12);
  EXPECT_GT(rf::lora_packet_error_probability(-3.0, 32), 0.99);
  EXPECT_GT(rf::lora_packet_error_probability(-3.0, 10), 0.97);
  EXPECT_LT(rf::lora_packet_error_probability(3.0, 255), 1e-3);
  // ~1 dB wide: 90 % -> 10 % between about -0.55 and +0.55 dB for the reference length.
  EXPECT_NEAR(rf::lora_packet_error_probability(-0.549, 32), 0.9, 0.01);
  EXPECT_NEAR(rf::lora_packet_error_probability(0.549, 32), 0.1, 0.01);
  // Longer packets fail more often at the same margin.
  EXPECT_GT(rf::lora_packet_error_probability(1.0, 200), rf::lora_packet_error_probability(1.0, 20));
  EXPECT_TRUE(rf::lora_packet_survives(0.3, 0.3));
  EXPECT_FALSE(rf::lora_packet_survives(0.3, 0.29));
}

TEST(LoraPhy, MarginUsesTheTighterOfSnrAndSensitivity) {
  // SF7/125: noise -117.03 (NF 6), SNR limit -7.5 -> SNR-margin = rssi + 124.53,
  // table margin = rssi + 123; the smaller wins.
  const double rssi = -120.0;
  const double snr = rssi - rf::noise_floor_dbm(125e3, 6.0);
  EXPECT_NEAR(rf::lora_margin_db(7, 125e3, rssi, snr), 3.0, 1e-9);
  // At 62.5 kHz there is no table entry: only the SNR term.
  EXPECT_NEAR(rf::lora_margin_db(7, 62.5e3, rssi, 0.0), 7.5, 1e-9);
}

// --- channel -----------------------------------------------------------------

rf::LoraAirParams air(int sf = 7, double bw = 125e3) {
  rf::LoraAirParams p;
  p.spreading_factor = sf;
  p.bandwidth_hz = bw;
  p.coding_rate = 1;
  p.preamble_symbols = 8;
  p.crc_on = true;
  p.low_data_rate = sf >= 11 && bw <= 125e3;
  return p;
}

struct Heard {
  uint64_t at_us;
  rf::NodeId rx;
  rf::NodeId tx;
  uint64_t tx_seq;
  double rssi, snr;
  bool crc_ok;
  double distance_m;
  bool operator==(const Heard&) const = default;
};

// Static nodes on the x axis.
struct World {
  std::map<rf::NodeId, Vec3> pos;
  std::vector<Heard> heard;
  rf::RfChannel ch;

  explicit World(uint64_t seed = 1)
      : ch(seed, [this](rf::NodeId n, uint64_t) { return pos.at(n); }) {}
  void place(rf::NodeId n, double x_m) {
    pos[n] = Vec3{x_m, 0, 0};
    ch.set_front_end(n, rf::RadioFrontEnd{0.0, 0.0, 6.0});
  }
  void run_to(uint64_t t) {
    ch.advance_to(t, [this](rf::NodeId rx, const rf::RfPacket& p, double rssi, double snr, bool ok,
                            const rf::RxInfo& info) {
      heard.push_back({info.at_us, rx, p.tx_node, p.tx_seq, rssi, snr, ok, info.distance_m});
    });
  }
  void listen(rf::NodeId n, uint64_t t, int sf = 7, double bw = 125e3, double f = kF) {
    ch.set_rx(n, f, sf, bw, true, t);
  }
};

uint64_t delay_us(double d) { return static_cast<uint64_t>(std::llround(d / rf::kSpeedOfLight * 1e6)); }

TEST(RfChannel, ReceptionAtStartPlusTimeOnAirPlusDistanceOverC) {
  World w;
  w.place(0, 0);
  w.place(1, 100e3);
  w.listen(1, 0);
  const std::vector<uint8_t> payload(10, 0xAB);
  const uint64_t toa = rf::lora_time_on_air_us(air(), payload.size());
  ASSERT_EQ(toa, 41216u);  // hardware-facts §2 vector
  const uint64_t end = w.ch.start_tx(0, 1000, kF, air(), 20.0, payload);
  EXPECT_EQ(end, 1000 + toa);
  const uint64_t expect_at = 1000 + toa + delay_us(100e3);
  EXPECT_EQ(delay_us(100e3), 334u);
  EXPECT_EQ(w.ch.next_event_us(), expect_at);
  w.run_to(expect_at - 1);
  EXPECT_TRUE(w.heard.empty());
  w.run_to(expect_at);
  ASSERT_EQ(w.heard.size(), 1u);
  EXPECT_EQ(w.heard[0].at_us, expect_at);
  EXPECT_EQ(w.heard[0].rx, 1u);
  EXPECT_EQ(w.heard[0].tx, 0u);
  EXPECT_TRUE(w.heard[0].crc_ok);
  EXPECT_NEAR(w.heard[0].rssi, 20.0 - 131.68, 0.05);
  EXPECT_NEAR(w.heard[0].snr, 20.0 - 131.68 + 117.03, 0.06);
  EXPECT_DOUBLE_EQ(w.heard[0].distance_m, 100e3);
  EXPECT_EQ(w.ch.next_event_us(), rf::RfChannel::kNoEvent);
  EXPECT_EQ(w.ch.receptions_ok(), 1u);
}

TEST(RfChannel, ReceiverMustListenOnTheSameSettingsForTheWholePacket) {
  const std::vector<uint8_t> payload(10, 1);
  const uint64_t toa = rf::lora_time_on_air_us(air(), payload.size());
  const uint64_t d = delay_us(100e3);
  struct Case {
    const char* name;
    int sf;
    double bw, f;
    uint64_t listen_from;
    int64_t stop_at;  // -1: keeps listening
    bool heard;
  };
  const Case cases[] = {
      {"listening", 7, 125e3, kF, 0, -1, true},
      {"starts exactly at arrival", 7, 125e3, kF, 1000 + d, -1, true},
      {"starts after arrival", 7, 125e3, kF, 1000 + d + 1, -1, false},
      {"stops mid-packet", 7, 125e3, kF, 0, static_cast<int64_t>(1000 + d + toa / 2), false},
      {"stops at the end", 7, 125e3, kF, 0, static_cast<int64_t>(1000 + d + toa), true},
      {"other SF", 8, 125e3, kF, 0, -1, false},
      {"other BW", 7, 250e3, kF, 0, -1, false},
      {"other carrier", 7, 125e3, kF + 200e3, 0, -1, false},
  };
  for (const Case& c : cases) {
    World w;
    w.place(0, 0);
    w.place(1, 100e3);
    w.listen(1, c.listen_from, c.sf, c.bw, c.f);
    w.ch.start_tx(0, 1000, kF, air(), 20.0, payload);
    if (c.stop_at >= 0) w.ch.set_rx(1, c.f, c.sf, c.bw, false, static_cast<uint64_t>(c.stop_at));
    w.run_to(1'000'000);
    EXPECT_EQ(w.heard.size(), c.heard ? 1u : 0u) << c.name;
  }
}

TEST(RfChannel, HalfDuplexLosesPacketsArrivingWhileTransmitting) {
  World w;
  w.place(0, 0);
  w.place(1, 100e3);
  w.listen(0, 0);
  w.listen(1, 0);
  const std::vector<uint8_t> payload(10, 1);
  w.ch.start_tx(0, 1000, kF, air(), 20.0, payload);
  w.ch.start_tx(1, 20000, kF, air(), 20.0, payload);  // 1 transmits while 0's packet arrives
  w.run_to(1'000'000);
  // Neither hears the other: 1 was transmitting during 0's packet, 0 was
  // transmitting when 1's packet began to arrive (and 1's start_tx ended its RX).
  EXPECT_TRUE(w.heard.empty());
  EXPECT_EQ(w.ch.lost_half_duplex(), 2u);

  // Once 1 is back in RX after its own packet, it hears the next one.
  w.listen(1, 1'000'000);
  w.ch.start_tx(0, 1'100'000, kF, air(), 20.0, payload);
  w.run_to(2'000'000);
  ASSERT_EQ(w.heard.size(), 1u);
  EXPECT_EQ(w.heard[0].rx, 1u);
}

TEST(RfChannel, EqualPowerCollisionCorruptsBoth) {
  World w;
  w.place(0, -100e3);
  w.place(1, 0);  // receiver in the middle
  w.place(2, 100e3);
  w.listen(1, 0);
  const std::vector<uint8_t> payload(10, 1);
  w.ch.start_tx(0, 1000, kF, air(), 20.0, payload);
  w.ch.start_tx(2, 11000, kF, air(), 20.0, payload);  // overlaps
  w.run_to(1'000'000);
  // The receiver reports only the packet it synced on (the first), with a
  // CRC error; both count as lost to a collision.
  ASSERT_EQ(w.heard.size(), 1u);
  EXPECT_EQ(w.heard[0].tx, 0u);
  EXPECT_FALSE(w.heard[0].crc_ok);
  EXPECT_EQ(w.ch.lost_collision(), 2u);
}

TEST(RfChannel, CaptureTheStrongerSurvivesWhenSixDbAbove) {
  // 10 km vs 100 km: 20 dB apart.
  World w;
  w.place(1, 0);
  w.place(0, 10e3);
  w.place(2, -100e3);
  w.listen(1, 0);
  const std::vector<uint8_t> payload(10, 1);
  w.ch.start_tx(2, 1000, kF, air(), 20.0, payload);
  w.ch.start_tx(0, 11000, kF, air(), 20.0, payload);
  w.run_to(1'000'000);
  // The stronger (later) one is received; the weaker is not reported.
  ASSERT_EQ(w.heard.size(), 1u);
  EXPECT_EQ(w.heard[0].tx, 0u);
  EXPECT_TRUE(w.heard[0].crc_ok);

  // Just under 6 dB (a factor 1.99 in distance = 5.98 dB): both corrupted.
  World v;
  v.place(1, 0);
  v.place(0, 10e3);
  v.place(2, -19.9e3);
  v.listen(1, 0);
  v.ch.start_tx(2, 1000, kF, air(), 20.0, payload);
  v.ch.start_tx(0, 11000, kF, air(), 20.0, payload);
  v.run_to(1'000'000);
  ASSERT_EQ(v.heard.size(), 1u);
  EXPECT_EQ(v.heard[0].tx, 2u);  // the first to arrive, corrupted
  EXPECT_FALSE(v.heard[0].crc_ok);
  // 6.02 dB (factor 2.0): the stronger survives.
  World u;
  u.place(1, 0);
  u.place(0, 10e3);
  u.place(2, -20.01e3);
  u.listen(1, 0);
  u.ch.start_tx(2, 1000, kF, air(), 20.0, payload);
  u.ch.start_tx(0, 11000, kF, air(), 20.0, payload);
  u.run_to(1'000'000);
  ASSERT_EQ(u.heard.size(), 1u);
  EXPECT_EQ(u.heard[0].tx, 0u);
  EXPECT_TRUE(u.heard[0].crc_ok);
}

TEST(RfChannel, NoCollisionAcrossSpreadingFactorsOrCarriersOrWithoutOverlap) {
  const std::vector<uint8_t> payload(10, 1);
  {  // other SF on the same carrier: orthogonal
    World w;
    w.place(0, -100e3);
    w.place(1, 0);
    w.place(2, 100e3);
    w.listen(1, 0);
    w.ch.start_tx(0, 1000, kF, air(7), 20.0, payload);
    w.ch.start_tx(2, 11000, kF, air(9), 20.0, payload);
    w.run_to(1'000'000);
    ASSERT_EQ(w.heard.size(), 1u);
    EXPECT_TRUE(w.heard[0].crc_ok);
  }
  {  // back to back, no overlap
    World w;
    w.place(0, -100e3);
    w.place(1, 0);
    w.place(2, 100e3);
    w.listen(1, 0);
    const uint64_t end = w.ch.start_tx(0, 1000, kF, air(), 20.0, payload);
    w.ch.start_tx(2, end + 1, kF, air(), 20.0, payload);
    w.run_to(1'000'000);
    ASSERT_EQ(w.heard.size(), 2u);
    EXPECT_TRUE(w.heard[0].crc_ok);
    EXPECT_TRUE(w.heard[1].crc_ok);
  }
}

TEST(RfChannel, WeakPacketsAreNotDetectedAndPathGateBlocks) {
  const std::vector<uint8_t> payload(10, 1);
  World w;
  w.place(0, 0);
  w.place(1, 5000e3);  // SF7/125 at 0 dBm over 5000 km: far below sensitivity
  w.listen(1, 0);
  w.ch.start_tx(0, 1000, kF, air(), 0.0, payload);
  w.run_to(10'000'000);
  EXPECT_TRUE(w.heard.empty());

  std::map<rf::NodeId, Vec3> pos{{0, {0, 0, 0}}, {1, {100e3, 0, 0}}};
  rf::RfChannel ch(
      7, [&](rf::NodeId n, uint64_t) { return pos.at(n); },
      [](rf::NodeId, rf::NodeId, uint64_t) { return false; });
  ch.set_front_end(0, {});
  ch.set_front_end(1, {});
  ch.set_rx(1, kF, 7, 125e3, true, 0);
  ch.start_tx(0, 1000, kF, air(), 20.0, payload);
  int n = 0;
  ch.advance_to(10'000'000, [&](auto...) { ++n; });
  EXPECT_EQ(n, 0);
}

// Many packets at the edge of sensitivity: about half get through, the same
// ones for the same seed whatever order the nodes' calls are interleaved in.
std::vector<Heard> marginal_run(uint64_t seed, bool reversed) {
  World w(seed);
  // rssi = -123 dBm at SF7/125 (margin 0) with 0 dBm and 0 dBi.
  const double lambda = rf::kSpeedOfLight / kF;
  const double d = lambda / (4 * kPi) * std::pow(10.0, 123.0 / 20.0);
  w.place(0, 0);
  w.place(1, -d);
  w.place(2, d);
  w.place(3, 3 * d);  // listens too, but everyone is >= 6 dB below its threshold
  const std::vector<uint8_t> payload(32, 7);
  for (uint64_t k = 0; k < 400; ++k) {
    const uint64_t t = k * 100'000;
    // Node 1 and node 2 transmit in alternate slots; node 0 listens.
    if (k == 0) {
      w.listen(0, 0);
      w.listen(3, 0);
    }
    auto tx1 = [&] {
      if (k % 2 == 0) w.ch.start_tx(1, t, kF, air(), 0.0, payload);
    };
    auto tx2 = [&] {
      if (k % 2 == 1) {
        w.ch.start_tx(2, t, kF, air(), 0.0, payload);
      }
    };
    if (reversed) {
      tx2();
      tx1();
    } else {
      tx1();
      tx2();
    }
    // Transmitters return to RX after their packet (not heard by anyone in range).
    w.run_to(t + 99'000);
    if (k % 2 == 0) w.listen(1, t + 99'000);
    else w.listen(2, t + 99'000);
  }
  w.run_to(100'000'000);
  return w.heard;
}

TEST(RfChannel, DeterministicWithASeed) {
  const auto a = marginal_run(42, false);
  const auto b = marginal_run(42, true);
  const auto c = marginal_run(43, false);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  size_t ok = 0, at0 = 0;
  for (const Heard& h : a) {
    if (h.rx != 0) continue;
    ++at0;
    ok += h.crc_ok ? 1 : 0;
  }
  EXPECT_EQ(at0, 400u);  // all detected (margin 0 > -3 dB) ...
  EXPECT_GT(ok, 140u);   // ... about half pass the PER draw
  EXPECT_LT(ok, 260u);
}

TEST(RfChannel, MinLookahead) {
  EXPECT_EQ(rf::RfChannel::min_lookahead_us(), 2336u);
  // The beacon setting (SF7, BW 500 kHz, CR 4/8, 45 bytes) is far slower.
  rf::LoraAirParams b = air(7, 500e3);
  b.coding_rate = 4;
  EXPECT_GT(rf::lora_time_on_air_us(b, 45), rf::RfChannel::min_lookahead_us());
  // Receptions are never reported earlier than start + lookahead.
  World w;
  w.place(0, 0);
  w.place(1, 0.5);  // co-located
  w.listen(1, 0);
  rf::LoraAirParams fast;
  fast.spreading_factor = 6;
  fast.bandwidth_hz = 500e3;
  fast.preamble_symbols = 6;
  fast.implicit_header = true;
  fast.crc_on = false;
  w.ch.set_rx(1, kF, 6, 500e3, true, 0);
  w.ch.start_tx(0, 5000, kF, fast, 0.0, std::vector<uint8_t>(1, 0));
  EXPECT_GE(w.ch.next_event_us(), 5000 + rf::RfChannel::min_lookahead_us());
  w.run_to(1'000'000);
  ASSERT_EQ(w.heard.size(), 1u);
  EXPECT_EQ(w.heard[0].at_us, 5000 + rf::RfChannel::min_lookahead_us());
}

}  // namespace
