// spi_batch_when over the real wire (hal::SpiDevice::transfer_each_when on a
// WireSpiDevice with a WireGpioPin of the same link) against the simulator's
// SX1280 model, with raw commands: a sequence whose BUSY waits step through
// the model's events (boot, SetStandby) ends at the same simulated time with
// the same answers as the same commands sent one transfer_when each, and a
// timeout in the middle stops it there with nothing after it transferred.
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

int batch_node(int fd) {
  swarmsat::host::FdStream stream(fd);
  hal::wire::Link link(stream);
  hal::wire::HelloAck ack;
  if (!link.hello(hal::wire::NodeKind::host, "spi-batch-test", ack)) return 5;
  swarmsat::test::SbandWireHal hw(link);
  auto [clock, power, spi, nothing, reset, busy] = std::tie(hw.clock, hw.power, hw.spi, hw.nothing, hw.reset, hw.busy);

  LineWriter<600> w;
  w.str("BATCH");
  // Reset, then: a write that waits for the boot, SetStandby, a status that
  // waits for its BUSY, a read of the written byte. Once as one sequence,
  // once as four requests; the times from NRESET rising and the answers.
  auto run = [&](bool batched, uint64_t& took, uint8_t (&ans)[10], uint32_t& requests) {
    reset.write(false);
    power.sleep_until(clock.now_us() + 1000, 0);
    reset.write(true);
    const uint64_t t0 = clock.now_us();
    const uint32_t r0 = link.stats().requests;
    uint8_t wr[3] = {kWriteBuffer, 0x00, 0xAB}, stby[2] = {kSetStandby, 0x00}, st[1] = {kGetStatus},
            rd[4] = {kReadBuffer, 0x00, 0x00, 0x00};
    const hal::SpiTransaction t[4] = {{wr, wr, 3}, {stby, stby, 2}, {st, st, 1}, {rd, rd, 4}};
    Status s = Status::ok;
    size_t done = 0;
    if (batched) {
      s = spi.transfer_each_when(busy, false, 100000, t, 4, done);
    } else {
      for (; done < 4 && s == Status::ok; ++done)
        s = spi.transfer_when(busy, false, 100000, t[done].tx, t[done].rx, t[done].len);
    }
    took = clock.now_us() - t0;
    requests = link.stats().requests - r0;
    const uint8_t* src[4] = {wr, stby, st, rd};
    size_t k = 0;
    for (size_t i = 0; i < 4; ++i)
      for (size_t j = 0; j < t[i].len; ++j) ans[k++] = src[i][j];
    return s == Status::ok && done == 4;
  };
  uint64_t took_b = 0, took_s = 0;
  uint8_t ans_b[10] = {}, ans_s[10] = {};
  uint32_t req_b = 0, req_s = 0;
  const bool ok_b = run(true, took_b, ans_b, req_b);
  const bool ok_s = run(false, took_s, ans_s, req_s);
  bool same = true;
  for (int i = 0; i < 10; ++i) same = same && ans_b[i] == ans_s[i];
  w.kv("batch_ok", ok_b ? 1 : 0).kv("single_ok", ok_s ? 1 : 0).kv("batch_us", took_b).kv("single_us", took_s);
  w.kv("same", same ? 1 : 0).kv("byte", ans_b[9]).kv("batch_req", req_b).kv("single_req", req_s);

  // BUSY is high for 30 us after SetStandby: with a 10 us bound the third
  // transaction times out, and neither it nor the fourth is transferred.
  (void)busy.wait_level(false, 1000);
  const uint64_t t1 = clock.now_us();
  uint8_t wr1[3] = {kWriteBuffer, 0x00, 0xCD}, stby[2] = {kSetStandby, 0x00}, wr2[3] = {kWriteBuffer, 0x00, 0xEF},
          rd[4] = {kReadBuffer, 0x00, 0x00, 0x00};
  const hal::SpiTransaction t[4] = {{wr1, wr1, 3}, {stby, stby, 2}, {wr2, wr2, 3}, {rd, rd, 4}};
  size_t done = 99;
  Status s = spi.transfer_each_when(busy, false, 10, t, 4, done);
  w.kv("mid", hal::to_string(s)).kv("mid_done", done).kv("mid_us", clock.now_us() - t1).kv("rd_untouched", rd[3]);
  uint8_t check[4] = {kReadBuffer, 0x00, 0x00, 0x00};
  s = spi.transfer_when(busy, false, 1000, check, check, sizeof check);
  w.kv("after", hal::to_string(s)).kv("after_byte", check[3]);

  s = nothing.transfer_each_when(busy, false, 1000, t, 4, done);
  w.kv("nodev", hal::to_string(s)).kv("nodev_done", done);
  return hw.report_and_finish(w);
}

TEST(SimSpiBatch, ASequenceIsTimedAsItsRequestsAndStopsAtATimeout) {
  const std::string log = swarmsat::test::run_one_node("spi-batch-test", {"sx1280"}, 1, &batch_node,
                                                       ::testing::TempDir() + "/sim_spi_batch");
  const std::string line = swarmsat::test::report_line(log, "BATCH");
  ASSERT_FALSE(line.empty()) << log;
  auto has = [&](const std::string& kv) { return line.find(" " + kv + " ") != std::string::npos; };
  EXPECT_TRUE(has("batch_ok=1")) << line;
  EXPECT_TRUE(has("single_ok=1")) << line;
  // Boot (1500 us after NRESET rose), the write's BUSY (5 us), SetStandby's (30 us), either way.
  EXPECT_TRUE(has("batch_us=1535")) << line;
  EXPECT_TRUE(has("single_us=1535")) << line;
  EXPECT_TRUE(has("same=1")) << line;
  EXPECT_TRUE(has("byte=171")) << line;  // 0xAB read back
  EXPECT_TRUE(has("batch_req=1")) << line;
  EXPECT_TRUE(has("single_req=4")) << line;
  EXPECT_TRUE(has("mid=timeout")) << line;
  EXPECT_TRUE(has("mid_done=2")) << line;
  EXPECT_TRUE(has("mid_us=15")) << line;  // SetStandby waited out the write's 5 us, then the bound
  EXPECT_TRUE(has("rd_untouched=0")) << line;
  EXPECT_TRUE(has("after=ok")) << line;
  EXPECT_TRUE(has("after_byte=205")) << line;  // 0xCD: the 0xEF write never went
  EXPECT_TRUE(has("nodev=no_device")) << line;
  EXPECT_TRUE(has("nodev_done=0")) << line;
}

}  // namespace
