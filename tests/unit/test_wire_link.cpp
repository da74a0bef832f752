// hal/wire/link.hpp and wire_hal.hpp against a scripted fake simulator on an
// in-memory byte stream: batching of posted frames, WAIT/WAKE, UART delivery,
// and how the link breaks when the two ends disagree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

#include "hal/wire/codec.hpp"
#include "hal/wire/link.hpp"
#include "hal/wire/wire_hal.hpp"

namespace {

using hal::Status;
using hal::wire::encode_frame;
using hal::wire::FrameDecoder;
using hal::wire::FrameView;
using hal::wire::HelloAck;
using hal::wire::kMaxFrame;
using hal::wire::Link;
using hal::wire::NodeKind;
using hal::wire::Reader;
using hal::wire::Type;
using hal::wire::WakeRecord;
using Bytes = std::vector<uint8_t>;

bool is_posted(Type t) {
  switch (t) {
    case Type::uart_config:
    case Type::uart_write:
    case Type::gpio_config:
    case Type::gpio_write:
    case Type::wdt_start:
    case Type::wdt_kick:
    case Type::reset_request:
    case Type::bye:
    case Type::advance: return true;
    default: return false;
  }
}

struct Frame {
  Type type;
  Bytes payload;
};

void put_u16(Bytes& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v));
  b.push_back(static_cast<uint8_t>(v >> 8));
}
void put_u32(Bytes& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(Bytes& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

Bytes frame_bytes(Type t, const Bytes& payload) {
  Bytes out(kMaxFrame);
  out.resize(encode_frame(t, payload.data(), payload.size(), out.data(), out.size()));
  EXPECT_FALSE(out.empty());
  return out;
}

// The simulator's side: decodes what the node writes and answers each
// request (never a posted frame) with the next scripted reply.
class FakeSim final : public hal::wire::ByteStream {
 public:
  bool write_all(const uint8_t* data, size_t len) override {
    if (fail_writes) return false;
    writes.emplace_back(data, data + len);
    std::vector<Frame> in_this_write;
    decoder_.push(data, len);
    FrameView f{};
    while (decoder_.next(f)) {
      in_this_write.push_back(Frame{f.type, Bytes(f.payload, f.payload + f.len)});
      if (!is_posted(f.type) && !replies_.empty()) {
        rx_.insert(rx_.end(), replies_.front().begin(), replies_.front().end());
        replies_.pop_front();
      }
    }
    frames.push_back(in_this_write);
    return true;
  }
  size_t read_some(uint8_t* out, size_t cap) override {
    const size_t n = std::min({cap, rx_.size(), read_chunk});
    std::copy_n(rx_.begin(), n, out);
    rx_.erase(rx_.begin(), rx_.begin() + static_cast<long>(n));
    if (n) ++reads;
    return n;  // 0 = end of stream
  }

  // Queues the answer to the next request: u64 now, u64 horizon, then `body`.
  void reply(Type t, uint64_t now, const Bytes& body = {}, uint64_t horizon = 0) {
    Bytes payload;
    put_u64(payload, now);
    put_u64(payload, horizon);
    payload.insert(payload.end(), body.begin(), body.end());
    replies_.push_back(frame_bytes(t, payload));
  }
  void reply_raw(const Bytes& frame) { replies_.push_back(frame); }
  // WAKE: (now, horizon) like every reply, then u32 fired and records.
  void wake(uint64_t now, uint32_t fired, const Bytes& records = {}, uint64_t horizon = 0) {
    Bytes body;
    put_u32(body, fired);
    body.insert(body.end(), records.begin(), records.end());
    reply(Type::wake, now, body, horizon);
  }
  void hello_ack(uint16_t version, uint16_t index, hal::ResetCause cause, uint32_t seed,
                 const std::string& config) {
    Bytes body;
    put_u16(body, version);
    put_u16(body, index);
    body.push_back(static_cast<uint8_t>(cause));
    put_u32(body, seed);
    body.insert(body.end(), config.begin(), config.end());
    reply(Type::hello_ack, 0, body);
  }
  std::vector<Frame> all_frames() const {
    std::vector<Frame> all;
    for (const auto& w : frames) all.insert(all.end(), w.begin(), w.end());
    return all;
  }

  std::vector<Bytes> writes;                // each write_all call
  std::vector<std::vector<Frame>> frames;   // the frames of each write
  size_t read_chunk = SIZE_MAX;             // bytes per read_some at most
  uint32_t reads = 0;
  bool fail_writes = false;

 private:
  FrameDecoder decoder_;
  std::deque<Bytes> replies_;
  std::deque<uint8_t> rx_;
};

Bytes uart_record(uint8_t port, const std::string& data) {
  const auto n = static_cast<uint16_t>(data.size());
  Bytes r(4 + data.size());
  r[0] = static_cast<uint8_t>(WakeRecord::uart_rx);
  r[1] = port;
  r[2] = static_cast<uint8_t>(n);
  r[3] = static_cast<uint8_t>(n >> 8);
  std::copy(data.begin(), data.end(), r.begin() + 4);
  return r;
}

std::vector<Type> types_of(const std::vector<Frame>& fs) {
  std::vector<Type> t;
  for (const Frame& f : fs) t.push_back(f.type);
  return t;
}

std::string read_all(hal::Uart& u) {
  std::string s;
  uint8_t buf[64];
  for (size_t n; (n = u.read(buf, sizeof(buf))) > 0;) s.append(reinterpret_cast<char*>(buf), n);
  return s;
}

// ------------------------------------------------------------------ batching

TEST(WireLink, PostedFramesGoOutTogetherWithTheNextWait) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireUart uart(link, 0, 115200, 1u << 0);  // posts uart_config
  hal::wire::WireWatchdog wdt(link);
  hal::wire::WirePower power(link);
  hal::wire::WireClock clock(link);
  const std::string text = "HB node=a\n";
  ASSERT_EQ(uart.write(reinterpret_cast<const uint8_t*>(text.data()), text.size()), Status::ok);
  wdt.kick();
  EXPECT_TRUE(sim.writes.empty());  // posted frames wait for a round trip

  sim.wake(5000, 0);
  EXPECT_EQ(power.sleep_until(5000, 1u << 0), 0u);
  ASSERT_EQ(sim.writes.size(), 1u);  // uart config + write + kick + wait: ONE write
  EXPECT_EQ(types_of(sim.frames[0]),
            (std::vector<Type>{Type::uart_config, Type::uart_write, Type::wdt_kick, Type::wait}));
  const Frame& uw = sim.frames[0][1];
  ASSERT_EQ(uw.payload.size(), 1 + text.size());
  EXPECT_EQ(uw.payload[0], 0);  // port
  EXPECT_EQ(std::string(uw.payload.begin() + 1, uw.payload.end()), text);
  Reader w(sim.frames[0][3].payload.data(), sim.frames[0][3].payload.size());
  EXPECT_EQ(w.u64(), 5000u);
  EXPECT_EQ(w.u32(), (1u << 0) | hal::kEventShutdown);
  EXPECT_EQ(clock.now_us(), 5000u);
  EXPECT_EQ(link.stats().waits, 1u);
}

TEST(WireLink, RequestsCarryThePostedFramesToo) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin pin(link, 7, 1u << 3);
  hal::wire::WireAdcChannel adc(link, 2);
  pin.write(true);
  Bytes body = {static_cast<uint8_t>(Status::ok)};
  put_u32(body, 3873);
  sim.reply(Type::adc_value, 1234, body);
  uint32_t mv = 0;
  ASSERT_EQ(adc.read_mv(mv), Status::ok);
  EXPECT_EQ(mv, 3873u);
  ASSERT_EQ(sim.writes.size(), 1u);
  EXPECT_EQ(types_of(sim.frames[0]), (std::vector<Type>{Type::gpio_write, Type::adc_read}));
  EXPECT_EQ(sim.frames[0][1].payload, Bytes{2});  // the channel
  EXPECT_EQ(link.now_us(), 1234u);
  EXPECT_EQ(link.stats().requests, 1u);
}

