// The S-band channel of the simulator's radio world (issue 7, item 2): two
// SX1280 models, driven by raw SPI commands, on satellites of the RF world.
// A LoRa packet crosses the S-band channel with the SX1280's time on air and
// the propagation delay; out of range nothing arrives; UHF and S-band never
// hear each other; ranging between two satellites on truth orbits gives the
// true distance through the master's affine error and the model's noise
// law, and a request beyond the link budget times out in the model.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "port_host/sim/devices/sx1280_model.hpp"
#include "port_host/sim/power/loads.hpp"
#include "port_host/sim/rf/link_budget.hpp"
#include "port_host/sim/rf/lora_airtime.hpp"
#include "port_host/sim/rf/lora_phy.hpp"
#include "port_host/sim/rf_world.hpp"
#include "port_host/sim/scenario.hpp"

namespace rf = swarmsat::sim::rf;
using swarmsat::sim::parse_scenario;
using swarmsat::sim::RfWorld;
using swarmsat::sim::SatDelivery;
using swarmsat::sim::Scenario;
using swarmsat::sim::Sx1276Model;
using swarmsat::sim::Sx1280Model;

namespace {

using Bytes = std::vector<uint8_t>;
constexpr uint16_t kIrqTxDone = 0x0001, kIrqRxDone = 0x0002, kIrqCrcError = 0x0040;
constexpr uint16_t kIrqMasterResultValid = 0x0200, kIrqMasterTimeout = 0x0400;
constexpr uint8_t kLora = 1, kRanging = 2;
constexpr uint8_t kSf5 = 5, kSf10 = 10, kBw1625 = 0x0A, kBw812 = 0x18;

// Satellites in one 525 km orbit at the given true anomalies (18 km per
// 0.15 deg), each with an SX1280 (and `extra_devices`); the first one's
// scenario "sband" field is `sband_a`.
std::string sats(const std::vector<double>& nu_deg, const std::string& model = "two_body_j2",
                 const std::string& sband_a = "{}", const std::string& extra_devices = "") {
  std::string nodes;
  for (size_t i = 0; i < nu_deg.size(); ++i) {
    const std::string name(1, static_cast<char>('a' + i));
    nodes += std::string(i ? "," : "") + R"({"name":")" + name + R"(","devices":["sx1280")" + extra_devices +
             R"(],"orbit":{"altitude_km":525,"true_anomaly_deg":)" + std::to_string(nu_deg[i]) + R"(,"model":")" +
             model + R"("},"sband":)" + (i == 0 ? sband_a : "{}") + "}";
  }
  return R"({"duration_s":60,"seed":7,"nodes":[)" + nodes + "]}";
}

// Two of them, `sep_deg` apart.
std::string two_sats(double sep_deg, const std::string& model = "two_body_j2", const std::string& sband_a = "{}",
                     const std::string& extra_devices = "") {
  return sats({0.0, sep_deg}, model, sband_a, extra_devices);
}

std::string out_dir() {
  const std::string d = "/tmp/swarmsat-test-sband-" + std::to_string(::getpid());
  std::filesystem::create_directories(d);
  return d;
}

Bytes payload(size_t n) {
  Bytes v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(7 + 31 * i);
  return v;
}

// The RF world with one SX1280 model per node, on a common clock: models'
// events and the world's receptions and ranging steps in time order.
class Bench {
 public:
  explicit Bench(const Scenario& s, uint64_t end_us = 60000000)
      : world_(s, end_us, out_dir(), [this](uint64_t, size_t, const std::string&, const std::string&,
                                            const std::string& text) { log.push_back(text); }) {
    for (size_t i = 0; i < s.nodes.size(); ++i) {
      m.push_back(std::make_unique<Sx1280Model>(swarmsat::sim::sband_model_params(s.nodes[i].sband, 1000 + i)));
      Sx1280Model& x = *m.back();
      x.set_tx_listener([this, i](const Sx1280Model::TxFrame& f) { world_.on_sband_tx(i, f); });
      x.set_rx_listener([this, i](uint64_t t, const Sx1280Model::RxState& st) { world_.on_sband_rx_state(i, t, st); });
      x.set_ranging_request_listener([this, i](const Sx1280Model::RangingRequest& r) {
        requests.push_back(r);
        world_.on_ranging_request(i, r);
      });
      x.set_dio1_listener([this, i](uint64_t t, bool level) {
        if (level) dio1_at[i] = t;
      });
      world_.attach_sband(i, &x);
    }
    dio1_at.assign(s.nodes.size(), 0);
  }
  RfWorld& world() { return world_; }

