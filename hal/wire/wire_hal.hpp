// hal/ interfaces implemented over the simulator bus. Used by the host node
// (socket) and the QEMU image (semihosting FIFOs) alike.
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/adc.hpp"
#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "hal/i2c.hpp"
#include "hal/power.hpp"
#include "hal/reset_info.hpp"
#include "hal/spi.hpp"
#include "hal/storage.hpp"
#include "hal/uart.hpp"
#include "hal/watchdog.hpp"
#include "hal/wire/link.hpp"

namespace hal::wire {

// Simulated time: the timestamp of the last frame from the simulator. Reading
// it costs no round trip, because time only moves while the node waits.
class WireClock final : public Clock {
 public:
  explicit WireClock(Link& link) : link_(link) {}
  uint64_t now_us() override { return link_.now_us(); }

 private:
  Link& link_;
};

class WirePower final : public Power {
 public:
  explicit WirePower(Link& link) : link_(link) {}
  EventMask sleep_until(uint64_t deadline_us, EventMask wake_mask) override {
    return link_.wait(deadline_us, wake_mask);
  }

 private:
  Link& link_;
};

class WireSpiDevice final : public SpiDevice {
 public:
  WireSpiDevice(Link& link, uint8_t bus, uint8_t cs) : link_(link), bus_(bus), cs_(cs) {}
  Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) override;
  Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask,
              uint8_t value, uint32_t interval_us, uint32_t timeout_us) override;
  // One spi_xfer_when request when `ready` is a pin of this link (the
  // simulator waits for the level and transfers at that time); otherwise
  // the default, wait_level() then transfer().
  Status transfer_when(GpioPin& ready, bool level, uint32_t timeout_us, const uint8_t* tx, uint8_t* rx,
                       size_t len) override;
  // One spi_batch_when request per chunk that fits a frame (kMaxBatch bytes
  // of request: a header, then u16 length and the bytes of each
  // transaction); otherwise, or for a pin of another backend, the default.
  Status transfer_each_when(GpioPin& ready, bool level, uint32_t timeout_us, const SpiTransaction* t, size_t n,
                            size_t& done) override;
  static constexpr size_t kMaxTransfer = kMaxPayload - 32;
  static constexpr size_t kBatchHeader = 11;  // bus, cs, pin, level, timeout, count
  static constexpr size_t kMaxBatch = kMaxPayload - 32;

 private:
  Link& link_;
  uint8_t bus_, cs_;
};

class WireI2cBus final : public I2cBus {
 public:
  WireI2cBus(Link& link, uint8_t bus) : link_(link), bus_(bus) {}
  Status transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                  size_t rlen) override;

 private:
  Link& link_;
  uint8_t bus_;
};

class WireUart final : public Uart, public UartRxSink {
 public:
  WireUart(Link& link, uint8_t port, uint32_t baud, EventMask rx_event);
  Status write(const uint8_t* data, size_t len) override;
  size_t read(uint8_t* out, size_t cap) override;
  uint32_t rx_overruns() const override { return overruns_; }
  EventMask rx_event() const override { return rx_event_; }
  void deliver(const uint8_t* data, size_t len) override;
  static constexpr size_t kRxRing = 1024;

 private:
  Link& link_;
  uint8_t port_;
  EventMask rx_event_;
  uint8_t ring_[kRxRing];
  size_t head_ = 0, count_ = 0;
  uint32_t overruns_ = 0;
};

// Registers itself with its link (Link::pin_id), hence not copyable. Like
// every object of a board it lives as long as its link: no destructor, so
// that the QEMU image registers none (cmake/check_symbols.cmake).
class WireGpioPin final : public GpioPin {
 public:
  WireGpioPin(Link& link, uint16_t pin, EventMask edge_event)
      : link_(link), pin_(pin), event_(edge_event) {
    link_.attach_pin(*this, pin_);
  }
  WireGpioPin(const WireGpioPin&) = delete;
  WireGpioPin& operator=(const WireGpioPin&) = delete;
  Status configure(PinMode mode, Edge edge) override;
  void write(bool level) override;
  bool read() override;
  Status wait_level(bool level, uint32_t timeout_us) override;
  EventMask edge_event() const override { return event_; }

 private:
  Link& link_;
  uint16_t pin_;
  EventMask event_;
};

class WireAdcChannel final : public AdcChannel {
 public:
  WireAdcChannel(Link& link, uint8_t channel) : link_(link), channel_(channel) {}
  Status read_mv(uint32_t& millivolts) override;

 private:
  Link& link_;
  uint8_t channel_;
};

class WireStorage final : public Storage {
 public:
  WireStorage(Link& link, uint8_t device) : link_(link), device_(device) {}
  StorageGeometry geometry() const override;
  Status read(uint32_t addr, uint8_t* out, size_t len) override;
  Status program(uint32_t addr, const uint8_t* data, size_t len) override;
  Status erase(uint32_t addr) override;
  static constexpr size_t kMaxChunk = kMaxPayload - 32;

 private:
  Link& link_;
  uint8_t device_;
  mutable StorageGeometry geometry_{};
  mutable bool have_geometry_ = false;
};

class WireWatchdog final : public Watchdog {
 public:
  explicit WireWatchdog(Link& link) : link_(link) {}
  Status start(uint32_t timeout_ms) override;
  void kick() override;

 private:
  Link& link_;
};

class WireResetInfo final : public ResetInfo {
 public:
  WireResetInfo(Link& link, ResetCause cause) : link_(link), cause_(cause) {}
  ResetCause cause() override { return cause_; }
  void reset_now() override;

 private:
  Link& link_;
  ResetCause cause_;
};

}  // namespace hal::wire