TEST(WireLink, ManyPostsFlushWhenTheBufferIsFull) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireUart uart(link, 0, 115200, 1);
  const std::string big(1000, 'x');
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(uart.write(reinterpret_cast<const uint8_t*>(big.data()), big.size()), Status::ok);
  EXPECT_GE(sim.writes.size(), 1u);  // had to flush on its own
  sim.wake(1, 0);
  hal::wire::WirePower(link).sleep_until(1, 0);
  size_t uart_bytes = 0;
  for (const Frame& f : sim.all_frames())
    if (f.type == Type::uart_write) uart_bytes += f.payload.size() - 1;
  EXPECT_EQ(uart_bytes, 5 * big.size());  // nothing lost on the way
}

TEST(WireLink, ReplySplitIntoSingleBytesIsReassembled) {
  FakeSim sim;
  sim.read_chunk = 1;
  Link link(sim);
  sim.wake(777, 0x2);
  EXPECT_EQ(link.wait(1000, 0x2), 0x2u);
  EXPECT_EQ(link.now_us(), 777u);
  EXPECT_GT(sim.reads, 10u);
}

// ------------------------------------------------------------------ WAIT/WAKE

TEST(WireLink, WaitReturnsFiredAndMaskAndKeepsTheOtherBitsPending) {
  FakeSim sim;
  Link link(sim);
  sim.wake(100, 0x2 | 0x4 | 0x10);
  EXPECT_EQ(link.wait(1000, 0x2), 0x2u);
  EXPECT_EQ(sim.writes.size(), 1u);
  // 0x4 is still pending: answered at once, no round trip.
  EXPECT_EQ(link.wait(1000, 0x4 | 0x8), 0x4u);
  EXPECT_EQ(sim.writes.size(), 1u);
  EXPECT_EQ(link.stats().waits, 1u);
  EXPECT_EQ(link.wait(1000, 0x10), 0x10u);
  EXPECT_EQ(sim.writes.size(), 1u);
  // Nothing left pending for 0x4: this one goes to the simulator.
  sim.wake(1000, 0);
  EXPECT_EQ(link.wait(1000, 0x4), 0u);
  EXPECT_EQ(sim.writes.size(), 2u);
  EXPECT_EQ(link.now_us(), 1000u);
}

