#include "hal/wire/wire_hal.hpp"

namespace hal::wire {
namespace {

// A request whose reply starts with a status byte: returns the link's error
// or that byte; the reply (status byte included) is in rep[0..rlen).
Status ask(Link& link, Type type, const uint8_t* payload, size_t len, Type expect, uint8_t* rep,
           size_t cap, size_t& rlen) {
  const Status s = link.request(type, payload, len, expect, rep, cap, &rlen);
  if (s != Status::ok) return s;
  if (rlen < 1) return Status::io_error;
  return static_cast<Status>(rep[0]);
}

// The head of spi_xfer_when and spi_batch_when: the device and the handshake.
void put_when(Writer& w, uint8_t bus, uint8_t cs, uint16_t pin, bool level, uint32_t timeout_us) {
  w.u8(bus);
  w.u8(cs);
  w.u16(pin);
  w.u8(level ? 1 : 0);
  w.u32(timeout_us);
}

}  // namespace

Status WireSpiDevice::transfer(const uint8_t* tx, uint8_t* rx, size_t len) {
  if (len > kMaxTransfer) return Status::invalid_argument;
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof(buf));
  w.u8(bus_);
  w.u8(cs_);
  w.bytes(tx, len);  // null tx clocks out zeros
  uint8_t rep[kMaxPayload];
  size_t rlen = 0;
  const Status s = ask(link_, Type::spi_xfer, buf, w.size(), Type::spi_data, rep, sizeof(rep), rlen);
  if (s != Status::ok) return s;
  if (rlen != len + 1) return Status::io_error;
  if (rx)
    for (size_t i = 0; i < len; ++i) rx[i] = rep[1 + i];
  return Status::ok;
}

Status WireSpiDevice::poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask,
                           uint8_t value, uint32_t interval_us, uint32_t timeout_us) {
  if (len > kMaxTransfer || index >= len || interval_us == 0) return Status::invalid_argument;
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof(buf));
  w.u8(bus_);
  w.u8(cs_);
  w.u16(static_cast<uint16_t>(index));
  w.u8(mask);
  w.u8(value);
  w.u32(interval_us);
  w.u32(timeout_us);
  w.bytes(tx, len);
  uint8_t rep[kMaxPayload];
  size_t rlen = 0;
  const Status s = ask(link_, Type::spi_poll, buf, w.size(), Type::spi_data, rep, sizeof(rep), rlen);
  // A timeout still carries the last answer.
  if (s != Status::ok && s != Status::timeout) return s;
  if (rlen != len + 1) return Status::io_error;
  if (rx)
    for (size_t i = 0; i < len; ++i) rx[i] = rep[1 + i];
  return s;
}

Status WireSpiDevice::transfer_when(GpioPin& ready, bool level, uint32_t timeout_us, const uint8_t* tx,
                                    uint8_t* rx, size_t len) {
  uint16_t pin = 0;
  if (!link_.pin_id(ready, pin)) return SpiDevice::transfer_when(ready, level, timeout_us, tx, rx, len);
  if (len > kMaxTransfer) return Status::invalid_argument;
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof(buf));
  put_when(w, bus_, cs_, pin, level, timeout_us);
  w.bytes(tx, len);
  uint8_t rep[kMaxPayload];
  size_t rlen = 0;
  const Status s =
      ask(link_, Type::spi_xfer_when, buf, w.size(), Type::spi_data, rep, sizeof(rep), rlen);
  if (s != Status::ok) return s;  // timeout: nothing was transferred
  if (rlen != len + 1) return Status::io_error;
  if (rx)
    for (size_t i = 0; i < len; ++i) rx[i] = rep[1 + i];
  return Status::ok;
}

