// End to end over the real wire: the SX1280 driver in two node threads, the
// simulator's SX1280 models on the nodes' second radio slot (scenario device
// "sx1280", hal/wire/board_map.hpp), two satellites 18 km apart. Node a
// sends a packet to node b over the S-band channel, then ranges to it five
// times; the results follow the true distance through a's affine error, the
// driver's BUSY waits end when BUSY falls (not at their bound), and the
// summary counts it all.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/core/line_writer.hpp"
#include "firmware/drivers/sx1280/sx1280.hpp"
#include "hal/wire/board_map.hpp"
#include "hal/wire/wire_hal.hpp"
#include "port_host/node/fd_stream.hpp"
#include "port_host/sim/simulator.hpp"

namespace {

namespace hb = hal::wire::board;
using swarmsat::LineWriter;
using swarmsat::Status;
using swarmsat::drivers::Sx1280;

constexpr uint32_t kAddress = 0x5A5A0102;
constexpr int kExchanges = 5;

// Node 0 (a): init, a 10-byte packet at 0.2 s, then kExchanges ranging
// exchanges as master from 1 s. Node 1 (b): init, continuous RX for the
// packet, then ranging slave until the end.
int sband_node(int fd) {
  swarmsat::host::FdStream stream(fd);
  hal::wire::Link link(stream);
  hal::wire::HelloAck ack;
  if (!link.hello(hal::wire::NodeKind::host, "sband-test", ack)) return 5;
  hal::wire::WireClock clock(link);
  hal::wire::WirePower power(link);
  hal::wire::WireUart console(link, hb::kConsoleUart, 115200, hb::kEventConsoleRx);
  hal::wire::WireSpiDevice spi(link, hb::kRadioSpiBus, hb::kSbandCs);
  hal::wire::WireGpioPin reset(link, hb::kSbandResetPin, 0);
  hal::wire::WireGpioPin busy(link, hb::kSbandBusyPin, 0);
  hal::wire::WireGpioPin dio1(link, hb::kSbandDio1Pin, hb::kEventSbandDio1);
  Sx1280 radio(spi, reset, busy, dio1, clock);
  auto say = [&](LineWriter<160>& w) {
    w.ch('\n');
    console.write(w.data(), w.size());
  };
  auto wait_dio1 = [&](uint64_t deadline) { return power.sleep_until(deadline, radio.dio1_event()); };

  const uint64_t t0 = clock.now_us();
  const Status init = radio.init(swarmsat::drivers::sx1280_crosslink_config());
  LineWriter<160> w;
  w.str("SBAND init").kv("status", hal::to_string(init)).kv("init_us", clock.now_us() - t0);
  w.kv("busy_timeouts", radio.counters().busy_timeouts);
  say(w);
  const swarmsat::drivers::Sx1280RangingConfig rc = swarmsat::drivers::sx1280_ranging_config(kAddress);
  if (ack.node_index == 0) {
    power.sleep_until(200000, 0);
    const uint8_t pkt[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    const auto toa = radio.start_tx(pkt, sizeof(pkt));
    wait_dio1(radio.tx_deadline_us());
    const Status done = radio.finish_tx();
    LineWriter<160> t;
    t.str("SBAND tx").kv("toa_us", toa.value_or(0)).kv("done", hal::to_string(done));
    say(t);
    power.sleep_until(1000000, 0);
    for (int i = 0; i < kExchanges; ++i) {
      Status s = radio.start_ranging_master(rc);
      auto r = swarmsat::Result<swarmsat::drivers::Sx1280RangingResult>(Status::busy);
      for (int k = 0; s == Status::ok && k < 4 && r.status() == Status::busy; ++k) {
        wait_dio1(radio.ranging_deadline_us());
        r = radio.finish_ranging();
      }
      LineWriter<160> l;
      l.str("SBAND range").kv("status", hal::to_string(s == Status::ok ? r.status() : s));
      l.str(" mm=").i64(r.ok() ? r.value().distance_mm : 0);
      say(l);
      power.sleep_until(clock.now_us() + 100000, 0);
    }
  } else {
    radio.start_rx(0);
    wait_dio1(600000);
    uint8_t buf[32] = {};
    const auto p = radio.read_packet(buf, sizeof(buf));
    LineWriter<160> r;
    r.str("SBAND rx").kv("status", hal::to_string(p.status())).kv("len", p.ok() ? p.value().length : 0);
    r.kv("b9", buf[9]);
    say(r);
    int answered = 0;
    while (clock.now_us() < 2500000 && answered < kExchanges) {
      if (radio.start_ranging_slave(rc, 1500000) != Status::ok) break;
      auto s = swarmsat::Result<swarmsat::drivers::Sx1280RangingResult>(Status::busy);
      for (int k = 0; k < 8 && s.status() == Status::busy; ++k) {
        wait_dio1(radio.ranging_deadline_us());
        s = radio.finish_ranging();
      }
      answered += s.ok() ? 1 : 0;
    }
    LineWriter<160> a;
    a.str("SBAND slave").kv("answered", static_cast<uint64_t>(answered));
    say(a);
  }
  while (!(power.sleep_until(~uint64_t{0}, 0) & hal::kEventShutdown)) {
  }
  const uint8_t bye[4] = {0, 0, 0, 0};
  link.post(hal::wire::Type::bye, bye, sizeof(bye));
  link.flush();
  return 0;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_with(const std::string& log, const std::string& what) {
  std::vector<std::string> v;
  std::istringstream in(log);
  for (std::string l; std::getline(in, l);)
    if (l.find(what) != std::string::npos) v.push_back(l);
  return v;
}

double field(const std::string& line, const std::string& key) {
  const auto p = line.find(" " + key + "=");
  return p == std::string::npos ? NAN : std::stod(line.substr(p + key.size() + 2));
}

}  // namespace

TEST(SimSband, DriversExchangeAPacketAndRangeOverTheSbandChannel) {
  swarmsat::sim::Scenario sc;
  sc.name = "sband-test";
  sc.duration_s = 3;
  for (int i = 0; i < 2; ++i) {
    swarmsat::sim::NodeSpec node;
    node.name = i == 0 ? "a" : "b";
    node.devices = {"sx1280"};
    node.orbit.present = true;
    node.orbit.true_anomaly_deg = 0.15 * i;
    if (i == 0) {
      node.sband.has_ranging_scale = node.sband.has_ranging_offset = true;
      node.sband.ranging_scale = 1.0002;
      node.sband.ranging_offset_m = 15.0;
    }
    sc.nodes.push_back(node);
  }
  swarmsat::sim::SimOptions opt;
  opt.out_dir = ::testing::TempDir() + "/sim_sband";
  opt.launch = "thread";
  opt.thread_entry = &sband_node;
  opt.progress = false;
  swarmsat::sim::Simulator sim(sc, opt);
  const swarmsat::sim::SimSummary& sum = sim.run();
  const std::string log = read_file(opt.out_dir + "/events.log");

  // Init: reset pulse (1 ms) + boot (1.5 ms) + a few dozen commands of
  // 5..125 us each; a BUSY wait that ran to its 10 ms bound would show.
  for (const std::string& l : lines_with(log, "SBAND init")) {
    EXPECT_NE(l.find("status=ok"), std::string::npos) << l;
    EXPECT_LT(field(l, "init_us"), 5000) << l;
    EXPECT_EQ(field(l, "busy_timeouts"), 0) << l;
  }
  // The packet: SF5, 1625 kHz, CR 4/5, preamble 12, 10 bytes = 1009 us
  // (RfFreq 0xB89D8A is 2400000031 Hz on the chip).
  EXPECT_NE(log.find("radio tx sband freq_hz=2400000031 bytes=10 toa_us=1009"), std::string::npos) << log;
  EXPECT_NE(log.find("SBAND tx toa_us=1009 done=ok"), std::string::npos) << log;
  EXPECT_NE(log.find("SBAND rx status=ok len=10 b9=10"), std::string::npos) << log;
  EXPECT_NE(log.find("radio rx sband from=a bytes=10"), std::string::npos) << log;
  // Ranging: the world's truth and the model's measurement, and the driver's
  // millimetres from the raw register value.
  const auto results = lines_with(log, "ranging result slave=b");
  const auto ranges = lines_with(log, "SBAND range");
  ASSERT_EQ(results.size(), static_cast<size_t>(kExchanges)) << log;
  ASSERT_EQ(ranges.size(), static_cast<size_t>(kExchanges)) << log;
  for (int i = 0; i < kExchanges; ++i) {
    const double d = field(results[i], "distance_m"), m = field(results[i], "measured_m");
    EXPECT_NEAR(d, 18.1e3, 0.5e3) << results[i];
    EXPECT_NEAR(m, 1.0002 * d + 15.0, 20.0) << results[i];  // a few metres of noise
    EXPECT_NE(ranges[i].find("status=ok"), std::string::npos) << ranges[i];
    EXPECT_NEAR(field(ranges[i], "mm") / 1000.0, m, 0.1) << ranges[i] << " / " << results[i];
  }
  EXPECT_NE(log.find("SBAND slave answered=5"), std::string::npos) << log;
  ASSERT_EQ(sum.nodes.size(), 2u);
  EXPECT_TRUE(sum.nodes[0].has_sband);
  EXPECT_EQ(sum.nodes[0].sband_tx, 1u);
  EXPECT_EQ(sum.nodes[1].sband_rx, 1u);
  EXPECT_EQ(sum.nodes[1].sband_rx_crc_errors, 0u);
  EXPECT_EQ(sum.nodes[0].ranging_requests, static_cast<uint32_t>(kExchanges));
  EXPECT_EQ(sum.nodes[0].ranging_answered, static_cast<uint32_t>(kExchanges));
  EXPECT_EQ(sum.nodes[1].ranging_requests, 0u);
  for (const auto& n : sum.nodes) EXPECT_EQ(n.exit_code, 0) << n.name;
}