TEST(WireLink, WaitInsideTheHorizonNeedsNoRoundTrip) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireWatchdog wdt(link);
  sim.wake(100, 0, {}, /*horizon=*/10000);
  EXPECT_EQ(link.wait(100, 0x1), 0u);  // at once: nothing before 100 can happen
  EXPECT_EQ(link.now_us(), 100u);
  ASSERT_EQ(sim.writes.size(), 1u);
  // Inside the horizon: the clock just moves, nothing is written.
  EXPECT_EQ(link.wait(1000, 0x1), 0u);
  wdt.kick();
  EXPECT_EQ(link.wait(10000, 0x1), 0u);
  EXPECT_EQ(link.now_us(), 10000u);
  EXPECT_EQ(sim.writes.size(), 1u);
  EXPECT_EQ(link.stats().local_waits, 2u);
  EXPECT_EQ(link.stats().waits, 1u);
  EXPECT_EQ(link.wait(10000, 0x1), 0u);  // a deadline already reached
  EXPECT_EQ(sim.writes.size(), 1u);
  // Past the horizon: one write tells the simulator when the kick happened
  // (advance frames) and waits.
  sim.wake(20000, 0x1, {}, 20000);
  EXPECT_EQ(link.wait(20000, 0x1), 0x1u);
  ASSERT_EQ(sim.writes.size(), 2u);
  EXPECT_EQ(types_of(sim.frames[1]),
            (std::vector<Type>{Type::advance, Type::wdt_kick, Type::advance, Type::wait}));
  Reader a1(sim.frames[1][0].payload.data(), sim.frames[1][0].payload.size());
  EXPECT_EQ(a1.u64(), 1000u);
  Reader a2(sim.frames[1][2].payload.data(), sim.frames[1][2].payload.size());
  EXPECT_EQ(a2.u64(), 10000u);
  EXPECT_EQ(link.now_us(), 20000u);
}

TEST(WireLink, ShutdownIsAlwaysDelivered) {
  FakeSim sim;
  Link link(sim);
  sim.wake(50, hal::kEventShutdown | 0x8);
  EXPECT_EQ(link.wait(1000, 0x1), hal::kEventShutdown);
}

// ------------------------------------------------------------------ UART RX

TEST(WireLink, UartRecordsInAWakeReachTheirUart) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireUart console(link, 0, 115200, 1u << 0);
  hal::wire::WireUart gps(link, 2, 9600, 1u << 1);
  Bytes records = uart_record(0, "hello");
  const Bytes more = uart_record(2, "$GPGGA");
  records.insert(records.end(), more.begin(), more.end());
  const Bytes unknown_port = uart_record(3, "lost");
  records.insert(records.end(), unknown_port.begin(), unknown_port.end());
  const Bytes again = uart_record(0, " world");
  records.insert(records.end(), again.begin(), again.end());
  sim.wake(10, (1u << 0) | (1u << 1), records);
  EXPECT_EQ(link.wait(100, (1u << 0) | (1u << 1)), (1u << 0) | (1u << 1));
  EXPECT_EQ(read_all(console), "hello world");
  EXPECT_EQ(read_all(gps), "$GPGGA");
  EXPECT_EQ(console.rx_event(), 1u << 0);
  EXPECT_EQ(gps.rx_event(), 1u << 1);
  EXPECT_EQ(console.rx_overruns(), 0u);
  EXPECT_EQ(link.stats().errors, 0u);
}

