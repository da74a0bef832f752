// Fuzz target: hal/wire/link.{hpp,cpp} and wire_hal.{hpp,cpp}, the node's end
// of the simulator bus, with the fuzz input as everything the simulator says.
//
// Input: [chunk] [nops] [op x nops] [simulator byte stream...]
//   chunk  bytes per read_some() at most (0: as many as asked for)
//   nops   bits 0..6: number of op bytes that follow (taken mod 17; 0 = one
//          of each); bit 7: give every frame-shaped run in the stream its
//          right CRC first (support/fix_crcs.hpp), to get past the CRCs
//   op     kind = op % 9, arg = op / 9 (see run_op)
// The node says hello, then runs the ops (storage, ADC, GPIO, SPI, I2C
// requests, waits with UART records). Checked: nothing crashes or reads out
// of bounds; the link's clock never moves backwards; a broken link stays
// broken; the HELLO_ACK config is NUL-terminated; read_some() is never asked
// for 0 bytes; and every byte the node writes decodes as a well-formed frame.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "hal/wire/codec.hpp"
#include "hal/wire/link.hpp"
#include "hal/wire/wire_hal.hpp"
#include "tests/fuzz/support/fix_crcs.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace hal::wire;

namespace {

class FuzzStream final : public ByteStream {
 public:
  FuzzStream(const uint8_t* data, size_t len, size_t chunk) : data_(data), len_(len), chunk_(chunk) {}

  bool write_all(const uint8_t* data, size_t len) override {
    FUZZ_CHECK(len > 0);
    FUZZ_CHECK(len <= 2 * kMaxFrame);
    // What the node sends must be whole, valid frames.
    size_t off = 0;
    while (off < len) {
      FrameView f{};
      size_t used = 0;
      FUZZ_CHECK(decode_frame(data + off, len - off, f, &used) == DecodeResult::ok);
      off += used;
      ++frames_written;
      if (f.type == Type::advance || f.type == Type::wait) {
        Reader r(f.payload, f.len);
        const uint64_t t = r.u64();
        FUZZ_CHECK(!r.failed());
        // ADVANCE reports the node's clock, which only moves forwards; a WAIT
        // asks for a time after it.
        if (f.type == Type::advance) {
          FUZZ_CHECK(t >= last_advance);
          last_advance = t;
        } else {
          FUZZ_CHECK(t > last_advance);
        }
      }
    }
    return true;
  }

  size_t read_some(uint8_t* out, size_t cap) override {
    FUZZ_CHECK(cap > 0);
    FUZZ_CHECK(cap <= 2 * kMaxFrame);
    size_t n = len_ - pos_;
    if (chunk_ && n > chunk_) n = chunk_;
    if (n > cap) n = cap;
    if (n == 0) return 0;  // end of the input: the simulator hung up
    std::memcpy(out, data_ + pos_, n);
    pos_ += n;
    return n;
  }

  uint64_t frames_written = 0;
  uint64_t last_advance = 0;