// Chunks of the sequence that fit one frame each way; a transaction too
// long for a batch of its own goes as a spi_xfer_when.
Status WireSpiDevice::transfer_each_when(GpioPin& ready, bool level, uint32_t timeout_us, const SpiTransaction* t,
                                         size_t n, size_t& done) {
  done = 0;
  uint16_t pin = 0;
  if (!link_.pin_id(ready, pin)) return SpiDevice::transfer_each_when(ready, level, timeout_us, t, n, done);
  while (done < n) {
    size_t count = 0, size = kBatchHeader;
    while (done + count < n && size + 2 + t[done + count].len <= kMaxBatch) size += 2 + t[done + count++].len;
    if (count == 0) {
      const SpiTransaction& one = t[done];
      const Status s = transfer_when(ready, level, timeout_us, one.tx, one.rx, one.len);
      if (s != Status::ok) return s;
      ++done;
      continue;
    }
    uint8_t buf[kMaxPayload];
    Writer w(buf, sizeof(buf));
    put_when(w, bus_, cs_, pin, level, timeout_us);
    w.u16(static_cast<uint16_t>(count));
    for (size_t i = 0; i < count; ++i) {
      w.u16(static_cast<uint16_t>(t[done + i].len));
      w.bytes(t[done + i].tx, t[done + i].len);  // null tx clocks out zeros
    }
    uint8_t rep[kMaxPayload];
    size_t rlen = 0;
    const Status s = link_.request(Type::spi_batch_when, buf, w.size(), Type::spi_batch_data, rep, sizeof(rep),
                                   &rlen);
    if (s != Status::ok) return s;
    if (rlen < 3) return Status::io_error;
    Reader r(rep, rlen);
    const auto status = static_cast<Status>(r.u8());
    const size_t finished = r.u16();
    size_t expect = 3;
    for (size_t i = 0; i < finished && i < count; ++i) expect += t[done + i].len;
    if (finished > count || (status == Status::ok) != (finished == count) || rlen != expect) return Status::io_error;
    for (size_t i = 0; i < finished; ++i) {
      const SpiTransaction& x = t[done + i];
      if (x.rx)
        for (size_t k = 0; k < x.len; ++k) x.rx[k] = r.u8();
      else
        for (size_t k = 0; k < x.len; ++k) (void)r.u8();
    }
    done += finished;
    if (status != Status::ok) return status;
  }
  return Status::ok;
}

Status WireI2cBus::transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                            size_t rlen) {
  if (wlen > WireSpiDevice::kMaxTransfer || rlen > WireSpiDevice::kMaxTransfer)
    return Status::invalid_argument;
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof(buf));
  w.u8(bus_);
  w.u8(addr);
  w.u16(static_cast<uint16_t>(rlen));
  w.bytes(wdata, wlen);
  uint8_t rep[kMaxPayload];
  size_t n = 0;
  const Status s = ask(link_, Type::i2c_xfer, buf, w.size(), Type::i2c_data, rep, sizeof(rep), n);
  if (s != Status::ok) return s;
  if (n != rlen + 1) return Status::io_error;
  for (size_t i = 0; i < rlen; ++i) rdata[i] = rep[1 + i];
  return Status::ok;
}

WireUart::WireUart(Link& link, uint8_t port, uint32_t baud, EventMask rx_event)
    : link_(link), port_(port), rx_event_(rx_event) {
  uint8_t buf[9];
  Writer w(buf, sizeof(buf));
  w.u8(port);
  w.u32(baud);
  w.u32(rx_event);
  link_.post(Type::uart_config, buf, w.size());
  link_.attach_uart(port, *this);
}

Status WireUart::write(const uint8_t* data, size_t len) {
  constexpr size_t kChunk = kMaxPayload - 1;
  while (len > 0) {
    uint8_t buf[kMaxPayload];
    const size_t n = len < kChunk ? len : kChunk;
    Writer w(buf, sizeof(buf));
    w.u8(port_);
    w.bytes(data, n);
    link_.post(Type::uart_write, buf, w.size());
    data += n;
    len -= n;
  }
  return link_.broken() ? Status::io_error : Status::ok;
}

void WireUart::deliver(const uint8_t* data, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    if (count_ == kRxRing) {
      ++overruns_;
      continue;
    }
    ring_[(head_ + count_) % kRxRing] = data[i];
    ++count_;
  }
}

size_t WireUart::read(uint8_t* out, size_t cap) {
  size_t n = 0;
  while (n < cap && count_ > 0) {
    out[n++] = ring_[head_];
    head_ = (head_ + 1) % kRxRing;
    --count_;
  }
  return n;
}

Status WireGpioPin::configure(PinMode mode, Edge edge) {
  uint8_t buf[8];
  Writer w(buf, sizeof(buf));
  w.u16(pin_);
  w.u8(static_cast<uint8_t>(mode));
  w.u8(static_cast<uint8_t>(edge));
  w.u32(event_);
  link_.post(Type::gpio_config, buf, w.size());
  return link_.broken() ? Status::io_error : Status::ok;
}