TEST(WireLink, UartRingOverflowIsCountedAndKeepsTheOldestBytes) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireUart uart(link, 0, 115200, 1);
  std::string first(1000, 'a'), second(1000, 'b');
  for (size_t i = 0; i < first.size(); ++i) first[i] = static_cast<char>('a' + i % 26);
  sim.wake(1, 1, uart_record(0, first));
  sim.wake(2, 1, uart_record(0, second));
  link.wait(10, 1);
  link.wait(10, 1);
  EXPECT_EQ(uart.rx_overruns(), 2000u - hal::wire::WireUart::kRxRing);
  const std::string got = read_all(uart);
  ASSERT_EQ(got.size(), hal::wire::WireUart::kRxRing);
  EXPECT_EQ(got.substr(0, 1000), first);
  EXPECT_EQ(got.substr(1000), std::string(hal::wire::WireUart::kRxRing - 1000, 'b'));
  // Room again after reading.
  sim.wake(3, 1, uart_record(0, "z"));
  link.wait(10, 1);
  EXPECT_EQ(read_all(uart), "z");
}

TEST(WireLink, MalformedWakeRecordIsCounted) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireUart uart(link, 0, 115200, 1);
  Bytes rec = uart_record(0, "abc");
  rec[2] = 50;  // claims 50 bytes, has 3
  sim.wake(1, 1, rec);
  EXPECT_EQ(link.wait(10, 1), 1u);
  EXPECT_EQ(read_all(uart), "");
  EXPECT_EQ(link.stats().errors, 1u);
  EXPECT_FALSE(link.broken());
}

// -------------------------------------------------------------- a broken link

TEST(WireLink, ReplyOfTheWrongTypeBreaksTheLink) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireAdcChannel adc(link, 0);
  sim.reply(Type::store_done, 10, {0});
  uint32_t mv = 99;
  EXPECT_EQ(adc.read_mv(mv), Status::io_error);
  EXPECT_EQ(mv, 99u);
  EXPECT_TRUE(link.broken());
  EXPECT_EQ(link.stats().errors, 1u);
  // From now on nothing is sent, requests fail, waits return shutdown.
  const size_t writes = sim.writes.size();
  EXPECT_EQ(adc.read_mv(mv), Status::io_error);
  EXPECT_EQ(link.wait(100, 1), hal::kEventShutdown);
  hal::wire::WireWatchdog(link).kick();
  EXPECT_FALSE(link.flush());
  EXPECT_EQ(sim.writes.size(), writes);
}

TEST(WireLink, WakeOfTheWrongTypeBreaksTheLink) {
  FakeSim sim;
  Link link(sim);
  sim.reply(Type::time, 10);
  EXPECT_EQ(link.wait(100, 1), hal::kEventShutdown);
  EXPECT_TRUE(link.broken());
}

TEST(WireLink, EndOfStreamBreaksTheLink) {
  FakeSim sim;  // no replies scripted: the read sees end of stream
  Link link(sim);
  hal::wire::WireAdcChannel adc(link, 0);
  uint32_t mv = 0;
  EXPECT_EQ(adc.read_mv(mv), Status::io_error);
  EXPECT_TRUE(link.broken());
}

TEST(WireLink, FailedWriteBreaksTheLink) {
  FakeSim sim;
  sim.fail_writes = true;
  Link link(sim);
  EXPECT_EQ(link.wait(100, 1), hal::kEventShutdown);
  EXPECT_TRUE(link.broken());
}

TEST(WireLink, StatusByteOfAReplyIsTheCallsResult) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  const uint8_t tx[3] = {0xC0, 0x00, 0x00};
  uint8_t rx[3] = {};
  sim.reply(Type::spi_data, 5, {static_cast<uint8_t>(Status::ok), 0x11, 0x22, 0x33});
  ASSERT_EQ(radio.transfer(tx, rx, 3), Status::ok);
  EXPECT_EQ(rx[0], 0x11);
  EXPECT_EQ(rx[2], 0x33);
  const Frame req = sim.all_frames().back();
  EXPECT_EQ(req.type, Type::spi_xfer);
  EXPECT_EQ(req.payload, (Bytes{1, 3, 0xC0, 0x00, 0x00}));
  sim.reply(Type::spi_data, 6, {static_cast<uint8_t>(Status::no_device), 0, 0, 0});
  EXPECT_EQ(radio.transfer(tx, rx, 3), Status::no_device);
  sim.reply(Type::spi_data, 7, {static_cast<uint8_t>(Status::ok), 0x11});  // too short
  EXPECT_EQ(radio.transfer(tx, rx, 3), Status::io_error);
  EXPECT_FALSE(link.broken());  // a bad answer to a good question is not a broken link
}