  void run_to(uint64_t t) {
    for (int guard = 0; guard < 100000; ++guard) {
      uint64_t next = world_.next_event_us();
      for (const auto& x : m) next = std::min(next, x->next_event_us());
      if (next > t) break;
      step(next);
    }
    step(t);
  }
  // One command, after BUSY fell (in simulated time).
  void cmd(size_t i, const Bytes& tx) {
    for (int guard = 0; guard < 100 && m[i]->busy(); ++guard) run_to(m[i]->next_event_us());
    Bytes rx(tx.size(), 0);
    m[i]->transfer(now, tx.data(), rx.data(), tx.size());
  }
  void write_reg(size_t i, uint16_t addr, std::initializer_list<uint8_t> v) {
    Bytes tx{0x18, static_cast<uint8_t>(addr >> 8), static_cast<uint8_t>(addr)};
    tx.insert(tx.end(), v.begin(), v.end());
    cmd(i, tx);
  }
  // Packet type, 2400 MHz, SF/BW, CR 4/5, preamble 12, explicit header, CRC
  // on, +13 dBm, every IRQ on DIO1.
  void configure(size_t i, uint8_t type, uint8_t sf, uint8_t bw, uint8_t len) {
    cmd(i, {0x80, 0x00});
    cmd(i, {0x8A, type});
    cmd(i, {0x86, 0xB8, 0x9D, 0x8A});
    cmd(i, {0x8F, 0x00, 0x00});
    cmd(i, {0x8B, static_cast<uint8_t>(sf << 4), bw, 0x01});
    write_reg(i, 0x0925, {static_cast<uint8_t>(sf <= 6 ? 0x1E : sf <= 8 ? 0x37 : 0x32)});
    cmd(i, {0x8C, 0x0C, 0x00, len, 0x20, 0x40, 0x00, 0x00});
    cmd(i, {0x8E, 31, 0xE0});
    cmd(i, {0x8D, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0});
  }
  void send(size_t i, const Bytes& payload) {
    Bytes w{0x1A, 0x00};
    w.insert(w.end(), payload.begin(), payload.end());
    cmd(i, w);
    cmd(i, {0x97, 0xFF, 0xFF});
    cmd(i, {0x83, 0x00, 0x00, 0x00});
  }
  void listen(size_t i) {
    cmd(i, {0x97, 0xFF, 0xFF});
    cmd(i, {0x82, 0x02, 0xFF, 0xFF});  // continuous
  }
  // Ranging roles: the slave at `addr` (32-bit check), the master asking `addr`.
  void slave(size_t i, uint32_t addr) {
    configure(i, kRanging, kSf10, kBw812, 0);
    write_reg(i, 0x0916, {uint8_t(addr >> 24), uint8_t(addr >> 16), uint8_t(addr >> 8), uint8_t(addr)});
    write_reg(i, 0x0931, {0xC0});
    cmd(i, {0xA3, 0x00});
    listen(i);
  }
  void master(size_t i, uint32_t addr) {
    configure(i, kRanging, kSf10, kBw812, 0);
    write_reg(i, 0x0912, {uint8_t(addr >> 24), uint8_t(addr >> 16), uint8_t(addr >> 8), uint8_t(addr)});
    cmd(i, {0xA3, 0x01});
  }
  // Both on the crosslink setting (SF5, 1625 kHz), b listening, then a sends
  // a `len`-byte packet.
  void packet_from_a(size_t len) {
    configure(0, kLora, kSf5, kBw1625, static_cast<uint8_t>(len));
    configure(1, kLora, kSf5, kBw1625, static_cast<uint8_t>(len));
    listen(1);
    run_to(5000);
    send(0, payload(len));
  }
  // The true distance between the two nodes at t.
  double distance_m(uint64_t t) {
    return swarmsat::sim::orbit::norm(world_.position_of(1, t) - world_.position_of(0, t));
  }
  void start_ranging(size_t i) {
    cmd(i, {0x97, 0xFF, 0xFF});
    cmd(i, {0x83, 0x00, 0x00, 0x00});
  }
  // One exchange: `slaves` listen at `addr`, node 0 asks for `ask`; runs to
  // just past the master's deadline.
  Sx1280Model::RangingRequest range_once(std::initializer_list<size_t> slaves, uint32_t addr, uint32_t ask) {
    for (size_t i : slaves) slave(i, addr);
    master(0, ask);
    run_to(10000);
    start_ranging(0);
    const Sx1280Model::RangingRequest r = requests.back();
    run_to(r.response_deadline_us + 10);
    return r;
  }
  // The master's outcome: MasterResultValid or MasterTimeout.
  uint16_t master_outcome() const { return m[0]->irq_status() & (kIrqMasterResultValid | kIrqMasterTimeout); }