 private:
  const uint8_t* data_;
  size_t len_;
  size_t chunk_;
  size_t pos_ = 0;
};

constexpr hal::EventMask kUartEvent = 1u << 4;
constexpr hal::EventMask kEdgeEvent = 1u << 5;

struct Node {
  explicit Node(Link& l)
      : link(l),
        clock(l),
        power(l),
        storage(l, 0),
        adc(l, 1),
        pin(l, 7, kEdgeEvent),
        spi(l, 0, 1),
        i2c(l, 0),
        uart(l, 0, 9600, kUartEvent),
        wdt(l) {}
  Link& link;
  WireClock clock;
  WirePower power;
  WireStorage storage;
  WireAdcChannel adc;
  WireGpioPin pin;
  WireSpiDevice spi;
  WireI2cBus i2c;
  WireUart uart;
  WireWatchdog wdt;
};

void run_op(Node& n, uint8_t op) {
  const unsigned kind = op % 9;
  const unsigned arg = op / 9;  // 0..28
  switch (kind) {
    case 0: {  // storage read: 1..1037 bytes (more than one chunk at the top)
      const size_t len = 1 + arg * 37;
      std::vector<uint8_t> out(len);
      (void)n.storage.read(arg * 97u, out.data(), len);
      break;
    }
    case 1: {
      const hal::StorageGeometry g = n.storage.geometry();
      (void)g;
      break;
    }
    case 2: {
      uint32_t mv = 0;
      (void)n.adc.read_mv(mv);
      break;
    }
    case 3:
      (void)n.pin.read();
      n.pin.write(arg & 1);
      break;
    case 4:
      (void)n.pin.wait_level(arg & 1, arg * 1000u);
      break;
    case 5: {  // a wait, then drain what UART records delivered
      const uint64_t until = n.clock.now_us() + 1 + uint64_t(arg) * arg * 1000;
      const hal::EventMask fired = n.power.sleep_until(until, kUartEvent | (arg & 1 ? kEdgeEvent : 0));
      (void)fired;
      uint8_t buf[300];
      size_t got = 0, total = 0;
      while ((got = n.uart.read(buf, sizeof(buf))) > 0) {
        FUZZ_CHECK(got <= sizeof(buf));
        total += got;
        FUZZ_CHECK(total <= WireUart::kRxRing);
      }
      break;
    }
    case 6: {
      std::vector<uint8_t> tx(arg + 1, 0x5A), rx(arg + 1);
      (void)n.spi.transfer(tx.data(), rx.data(), tx.size());
      if (arg > 0) (void)n.spi.poll(tx.data(), rx.data(), tx.size(), arg % tx.size(), 0x80, 0, 10, 1000);
      break;
    }
    case 7: {
      std::vector<uint8_t> w(arg % 4, 0x11), r(arg);
      (void)n.i2c.transfer(0x50, w.data(), w.size(), r.data(), r.size());
      break;
    }
    case 8: {
      std::vector<uint8_t> data(arg, 0x00);
      if (arg & 1)
        (void)n.storage.erase(arg * 4096u);
      else
        (void)n.storage.program(arg * 16u, data.data(), data.size());
      n.wdt.kick();
      const char msg[] = "hello from the fuzzer\n";
      (void)n.uart.write(reinterpret_cast<const uint8_t*>(msg), sizeof(msg) - 1);
      break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t chunk = data[0];
  size_t nops = (data[1] & 0x7F) % 17;
  const bool fix = (data[1] & 0x80) != 0;
  size_t off = 2;
  std::vector<uint8_t> ops;
  if (nops == 0) {
    for (uint8_t k = 0; k < 9; ++k) ops.push_back(k);
  } else {
    if (size - off < nops) return 0;
    ops.assign(data + off, data + off + nops);
    off += nops;
  }
  // The simulator's bytes in a heap block of exactly their size.
  std::vector<uint8_t> stream(data + off, data + size);
  if (fix) fuzz::fix_crcs(stream.data(), stream.size());
  FuzzStream s(stream.data(), stream.size(), chunk);

  // Both hold frame-sized buffers: keep them off the stack.
  std::unique_ptr<Link> link(new Link(s));
  std::unique_ptr<Node> node(new Node(*link));

  HelloAck ack{};
  const bool hello_ok = link->hello(NodeKind::host, "fuzz-node", ack);
  FUZZ_CHECK(hello_ok != link->broken());
  if (hello_ok) {
    FUZZ_CHECK(ack.version == kVersion);
    FUZZ_CHECK(::strnlen(ack.config, sizeof(ack.config)) < sizeof(ack.config));
  }
  uint64_t last = link->now_us();
  bool was_broken = link->broken();
  for (int round = 0; round < 3; ++round) {
    for (uint8_t op : ops) {
      run_op(*node, op);
      FUZZ_CHECK(link->now_us() >= last);  // the clock never moves backwards
      FUZZ_CHECK(node->clock.now_us() == link->now_us());
      FUZZ_CHECK(!was_broken || link->broken());  // broken stays broken
      if (link->broken()) {
        FUZZ_CHECK(link->now_us() == last || !was_broken);
        FUZZ_CHECK(node->power.sleep_until(link->now_us() + 1, kUartEvent) == hal::kEventShutdown);
      }
      last = link->now_us();
      was_broken = link->broken();
    }
  }
  (void)link->flush();
  const LinkStats& st = link->stats();
  FUZZ_CHECK(st.local_waits + st.waits <= 3 * ops.size());
#ifdef FUZZ_TRACE  // -DFUZZ_TRACE: how far an input gets (for checking seeds)
  std::fprintf(stderr, "hello=%d broken=%d now=%llu requests=%u waits=%u local_waits=%u errors=%u\n",
               hello_ok, link->broken(), static_cast<unsigned long long>(link->now_us()),
               st.requests, st.waits, st.local_waits, st.errors);
#endif
  return 0;
}