// A pin of another backend: transfer_when falls back to its wait_level().
class ScriptedPin final : public hal::GpioPin {
 public:
  Status configure(hal::PinMode, hal::Edge) override { return Status::ok; }
  void write(bool) override {}
  bool read() override { return false; }
  Status wait_level(bool level, uint32_t timeout_us) override {
    ++waits;
    last_level = level;
    last_timeout_us = timeout_us;
    return answer;
  }
  hal::EventMask edge_event() const override { return 0; }
  Status answer = Status::ok;
  int waits = 0;
  bool last_level = true;
  uint32_t last_timeout_us = 0;
};

TEST(WireLink, TransferWhenOnALinkPinIsOneRequest) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin busy(link, 0x0104, 0);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  const uint8_t tx[3] = {0xC0, 0x01, 0x02};
  uint8_t rx[3] = {};
  sim.reply(Type::spi_data, 5, {static_cast<uint8_t>(Status::ok), 0x11, 0x22, 0x33});
  ASSERT_EQ(radio.transfer_when(busy, false, 10000, tx, rx, 3), Status::ok);
  EXPECT_EQ(rx[0], 0x11);
  EXPECT_EQ(rx[2], 0x33);
  const auto all = sim.all_frames();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].type, Type::spi_xfer_when);
  // bus, cs, u16 pin, u8 level, u32 timeout, tx bytes
  EXPECT_EQ(all[0].payload, (Bytes{1, 3, 0x04, 0x01, 0, 0x10, 0x27, 0, 0, 0xC0, 0x01, 0x02}));
  EXPECT_EQ(link.stats().requests, 1u);
  EXPECT_EQ(link.now_us(), 5u);
}

TEST(WireLink, TransferWhenTimeoutTransfersNothingAndOtherAnswersAreChecked) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin busy(link, 0x0104, 0);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  const uint8_t tx[2] = {0x80, 0x00};
  uint8_t rx[2] = {0xEE, 0xEE};
  sim.reply(Type::spi_data, 10005, {static_cast<uint8_t>(Status::timeout)});
  EXPECT_EQ(radio.transfer_when(busy, true, 10000, tx, rx, 2), Status::timeout);
  EXPECT_EQ(rx[0], 0xEE);  // untouched
  EXPECT_EQ(sim.all_frames().back().payload[4], 1);  // level high
  EXPECT_EQ(link.now_us(), 10005u);
  sim.reply(Type::spi_data, 10006, {static_cast<uint8_t>(Status::no_device)});
  EXPECT_EQ(radio.transfer_when(busy, false, 10000, tx, rx, 2), Status::no_device);
  sim.reply(Type::spi_data, 10007, {static_cast<uint8_t>(Status::ok), 0x11});  // too short
  EXPECT_EQ(radio.transfer_when(busy, false, 10000, tx, rx, 2), Status::io_error);
  EXPECT_FALSE(link.broken());
  uint8_t big[hal::wire::WireSpiDevice::kMaxTransfer + 1] = {};
  EXPECT_EQ(radio.transfer_when(busy, false, 10000, big, big, sizeof big), Status::invalid_argument);
  EXPECT_EQ(sim.all_frames().size(), 3u);
}