  uint64_t now = 1000;
  std::vector<std::unique_ptr<Sx1280Model>> m;
  std::vector<uint64_t> dio1_at;
  std::vector<Sx1280Model::RangingRequest> requests;
  std::vector<SatDelivery> delivered;
  std::vector<std::string> log;

 private:
  void step(uint64_t t) {
    now = std::max(now, t);
    for (const auto& x : m) x->advance_to(now);
    for (const SatDelivery& d : world_.advance_to(now)) {
      delivered.push_back(d);
      if (d.sband) m[d.node]->deliver(d.at_us, d.payload, d.rssi_dbm, d.snr_db, d.crc_ok);
    }
  }
  RfWorld world_;
};

}  // namespace

TEST(SbandAirtime, Sx1280FormMatchesTheVectorsAndTheSx127xFormFromSf7) {
  rf::LoraAirParams p;
  p.coding_rate = 1;
  p.preamble_symbols = 12;
  p.spreading_factor = 10;
  p.bandwidth_hz = 1625e3;
  EXPECT_NEAR(rf::sx1280_time_on_air_s(p, 16) * 1e3, 27.884, 0.001);  // hardware-facts §2
  p.spreading_factor = 7;
  p.bandwidth_hz = 812.5e3;
  EXPECT_NEAR(rf::sx1280_time_on_air_s(p, 64) * 1e3, 18.786, 0.001);
  p.spreading_factor = 5;
  p.bandwidth_hz = 1625e3;
  EXPECT_DOUBLE_EQ(rf::sx1280_packet_symbols(p, 10), 51.25);
  EXPECT_EQ(rf::sx1280_time_on_air_us(p, 10), 1009u);
  // SF7..12: the SX127x form with LDRO exactly when SF >= 11; the model
  // uses the shared function.
  for (int sf = 5; sf <= 12; ++sf)
    for (double bw : {203125.0, 406250.0, 812500.0, 1625000.0})
      for (size_t len : {1u, 10u, 64u, 255u}) {
        p.spreading_factor = sf;
        p.bandwidth_hz = bw;
        p.low_data_rate = false;
        EXPECT_EQ(Sx1280Model::time_on_air_us(p, len), rf::sx1280_time_on_air_us(p, len));
        if (sf < 7) continue;
        rf::LoraAirParams q = p;
        q.low_data_rate = sf >= 11;
        EXPECT_DOUBLE_EQ(rf::sx1280_time_on_air_s(p, len), rf::lora_time_on_air_s(q, len)) << sf << " " << len;
      }
}

