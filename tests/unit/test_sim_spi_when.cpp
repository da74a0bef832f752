// spi_xfer_when over the real wire (hal::SpiDevice::transfer_when on a
// WireSpiDevice with a WireGpioPin of the same link): a node thread against
// the simulator's SX1280 model, with raw commands rather than the driver, so
// that each wait's outcome and length is visible. The model's BUSY is a
// model-driven pin that falls later (after boot, after SetStandby); the
// transfer happens when it falls, and on a timeout nothing is transferred.
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "firmware/core/line_writer.hpp"
#include "hal/wire/wire_hal.hpp"
#include "port_host/node/fd_stream.hpp"
#include "support/sim_thread_node.hpp"

namespace {

using swarmsat::LineWriter;
using hal::Status;

constexpr uint8_t kWriteBuffer = 0x1A, kReadBuffer = 0x1B, kSetStandby = 0x80, kGetStatus = 0xC0;

int when_node(int fd) {
  swarmsat::host::FdStream stream(fd);
  hal::wire::Link link(stream);
  hal::wire::HelloAck ack;
  if (!link.hello(hal::wire::NodeKind::host, "spi-when-test", ack)) return 5;
  swarmsat::test::SbandWireHal hw(link);
  auto [clock, power, spi, nothing, reset, busy] = std::tie(hw.clock, hw.power, hw.spi, hw.nothing, hw.reset, hw.busy);

  LineWriter<400> w;
  w.str("WHEN");
  uint64_t t = 0;
  auto mark = [&] { t = clock.now_us(); };
  auto took = [&] { return clock.now_us() - t; };

  // Reset: BUSY is high for the boot time after NRESET rises.
  reset.write(false);
  power.sleep_until(clock.now_us() + 1000, 0);
  reset.write(true);
  mark();
  uint8_t wr[3] = {kWriteBuffer, 0x00, 0xAB};
  Status s = spi.transfer_when(busy, false, 100000, wr, wr, sizeof wr);
  w.kv("boot", hal::to_string(s)).kv("boot_us", took()).kv("boot_st", wr[0]);

  // BUSY stays low: a wait for it high times out and the write is not sent.
  (void)busy.wait_level(false, 1000);
  mark();
  uint8_t lost[3] = {kWriteBuffer, 0x00, 0xCD};
  s = spi.transfer_when(busy, true, 2000, lost, lost, sizeof lost);
  w.kv("high", hal::to_string(s)).kv("high_us", took());
  uint8_t rd[4] = {kReadBuffer, 0x00, 0x00, 0x00};
  s = spi.transfer_when(busy, false, 1000, rd, rd, sizeof rd);
  w.kv("read", hal::to_string(s)).kv("byte", rd[3]);

  // After SetStandby BUSY is high for the model's standby time.
  uint8_t stby[2] = {kSetStandby, 0x00};
  (void)spi.transfer_when(busy, false, 1000, stby, stby, sizeof stby);
  mark();
  uint8_t st[1] = {kGetStatus};
  s = spi.transfer_when(busy, false, 1000, st, st, sizeof st);
  w.kv("stby", hal::to_string(s)).kv("stby_us", took());

  // A pin nobody but the node drives: at its level at once, else the timeout.
  mark();
  s = spi.transfer_when(reset, true, 500, st, st, sizeof st);
  w.kv("reset_hi", hal::to_string(s)).kv("reset_hi_us", took());
  mark();
  s = spi.transfer_when(reset, false, 500, st, st, sizeof st);
  w.kv("reset_lo", hal::to_string(s)).kv("reset_lo_us", took());

  s = nothing.transfer_when(busy, false, 1000, st, st, sizeof st);
  w.kv("nodev", hal::to_string(s));
  return hw.report_and_finish(w);
}

TEST(SimSpiWhen, TransfersWhenTheLineGetsThereAndNothingOnTimeout) {
  const std::string log = swarmsat::test::run_one_node("spi-when-test", {"sx1280"}, 1, &when_node,
                                                       ::testing::TempDir() + "/sim_spi_when");
  const std::string line = swarmsat::test::report_line(log, "WHEN");
  ASSERT_FALSE(line.empty()) << log;
  auto has = [&](const std::string& kv) { return line.find(" " + kv + " ") != std::string::npos; };
  // The write went out when BUSY fell, one boot time (1500 us) after NRESET rose.
  EXPECT_TRUE(has("boot=ok")) << line;
  EXPECT_TRUE(has("boot_us=1500")) << line;
  // Timed out at its bound; the read shows the first write's byte, not the lost one's.
  EXPECT_TRUE(has("high=timeout")) << line;
  EXPECT_TRUE(has("high_us=2000")) << line;
  EXPECT_TRUE(has("read=ok")) << line;
  EXPECT_TRUE(has("byte=171")) << line;  // 0xAB
  EXPECT_TRUE(has("stby=ok")) << line;
  EXPECT_TRUE(has("stby_us=30")) << line;
  EXPECT_TRUE(has("reset_hi=ok")) << line;
  EXPECT_TRUE(has("reset_hi_us=0")) << line;
  EXPECT_TRUE(has("reset_lo=timeout")) << line;
  EXPECT_TRUE(has("reset_lo_us=500")) << line;
  EXPECT_TRUE(has("nodev=no_device")) << line;
}

}  // namespace