TEST(WireLink, TransferWhenOnAnotherPinWaitsThroughItThenTransfers) {
  FakeSim sim;
  Link link(sim);
  Link other_link(sim);
  hal::wire::WireGpioPin foreign(other_link, 0x0104, 0);  // same id, another link
  hal::wire::WireSpiDevice radio(link, 1, 3);
  ScriptedPin pin;
  const uint8_t tx[1] = {0xC0};
  uint8_t rx[1] = {};
  sim.reply(Type::spi_data, 7, {static_cast<uint8_t>(Status::ok), 0x42});
  ASSERT_EQ(radio.transfer_when(pin, false, 1234, tx, rx, 1), Status::ok);
  EXPECT_EQ(pin.waits, 1);
  EXPECT_FALSE(pin.last_level);
  EXPECT_EQ(pin.last_timeout_us, 1234u);
  EXPECT_EQ(rx[0], 0x42);
  EXPECT_EQ(types_of(sim.all_frames()), (std::vector<Type>{Type::spi_xfer}));
  pin.answer = Status::timeout;  // the line never got there: no transfer
  EXPECT_EQ(radio.transfer_when(pin, false, 1234, tx, rx, 1), Status::timeout);
  EXPECT_EQ(sim.all_frames().size(), 1u);
  // The foreign link's pin is waited for on its own link, then the transfer on ours.
  sim.reply(Type::gpio_waited, 8, {static_cast<uint8_t>(Status::ok)});
  sim.reply(Type::spi_data, 9, {static_cast<uint8_t>(Status::ok), 0x43});
  ASSERT_EQ(radio.transfer_when(foreign, false, 1234, tx, rx, 1), Status::ok);
  EXPECT_EQ(types_of(sim.all_frames()),
            (std::vector<Type>{Type::spi_xfer, Type::gpio_wait_level, Type::spi_xfer}));
}

// ------------------------------------------------------------------ transfer_each_when

TEST(WireLink, TransferEachWhenIsOneRequestInOrderWithTheLengths) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin busy(link, 0x0104, 0);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  uint8_t a[2] = {0x80, 0x00}, b[1] = {0xC0}, c[3] = {0x1B, 0x00, 0x00};
  const hal::SpiTransaction t[3] = {{a, a, 2}, {b, b, 1}, {c, c, 3}};
  sim.reply(Type::spi_batch_data, 40, {static_cast<uint8_t>(Status::ok), 3, 0, 0x11, 0x12, 0x21, 0x31, 0x32, 0x33});
  size_t done = 99;
  ASSERT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::ok);
  EXPECT_EQ(done, 3u);
  EXPECT_EQ((Bytes{a[0], a[1], b[0], c[0], c[1], c[2]}), (Bytes{0x11, 0x12, 0x21, 0x31, 0x32, 0x33}));
  const auto all = sim.all_frames();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].type, Type::spi_batch_when);
  // bus, cs, u16 pin, u8 level, u32 timeout, u16 count, then u16 length and bytes of each
  EXPECT_EQ(all[0].payload, (Bytes{1, 3, 0x04, 0x01, 0, 0x10, 0x27, 0, 0, 3, 0, 2, 0, 0x80, 0x00, 1, 0, 0xC0, 3, 0,
                                   0x1B, 0x00, 0x00}));
  EXPECT_EQ(link.stats().requests, 1u);
  EXPECT_EQ(link.now_us(), 40u);
}

TEST(WireLink, TransferEachWhenStopsAtATimeoutInTheMiddle) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin busy(link, 0x0104, 0);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  uint8_t a[2] = {0x80, 0x00}, b[2] = {0x81, 0x00}, c[2] = {0x82, 0x00};
  const hal::SpiTransaction t[3] = {{a, a, 2}, {b, b, 2}, {c, c, 2}};
  // The first went through; BUSY never fell for the second.
  sim.reply(Type::spi_batch_data, 10040, {static_cast<uint8_t>(Status::timeout), 1, 0, 0x11, 0x12});
  size_t done = 99;
  EXPECT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::timeout);
  EXPECT_EQ(done, 1u);
  EXPECT_EQ(a[0], 0x11);
  EXPECT_EQ(b[0], 0x81);  // untouched
  EXPECT_EQ(c[0], 0x82);
  // Answers that do not fit the question break nothing but the call.
  sim.reply(Type::spi_batch_data, 10041, {static_cast<uint8_t>(Status::ok), 1, 0, 0x11, 0x12});  // ok but 1 of 3
  EXPECT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::io_error);
  sim.reply(Type::spi_batch_data, 10042, {static_cast<uint8_t>(Status::ok), 3, 0, 0x11});  // too short
  EXPECT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::io_error);
  sim.reply(Type::spi_batch_data, 10043, {static_cast<uint8_t>(Status::no_device), 0, 0});
  EXPECT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::no_device);
  EXPECT_EQ(done, 0u);
  EXPECT_FALSE(link.broken());
}