TEST(SbandPhy, Sx1280SensitivityFollowsTheExpressLrsPointsAndTheFormula) {
  EXPECT_DOUBLE_EQ(*rf::sx1280_sensitivity_dbm(5, 812500), -105);
  EXPECT_DOUBLE_EQ(*rf::sx1280_sensitivity_dbm(8, 812500), -115);
  EXPECT_NEAR(*rf::sx1280_sensitivity_dbm(5, 1625000), -102.0, 0.02);
  EXPECT_NEAR(*rf::sx1280_sensitivity_dbm(12, 203125), -130.9, 0.05);  // datasheet: "down to -132"
  EXPECT_NEAR(*rf::sx1280_sensitivity_dbm(10, 812500), -119.9, 0.05);
  EXPECT_FALSE(rf::sx1280_sensitivity_dbm(4, 812500));
  EXPECT_FALSE(rf::sx1280_sensitivity_dbm(7, 500000));
  EXPECT_EQ(rf::RfChannel::min_lookahead_us(rf::ChannelRadio::sx1280), 300u);
}

TEST(SbandScenario, FieldsParseAndBadOnesAreNamed) {
  const Scenario s = parse_scenario(two_sats(0.15, "two_body_j2",
                                             R"({"external_pa_db":10,"antenna_gain_dbi":5,"cable_loss_db":1,
                                                 "noise_figure_db":4,"ranging_scale":1.001,"ranging_offset_m":-3})"),
                                    "t");
  const auto& b = s.nodes[0].sband;
  EXPECT_EQ(b.external_pa_db, 10);
  EXPECT_EQ(b.antenna_gain_dbi, 5);
  EXPECT_EQ(b.noise_figure_db, 4);
  EXPECT_TRUE(b.has_ranging_scale && b.has_ranging_offset);
  const auto e = swarmsat::sim::sband_ranging_error(b, 99);
  EXPECT_EQ(e.scale, 1.001);
  EXPECT_EQ(e.offset_m, -3);
  // Defaults: +14 dB PA (0.5 W from +13 dBm); a small draw per unit, the
  // same for the same seed.
  const auto& d = s.nodes[1].sband;
  EXPECT_EQ(d.external_pa_db, 14);
  const auto e1 = swarmsat::sim::sband_ranging_error(d, 1), e2 = swarmsat::sim::sband_ranging_error(d, 2);
  EXPECT_EQ(e1.offset_m, swarmsat::sim::sband_ranging_error(d, 1).offset_m);
  EXPECT_NE(e1.offset_m, e2.offset_m);
  for (const auto& x : {e1, e2}) {
    EXPECT_LE(std::fabs(x.scale - 1.0), 1e-3);
    EXPECT_LE(std::fabs(x.offset_m), 20.0);
  }
  auto msg = [](const std::string& j) {
    try {
      parse_scenario(j, "t");
    } catch (const std::runtime_error& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","sband":{}}]})").find("no device \"sx1280\""), std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["sx1280"],"sband":{"gain":1}}]})").find("unknown field 'gain'"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["sx1280"],"sband":{"ranging_scale":2}}]})")
                .find("sband.ranging_scale must be within"),
            std::string::npos);
  EXPECT_NE(msg(R"({"nodes":[{"name":"a","devices":["sx1280","sx1280"]}]})").find("repeats"), std::string::npos);
}

TEST(SbandScenario, TheExternalPaDrawsWithinTheSx1280LoadWhileItTransmits) {
  const Scenario s = parse_scenario(R"({"nodes":[{"name":"a","devices":["sx1280"],"power":{}}]})", "t");
  const swarmsat::sim::power::LoadSpec& spec = s.nodes[0].power.loads;
  EXPECT_EQ(spec.sband_external_pa_db, 14);  // copied from sband.external_pa_db
  swarmsat::sim::power::LoadSet loads(spec);
  loads.power_on_defaults();
  using swarmsat::sim::power::LoadSet;
  using swarmsat::sim::power::RadioState;
  loads.set_sx1280(RadioState::rx, 13);
  EXPECT_DOUBLE_EQ(loads.device_ma(LoadSet::kSx1280), spec.sx1280_rx_ma);
  loads.set_sx1280(RadioState::tx, 13);
  const double pa = std::pow(10.0, 2.7) / (spec.sband_pa_efficiency * spec.rail_v);  // +27 dBm
  EXPECT_NEAR(loads.device_ma(LoadSet::kSx1280), 24.0 + pa, 1e-9);
  EXPECT_EQ(loads.device_ma(LoadSet::kUhfPa), 0.0);
}

