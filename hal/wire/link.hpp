// The node's end of the simulator bus: frames over any byte stream (a socket
// on the host, semihosting FIFOs under QEMU). Posted frames are buffered and
// go out together with the next request or WAIT, so a task that writes its
// console line and sleeps costs one round trip.
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/gpio.hpp"
#include "hal/reset_info.hpp"
#include "hal/status.hpp"
#include "hal/wire/codec.hpp"

namespace hal::wire {

class ByteStream {
 public:
  virtual bool write_all(const uint8_t* data, size_t len) = 0;
  // Blocks until at least one byte is read; returns 0 on end of stream or error.
  virtual size_t read_some(uint8_t* out, size_t cap) = 0;

 protected:
  ~ByteStream() = default;
};

// Receives UART bytes delivered inside WAKE frames.
class UartRxSink {
 public:
  virtual void deliver(const uint8_t* data, size_t len) = 0;

 protected:
  ~UartRxSink() = default;
};

struct HelloAck {
  uint16_t version = 0;
  uint16_t node_index = 0;
  ResetCause reset_cause = ResetCause::unknown;
  uint32_t seed = 0;
  char config[128] = {};  // NUL-terminated "key=value key=value"
};

struct LinkStats {
  uint32_t requests = 0;
  uint32_t waits = 0;        // round trips to the simulator
  uint32_t local_waits = 0;  // waits that ended inside the horizon
  uint32_t errors = 0;  // unexpected or undecodable replies
};

class Link {
 public:
  explicit Link(ByteStream& stream) : stream_(stream) {}

  // Handshake; false (and broken()) on a version mismatch or a dead stream.
  bool hello(NodeKind kind, const char* name, HelloAck& ack);

  // Appends a posted frame; flushes first if the buffer is full.
  void post(Type type, const uint8_t* payload, size_t len);
  // Sends buffered frames plus this request and waits for a reply of type
  // `expect`. The reply payload after its u64 timestamp is copied to `out`
  // (up to cap bytes, *out_len set). Returns io_error on a broken link.
  Status request(Type type, const uint8_t* payload, size_t len, Type expect, uint8_t* out,
                 size_t cap, size_t* out_len);
  // WAIT(until, mask); returns the events the WAKE reported (shutdown when the
  // link is broken) and hands UART data to the registered sinks. A wait that
  // ends before the horizon of the last reply needs no round trip: nothing
  // outside the node can happen to it before then, so its clock simply moves
  // (and an `advance` frame tells the simulator when later frames happened).
  // Every reply carries the horizon anew: a request that starts something
  // (a radio transmission) may bring it closer.
  EventMask wait(uint64_t until_us, EventMask mask);
  bool flush();

  uint64_t now_us() const { return now_us_; }
  bool broken() const { return broken_; }
  const LinkStats& stats() const { return stats_; }
  const DecoderStats& decoder_stats() const { return decoder_.stats(); }
  // Registers the receiver of UART port `port` (up to kMaxUarts).
  bool attach_uart(uint8_t port, UartRxSink& sink);
  // The pins of this link (each WireGpioPin registers itself; they live as
  // long as the link): how a request that names a pin (spi_xfer_when) finds
  // the id of a hal::GpioPin without RTTI. pin_id() is false for a pin of
  // another link or backend, and for one that found the table full (up to
  // kMaxPins; such a pin still works, transfer_when through the default).
  // Attaching an object already known updates its id.
  bool attach_pin(const GpioPin& pin, uint16_t id);
  bool pin_id(const GpioPin& pin, uint16_t& id) const;

  static constexpr size_t kMaxUarts = 4;
  static constexpr size_t kMaxPins = 16;

 private:
  bool read_frame(FrameView& out);
  void handle_wake(Reader& r);

  ByteStream& stream_;
  FrameDecoder decoder_;
  uint8_t tx_[2 * kMaxFrame];
  size_t tx_len_ = 0;
  uint64_t now_us_ = 0;
  uint64_t horizon_us_ = 0;
  bool broken_ = false;
  EventMask pending_ = 0;
  LinkStats stats_;
  struct UartSlot {
    uint8_t port = 0;
    UartRxSink* sink = nullptr;
  } uarts_[kMaxUarts];
  struct PinSlot {
    const GpioPin* pin = nullptr;
    uint16_t id = 0;
  } pins_[kMaxPins];
};

}  // namespace hal::wire