TEST(WireLink, TransferEachWhenSplitsWhatDoesNotFitOneFrame) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin busy(link, 0x0104, 0);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  constexpr size_t kLen = 400;  // two fit a frame, three do not
  static uint8_t buf[3][kLen];
  hal::SpiTransaction t[3];
  for (size_t i = 0; i < 3; ++i) {
    for (size_t k = 0; k < kLen; ++k) buf[i][k] = static_cast<uint8_t>(i + 1);
    t[i] = {buf[i], buf[i], kLen};
  }
  Bytes first{static_cast<uint8_t>(Status::ok), 2, 0};
  first.insert(first.end(), 2 * kLen, 0xA0);
  Bytes second{static_cast<uint8_t>(Status::ok), 1, 0};
  second.insert(second.end(), kLen, 0xB0);
  sim.reply(Type::spi_batch_data, 50, first);
  sim.reply(Type::spi_batch_data, 60, second);
  size_t done = 0;
  ASSERT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::ok);
  EXPECT_EQ(done, 3u);
  const auto all = sim.all_frames();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].payload[9], 2);  // count
  EXPECT_EQ(all[1].payload[9], 1);
  EXPECT_EQ(all[1].payload[13], 3);  // the third transaction's first byte
  EXPECT_EQ(buf[1][kLen - 1], 0xA0);
  EXPECT_EQ(buf[2][0], 0xB0);
  // A timeout in the first part: the second is never sent.
  Bytes fail{static_cast<uint8_t>(Status::timeout), 1, 0};
  fail.insert(fail.end(), kLen, 0xC0);
  sim.reply(Type::spi_batch_data, 70, fail);
  EXPECT_EQ(radio.transfer_each_when(busy, false, 10000, t, 3, done), Status::timeout);
  EXPECT_EQ(done, 1u);
  EXPECT_EQ(sim.all_frames().size(), 3u);
}

TEST(WireLink, TransferEachWhenOnAnotherPinIsTheLoopOfTransferWhen) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireSpiDevice radio(link, 1, 3);
  ScriptedPin pin;
  uint8_t a[1] = {0xC0}, b[1] = {0xC0};
  const hal::SpiTransaction t[2] = {{a, a, 1}, {b, b, 1}};
  sim.reply(Type::spi_data, 7, {static_cast<uint8_t>(Status::ok), 0x42});
  sim.reply(Type::spi_data, 8, {static_cast<uint8_t>(Status::ok), 0x43});
  size_t done = 0;
  ASSERT_EQ(radio.transfer_each_when(pin, false, 1234, t, 2, done), Status::ok);
  EXPECT_EQ(done, 2u);
  EXPECT_EQ(pin.waits, 2);
  EXPECT_EQ(b[0], 0x43);
  EXPECT_EQ(types_of(sim.all_frames()), (std::vector<Type>{Type::spi_xfer, Type::spi_xfer}));
  pin.answer = Status::timeout;
  EXPECT_EQ(radio.transfer_each_when(pin, false, 1234, t, 2, done), Status::timeout);
  EXPECT_EQ(done, 0u);
  EXPECT_EQ(sim.all_frames().size(), 2u);
}

TEST(WireLink, PinsRegisterWithTheirLink) {
  FakeSim sim;
  Link link(sim);
  hal::wire::WireGpioPin a(link, 0x0101, 0);
  hal::wire::WireGpioPin b(link, 0x0104, 0);
  ScriptedPin stranger;
  uint16_t id = 0;
  ASSERT_TRUE(link.pin_id(b, id));
  EXPECT_EQ(id, 0x0104);
  ASSERT_TRUE(link.pin_id(a, id));
  EXPECT_EQ(id, 0x0101);
  EXPECT_FALSE(link.pin_id(stranger, id));
  EXPECT_TRUE(link.attach_pin(a, 0x0102));  // the same object again: its id updated, no new slot
  ASSERT_TRUE(link.pin_id(a, id));
  EXPECT_EQ(id, 0x0102);
  ScriptedPin others[Link::kMaxPins];
  for (size_t i = 0; i < Link::kMaxPins - 2; ++i) EXPECT_TRUE(link.attach_pin(others[i], 1)) << i;
  EXPECT_FALSE(link.attach_pin(others[Link::kMaxPins - 2], 1));  // full
  // A pin that found the table full still works: transfer_when waits through it.
  hal::wire::WireGpioPin late(link, 0x0105, 0);
  EXPECT_FALSE(link.pin_id(late, id));
  hal::wire::WireSpiDevice radio(link, 1, 3);
  const uint8_t tx[1] = {0xC0};
  uint8_t rx[1] = {};
  sim.reply(Type::gpio_waited, 8, {static_cast<uint8_t>(Status::ok)});
  sim.reply(Type::spi_data, 9, {static_cast<uint8_t>(Status::ok), 0x43});
  ASSERT_EQ(radio.transfer_when(late, false, 1234, tx, rx, 1), Status::ok);
  EXPECT_EQ(types_of(sim.all_frames()), (std::vector<Type>{Type::gpio_wait_level, Type::spi_xfer}));
}