TEST(SbandChannel, PacketArrivesAfterItsTimeOnAirAndThePropagationDelay) {
  Bench b(parse_scenario(two_sats(0.15), "t"));
  b.packet_from_a(10);
  b.run_to(20000);
  ASSERT_EQ(b.m[0]->transmissions().size(), 1u);
  const Sx1280Model::TxFrame& f = b.m[0]->transmissions()[0];
  EXPECT_EQ(f.end_us - f.start_us, 1009u);  // SF5, 1625 kHz, 10 bytes (§2)
  const double d = b.distance_m(f.start_us);
  EXPECT_NEAR(d, 18.1e3, 0.5e3);
  const auto delay = static_cast<uint64_t>(std::llround(rf::propagation_delay_s(d) * 1e6));
  EXPECT_NEAR(static_cast<double>(delay), 60, 3);
  ASSERT_EQ(b.delivered.size(), 1u);
  EXPECT_TRUE(b.delivered[0].sband);
  EXPECT_TRUE(b.delivered[0].crc_ok);
  EXPECT_EQ(b.delivered[0].from, "a");
  EXPECT_EQ(b.delivered[0].at_us, f.end_us + delay);
  // In the chip: RxDone at that time, the payload in the buffer.
  EXPECT_EQ(b.dio1_at[1], f.end_us + delay);
  EXPECT_EQ(b.m[1]->irq_status() & (kIrqRxDone | kIrqCrcError), kIrqRxDone);
  EXPECT_EQ(Bytes(b.m[1]->buffer(), b.m[1]->buffer() + 10), payload(10));
  EXPECT_EQ(b.m[0]->irq_status() & kIrqTxDone, kIrqTxDone);
  // The link budget: +13 dBm + 14 dB PA + 2 x 2 dBi - 2 x 0.5 dB - FSPL(18 km, 2.4 GHz).
  const double fspl = rf::free_space_path_loss_db(d, f.frequency_hz);
  EXPECT_NEAR(b.delivered[0].rssi_dbm, 13 + 14 + 4 - 1 - fspl, 0.01);
  EXPECT_NEAR(b.delivered[0].snr_db, b.delivered[0].rssi_dbm - rf::noise_floor_dbm(1625e3, 6), 0.01);
  EXPECT_EQ(b.world().sband_channel().transmissions(), 1u);
  EXPECT_EQ(b.world().channel().transmissions(), 0u);  // nothing on UHF
}

TEST(SbandChannel, OutOfRangeNothingArrives) {
  Bench b(parse_scenario(two_sats(5.0), "t"));  // ~600 km: far below SF5's sensitivity
  b.packet_from_a(10);
  b.run_to(50000);
  EXPECT_EQ(b.m[0]->transmissions().size(), 1u);
  EXPECT_TRUE(b.delivered.empty());
  EXPECT_EQ(b.m[1]->irq_status() & kIrqRxDone, 0);
  EXPECT_EQ(b.world().sband_channel().receptions_ok() + b.world().sband_channel().receptions_crc_error(), 0u);
}

