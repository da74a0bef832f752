// End to end over the real wire: the SX1276 driver in a node thread, the
// simulator's SX1276 model on the node's SPI bus. TxDone must reach the node
// as a DIO0 edge exactly one time-on-air after the transmission started, even
// though the node runs ahead of the common clock between its waits (the
// transmission brings its horizon in).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/comms/lora_airtime.hpp"
#include "firmware/core/line_writer.hpp"
#include "firmware/drivers/sx1276/sx1276.hpp"
#include "hal/wire/wire_hal.hpp"
#include "hal/wire/board_map.hpp"
#include "port_host/node/fd_stream.hpp"
#include "port_host/sim/simulator.hpp"

namespace {

namespace hb = hal::wire::board;
using swarmsat::LineWriter;
using swarmsat::Status;

// A node that initialises its radio, sends a 45-byte beacon at t = 1 s and
// reports on its console when TxDone arrived.
int radio_node(int fd) {
  swarmsat::host::FdStream stream(fd);
  hal::wire::Link link(stream);
  hal::wire::HelloAck ack;
  if (!link.hello(hal::wire::NodeKind::host, "radio-test", ack)) return 5;
  hal::wire::WireClock clock(link);
  hal::wire::WirePower power(link);
  hal::wire::WireUart console(link, hb::kConsoleUart, 115200, hb::kEventConsoleRx);
  hal::wire::WireSpiDevice spi(link, hb::kRadioSpiBus, hb::kUhfCs);
  hal::wire::WireGpioPin reset(link, hb::kUhfResetPin, 0);
  hal::wire::WireGpioPin dio0(link, hb::kUhfDio0Pin, hb::kEventUhfDio0);
  swarmsat::drivers::Sx1276 radio(spi, reset, dio0, clock);

  LineWriter<160> w;
  const Status init = radio.init(swarmsat::drivers::sx1276_beacon_config());
  power.sleep_until(1000000, 0);
  uint8_t beacon[45] = {0xFF, 0x3A};
  const auto toa = radio.start_tx(beacon, sizeof(beacon));
  const uint64_t started = clock.now_us();
  const hal::EventMask fired =
      power.sleep_until(radio.tx_deadline_us(), radio.dio0_event());
  const uint64_t woke = clock.now_us();
  const Status done = radio.finish_tx();
  w.str("RADIO").kv("init", hal::to_string(init)).kv("toa_us", toa.value_or(0));
  w.kv("started_us", started).kv("woke_us", woke).kv("dio0", (fired & hb::kEventUhfDio0) ? 1 : 0);
  w.kv("done", hal::to_string(done)).ch('\n');
  console.write(w.data(), w.size());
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

TEST(SimRadio, TxDoneArrivesAsADio0EdgeOneTimeOnAirLater) {
  swarmsat::sim::Scenario sc;
  sc.name = "radio-test";
  sc.duration_s = 5;
  swarmsat::sim::NodeSpec node;
  node.name = "littlefoot";
  node.devices = {"sx1276"};
  sc.nodes.push_back(node);
  swarmsat::sim::SimOptions opt;
  opt.out_dir = ::testing::TempDir() + "/sim_radio";
  opt.launch = "thread";
  opt.thread_entry = &radio_node;
  opt.progress = false;
  swarmsat::sim::Simulator sim(sc, opt);
  sim.run();

  const std::string log = read_file(opt.out_dir + "/events.log");
  // 45 bytes at SF7 / BW 500 kHz / CR 4/8 / preamble 8 / CRC: 33 856 us.
  const uint32_t toa = 33856;
  // Frf = 0xE4E666 (915.6 MHz in 61.035 Hz steps) is 915 599 976 Hz on the chip.
  EXPECT_NE(log.find("radio tx uhf freq_hz=915599976 bytes=45 toa_us=33856"), std::string::npos) << log;
  const auto pos = log.find("RADIO ");
  ASSERT_NE(pos, std::string::npos) << log;
  const std::string line = log.substr(pos, log.find('\n', pos) - pos);
  EXPECT_NE(line.find("init=ok"), std::string::npos) << line;
  EXPECT_NE(line.find("toa_us=" + std::to_string(toa)), std::string::npos) << line;
  EXPECT_NE(line.find("dio0=1"), std::string::npos) << line;
  EXPECT_NE(line.find("done=ok"), std::string::npos) << line;
  // Woken exactly at TxDone: start + ToA.
  unsigned long long started = 0, woke = 0;
  ASSERT_EQ(std::sscanf(line.c_str() + line.find("started_us="), "started_us=%llu woke_us=%llu",
                        &started, &woke),
            2)
      << line;
  EXPECT_GE(started, 1000000u);
  EXPECT_EQ(woke, started + toa) << line;
}

}  // namespace