// A reply too short to hold its timestamp must not move the clock backwards
// (hal::Clock: "never goes backwards").
TEST(WireLink, MalformedReplyDoesNotMoveTheClockBackwards) {
  FakeSim sim;
  Link link(sim);
  sim.wake(5000, 0);
  link.wait(5000, 0);
  ASSERT_EQ(link.now_us(), 5000u);
  sim.reply_raw(frame_bytes(Type::wake, {0x01, 0x02, 0x03}));  // 3 bytes, no u64
  EXPECT_EQ(link.wait(6000, 0), hal::kEventShutdown);
  EXPECT_TRUE(link.broken());
  EXPECT_GE(link.now_us(), 5000u);
}

// -------------------------------------------------------------------- HELLO

TEST(WireLink, HelloSendsVersionKindAndNameAndParsesTheAck) {
  FakeSim sim;
  Link link(sim);
  sim.hello_ack(hal::wire::kVersion, 2, hal::ResetCause::watchdog, 0xDEADBEEF,
                "name=sat-3 deploy_wait_s=5");
  HelloAck ack;
  ASSERT_TRUE(link.hello(NodeKind::qemu, "sat-3", ack));
  EXPECT_FALSE(link.broken());
  EXPECT_EQ(ack.version, hal::wire::kVersion);
  EXPECT_EQ(ack.node_index, 2);
  EXPECT_EQ(ack.reset_cause, hal::ResetCause::watchdog);
  EXPECT_EQ(ack.seed, 0xDEADBEEFu);
  EXPECT_STREQ(ack.config, "name=sat-3 deploy_wait_s=5");
  const Frame h = sim.all_frames().front();
  EXPECT_EQ(h.type, Type::hello);
  EXPECT_EQ(h.payload, (Bytes{0x01, 0x00, 0x01, 's', 'a', 't', '-', '3'}));
}

TEST(WireLink, HelloTruncatesAnOverlongConfig) {
  FakeSim sim;
  Link link(sim);
  const std::string cfg(300, 'k');
  sim.hello_ack(hal::wire::kVersion, 0, hal::ResetCause::power_on, 1, cfg);
  HelloAck ack;
  ASSERT_TRUE(link.hello(NodeKind::host, "n", ack));
  EXPECT_EQ(std::string(ack.config), cfg.substr(0, sizeof(ack.config) - 1));
}

TEST(WireLink, HelloVersionMismatchFails) {
  FakeSim sim;
  Link link(sim);
  sim.hello_ack(hal::wire::kVersion + 1, 0, hal::ResetCause::power_on, 1, "");
  HelloAck ack;
  EXPECT_FALSE(link.hello(NodeKind::host, "n", ack));
  EXPECT_TRUE(link.broken());
}

TEST(WireLink, HelloAnsweredWithAnErrorFails) {
  FakeSim sim;
  Link link(sim);
  sim.reply(Type::error, 0, {static_cast<uint8_t>(hal::wire::ErrorCode::version_mismatch)});
  HelloAck ack;
  EXPECT_FALSE(link.hello(NodeKind::host, "n", ack));
  EXPECT_TRUE(link.broken());
}

// An ack with a timestamp but only part of the fixed fields must fail the
// handshake, not crash the node. Run in a child process so a crash is a
// failed expectation rather than the end of the test binary.
TEST(WireLinkDeathTest, HelloWithAShortAckFailsCleanly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  for (size_t body_len = 0; body_len < 9; ++body_len) {
    EXPECT_EXIT(
        {
          FakeSim sim;
          Link link(sim);
          Bytes payload;
          put_u64(payload, 0);  // now
          put_u64(payload, 0);  // horizon
          for (size_t i = 0; i < body_len; ++i) payload.push_back(i == 0 ? 0x01 : 0x00);
          sim.reply_raw(frame_bytes(Type::hello_ack, payload));
          HelloAck ack;
          const bool ok = link.hello(NodeKind::host, "n", ack);
          std::exit(!ok && link.broken() ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "")
        << "hello_ack with " << body_len << " bytes after the timestamp";
  }
}

}  // namespace