TEST(SbandChannel, UhfAndSbandNeverHearEachOther) {
  // Both radios on both satellites; a UHF frame at the S-band receiver's very
  // carrier and modulation reaches no S-band radio, and the S-band frame no UHF one.
  Bench b(parse_scenario(two_sats(0.15, "two_body_j2", "{}", R"(,"sx1276")"), "t"));
  b.configure(1, kLora, kSf5, kBw1625, 10);
  b.listen(1);
  b.run_to(5000);
  b.world().on_rx_state(1, 5000, Sx1276Model::RxState{true, 2400000000u, 5, 1625e3});
  Sx1276Model::TxFrame u;
  u.start_us = 6000;
  u.frequency_hz = 2400000000u;
  u.air.spreading_factor = 5;
  u.air.bandwidth_hz = 1625e3;
  u.air.preamble_symbols = 12;
  u.power_dbm = 20;
  u.payload = payload(10);
  u.end_us = u.start_us + rf::lora_time_on_air_us(u.air, 10);
  b.world().on_tx(0, u);
  b.configure(0, kLora, kSf5, kBw1625, 10);
  b.run_to(20000);
  ASSERT_EQ(b.delivered.size(), 1u);  // the UHF frame, on the UHF receiver only
  EXPECT_FALSE(b.delivered[0].sband);
  EXPECT_EQ(b.m[1]->irq_status() & kIrqRxDone, 0);
  b.send(0, payload(10));
  b.run_to(40000);
  ASSERT_EQ(b.delivered.size(), 2u);
  EXPECT_TRUE(b.delivered[1].sband);
  EXPECT_EQ(b.world().channel().transmissions(), 1u);
  EXPECT_EQ(b.world().sband_channel().transmissions(), 1u);
}

TEST(SbandChannel, CollisionsAndHalfDuplexStayOnTheirBand) {
  // a and c, equally far from b, send at once: the packets collide at b.
  Bench b(parse_scenario(sats({0.0, 0.15, 0.3}, "two_body_j2", "{}", R"(,"sx1276")"), "t"));
  for (size_t i : {0u, 1u, 2u}) b.configure(i, kLora, kSf5, kBw1625, 10);
  b.listen(1);
  b.run_to(5000);
  b.send(0, payload(10));
  b.send(2, payload(10));
  b.run_to(20000);
  EXPECT_GE(b.world().sband_channel().lost_collision(), 1u);
  for (const SatDelivery& d : b.delivered) EXPECT_FALSE(d.crc_ok) << d.from;
  // a and c each missed the other's packet: they were sending.
  const uint64_t half_duplex = b.world().sband_channel().lost_half_duplex();
  EXPECT_EQ(half_duplex, 2u);
  // b transmits on UHF while a's S-band packet reaches it: no half duplex
  // across bands.
  b.listen(1);
  b.run_to(25000);
  b.delivered.clear();
  b.send(0, payload(10));
  Sx1276Model::TxFrame u;
  u.start_us = b.now;
  u.frequency_hz = 915600000u;
  u.air.spreading_factor = 7;
  u.air.bandwidth_hz = 500e3;
  u.power_dbm = 20;
  u.payload = payload(10);
  b.world().on_tx(1, u);
  b.run_to(40000);
  ASSERT_EQ(b.delivered.size(), 1u);
  EXPECT_TRUE(b.delivered[0].sband);
  EXPECT_TRUE(b.delivered[0].crc_ok);
  EXPECT_EQ(b.world().channel().lost_half_duplex(), 0u);
  EXPECT_EQ(b.world().sband_channel().lost_half_duplex(), half_duplex);
}