void WireGpioPin::write(bool level) {
  uint8_t buf[3];
  Writer w(buf, sizeof(buf));
  w.u16(pin_);
  w.u8(level ? 1 : 0);
  link_.post(Type::gpio_write, buf, w.size());
}

bool WireGpioPin::read() {
  uint8_t buf[2];
  Writer w(buf, sizeof(buf));
  w.u16(pin_);
  uint8_t rep[4];
  size_t n = 0;
  if (link_.request(Type::gpio_read, buf, w.size(), Type::gpio_level, rep, sizeof(rep), &n) !=
          Status::ok ||
      n < 1)
    return false;
  return rep[0] != 0;
}

Status WireGpioPin::wait_level(bool level, uint32_t timeout_us) {
  uint8_t buf[7];
  Writer w(buf, sizeof(buf));
  w.u16(pin_);
  w.u8(level ? 1 : 0);
  w.u32(timeout_us);
  uint8_t rep[4];
  size_t n = 0;
  return ask(link_, Type::gpio_wait_level, buf, w.size(), Type::gpio_waited, rep, sizeof(rep), n);
}

Status WireAdcChannel::read_mv(uint32_t& millivolts) {
  uint8_t rep[8];
  size_t n = 0;
  const Status s =
      ask(link_, Type::adc_read, &channel_, 1, Type::adc_value, rep, sizeof(rep), n);
  if (s != Status::ok) return s;
  if (n != 5) return Status::io_error;
  Reader r(rep + 1, 4);
  millivolts = r.u32();
  return Status::ok;
}

StorageGeometry WireStorage::geometry() const {
  if (!have_geometry_) {
    uint8_t rep[16];
    size_t n = 0;
    const Status s = ask(link_, Type::store_info, &device_, 1, Type::store_geometry,
                                             rep, sizeof(rep), n);
    if (s == Status::ok && n == 13) {
      Reader r(rep + 1, 12);
      geometry_.size = r.u32();
      geometry_.page_size = r.u32();
      geometry_.erase_size = r.u32();
      have_geometry_ = true;
    }
  }
  return geometry_;
}

Status WireStorage::read(uint32_t addr, uint8_t* out, size_t len) {
  while (len > 0) {
    const size_t n = len < kMaxChunk ? len : kMaxChunk;
    uint8_t buf[8];
    Writer w(buf, sizeof(buf));
    w.u8(device_);
    w.u32(addr);
    w.u16(static_cast<uint16_t>(n));
    uint8_t rep[kMaxPayload];
    size_t rlen = 0;
    const Status s = ask(link_, Type::store_read, buf, w.size(), Type::store_data, rep,
                                             sizeof(rep), rlen);
    if (s != Status::ok) return s;
    if (rlen != n + 1) return Status::io_error;
    for (size_t i = 0; i < n; ++i) out[i] = rep[1 + i];
    out += n;
    addr += static_cast<uint32_t>(n);
    len -= n;
  }
  return Status::ok;
}

Status WireStorage::program(uint32_t addr, const uint8_t* data, size_t len) {
  if (len > kMaxChunk) return Status::invalid_argument;
  uint8_t buf[kMaxPayload];
  Writer w(buf, sizeof(buf));
  w.u8(device_);
  w.u32(addr);
  w.bytes(data, len);
  uint8_t rep[4];
  size_t n = 0;
  return ask(link_, Type::store_program, buf, w.size(), Type::store_done, rep, sizeof(rep), n);
}

Status WireStorage::erase(uint32_t addr) {
  uint8_t buf[5];
  Writer w(buf, sizeof(buf));
  w.u8(device_);
  w.u32(addr);
  uint8_t rep[4];
  size_t n = 0;
  return ask(link_, Type::store_erase, buf, w.size(), Type::store_done, rep, sizeof(rep), n);
}

Status WireWatchdog::start(uint32_t timeout_ms) {
  uint8_t buf[4];
  Writer w(buf, sizeof(buf));
  w.u32(timeout_ms);
  link_.post(Type::wdt_start, buf, w.size());
  return link_.broken() ? Status::io_error : Status::ok;
}

void WireWatchdog::kick() { link_.post(Type::wdt_kick, nullptr, 0); }

void WireResetInfo::reset_now() {
  link_.post(Type::reset_request, nullptr, 0);
  link_.flush();
}

}  // namespace hal::wire