TEST(SbandRanging, TruthOrbitsGiveTheTrueDistanceThroughTheUnitsErrorAndTheNoiseLaw) {
  const double scale = 1.0005, offset = 12.5;
  Bench b(parse_scenario(two_sats(0.15, "truth",
                                  R"({"ranging_scale":1.0005,"ranging_offset_m":12.5})"),
                         "t"),
          40000000);
  b.slave(1, 0x5A5A0001);
  b.master(0, 0x5A5A0001);
  b.run_to(10000);
  const int n = 250;
  double sum = 0, sum_sq = 0, snr_m = 0, snr_s = 0;
  int got = 0;
  for (int i = 0; i < n; ++i) {
    b.start_ranging(0);
    const Sx1280Model::RangingRequest r = b.requests.back();
    b.run_to(r.response_deadline_us + 10);
    ASSERT_EQ(b.master_outcome(), kIrqMasterResultValid) << i;
    ++got;
    // The true distance at the end of the request, as the world takes it.
    const double d = b.distance_m(r.end_us);
    const double measured = b.m[0]->last_raw_result() * Sx1280Model::ranging_lsb_m(812500);
    const double res = measured - (scale * d + offset);
    sum += res;
    sum_sq += res * res;
    if (i == 0) {
      // Both legs: +13 dBm + 14 dB PA, 2 dBi and 0.5 dB each end, NF 6 dB.
      const double rssi = 13 + 14 + 4 - 1 - rf::free_space_path_loss_db(d, r.frequency_hz);
      snr_m = snr_s = rssi - rf::noise_floor_dbm(812500, 6);
      EXPECT_NEAR(d, 18.1e3, 0.5e3);
    }
  }
  EXPECT_EQ(b.m[0]->ranging_results(), static_cast<uint32_t>(n));
  EXPECT_EQ(b.m[1]->slave_responses(), static_cast<uint32_t>(n));
  const double sigma = Sx1280Model::ranging_sigma_m({}, 10, 812500, snr_m, snr_s);
  const double mean = sum / got, sd = std::sqrt(sum_sq / got - mean * mean);
  EXPECT_GT(sigma, 2.0);  // ~12 dB of SNR: a few metres
  EXPECT_LT(sigma, 5.0);
  EXPECT_LT(std::fabs(mean), 4.0 * sigma / std::sqrt(got));  // the affine error, nothing else
  EXPECT_NEAR(sd, sigma, 0.15 * sigma);
  ASSERT_FALSE(b.log.empty());
  EXPECT_NE(b.log.back().find("ranging result slave=b"), std::string::npos) << b.log.back();
}

TEST(SbandRanging, NoAnswerBeyondRangeAndTheMasterTimesOut) {
  Bench b(parse_scenario(two_sats(8.0), "t"));  // ~960 km: below SF10's sensitivity
  const Sx1280Model::RangingRequest r = b.range_once({1}, 0x11, 0x11);
  EXPECT_EQ(b.master_outcome(), kIrqMasterTimeout);
  EXPECT_EQ(b.dio1_at[0], r.response_deadline_us);
  EXPECT_EQ(b.m[0]->ranging_timeouts(), 1u);
  EXPECT_EQ(b.m[1]->slave_responses(), 0u);
  EXPECT_EQ(b.world().ranging_heard(), 0u);
  // A slave listening for another address discards a request in range.
  Bench c(parse_scenario(two_sats(0.15), "t"));
  c.range_once({1}, 0x22, 0x11);
  EXPECT_EQ(c.master_outcome(), kIrqMasterTimeout);
  EXPECT_EQ(c.m[1]->slave_discards(), 1u);
  EXPECT_EQ(c.world().ranging_heard(), 1u);
}

TEST(SbandRanging, TwoSlavesAnsweringOneRequestCollideUnlessOneIsMuchStronger) {
  // a ranges; b and c both listen for its address. Equally far (+-0.15 deg):
  // the responses collide and the master times out. c four times as far
  // (12 dB weaker): b's response captures the master.
  auto three = [](double c_deg) { return parse_scenario(sats({0.0, 0.15, c_deg}), "t"); };
  Bench even(three(-0.15));
  even.range_once({1, 2}, 0x33, 0x33);
  EXPECT_EQ(even.m[1]->slave_responses() + even.m[2]->slave_responses(), 2u);
  EXPECT_EQ(even.master_outcome(), kIrqMasterTimeout);
  EXPECT_EQ(even.world().ranging_collisions(), 1u);
  Bench near(three(-0.6));
  const Sx1280Model::RangingRequest r = near.range_once({1, 2}, 0x33, 0x33);
  EXPECT_EQ(near.master_outcome(), kIrqMasterResultValid);
  EXPECT_EQ(near.world().ranging_collisions(), 0u);
  // b's distance, through a's affine error, within a few sigma.
  const double d = near.distance_m(r.end_us);
  EXPECT_NEAR(d, 18.1e3, 0.5e3);
  const auto e = swarmsat::sim::sband_ranging_error({}, 1000);
  EXPECT_NEAR(near.m[0]->last_measured_m(), e.scale * d + e.offset_m, 15.0);
}
