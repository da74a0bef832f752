#include "hal/wire/link.hpp"

namespace hal::wire {

bool Link::flush() {
  if (broken_) return false;
  if (tx_len_ == 0) return true;
  if (!stream_.write_all(tx_, tx_len_)) broken_ = true;
  tx_len_ = 0;
  return !broken_;
}

void Link::post(Type type, const uint8_t* payload, size_t len) {
  if (broken_) return;
  if (kHeaderSize + len + kTrailerSize > sizeof(tx_) - tx_len_ && !flush()) return;
  const size_t n = encode_frame(type, payload, len, tx_ + tx_len_, sizeof(tx_) - tx_len_);
  if (n == 0) {
    ++stats_.errors;
    return;
  }
  tx_len_ += n;
}

bool Link::read_frame(FrameView& out) {
  while (!broken_) {
    if (decoder_.next(out)) return true;
    const size_t n = stream_.read_some(decoder_.write_ptr(), decoder_.write_space());
    if (n == 0) {
      broken_ = true;
      return false;
    }
    decoder_.commit(n);
  }
  return false;
}

bool Link::hello(NodeKind kind, const char* name, HelloAck& ack) {
  uint8_t buf[64];
  Writer w(buf, sizeof(buf));
  w.u16(kVersion);
  w.u8(static_cast<uint8_t>(kind));
  size_t n = 0;
  while (name && name[n] && n < 32) ++n;
  w.bytes(reinterpret_cast<const uint8_t*>(name), n);
  uint8_t rep[8 + 16 + sizeof(ack.config)];
  size_t rlen = 0;
  if (request(Type::hello, buf, w.size(), Type::hello_ack, rep, sizeof(rep), &rlen) != Status::ok)
    return false;
  Reader r(rep, rlen);
  ack.version = r.u16();
  ack.node_index = r.u16();
  ack.reset_cause = static_cast<ResetCause>(r.u8());
  ack.seed = r.u32();
  if (r.failed() || ack.version != kVersion) {
    broken_ = true;
    return false;
  }
  const size_t clen = r.remaining() < sizeof(ack.config) - 1 ? r.remaining() : sizeof(ack.config) - 1;
  const uint8_t* c = r.bytes(clen);
  for (size_t i = 0; i < clen; ++i) ack.config[i] = static_cast<char>(c[i]);
  ack.config[clen] = 0;
  if (r.failed() || ack.version != kVersion) {
    broken_ = true;
    return false;
  }
  return true;
}

Status Link::request(Type type, const uint8_t* payload, size_t len, Type expect, uint8_t* out,
                     size_t cap, size_t* out_len) {
  if (out_len) *out_len = 0;
  post(type, payload, len);
  if (!flush()) return Status::io_error;
  ++stats_.requests;
  FrameView f{};
  if (!read_frame(f)) return Status::io_error;
  Reader r(f.payload, f.len);
  const uint64_t now = r.u64();
  const uint64_t horizon = r.u64();
  if (f.type != expect || r.failed() || now < now_us_) {
    ++stats_.errors;
    broken_ = true;  // the two ends disagree about the conversation; stop
    return Status::io_error;
  }
  now_us_ = now;
  horizon_us_ = horizon;
  const size_t n = r.remaining() < cap ? r.remaining() : cap;
  for (size_t i = 0; i < n; ++i) out[i] = r.rest()[i];
  if (out_len) *out_len = n;
  return Status::ok;
}

void Link::handle_wake(Reader& r) {
  pending_ |= r.u32();
  while (r.remaining() > 0 && !r.failed()) {
    const auto rec = static_cast<WakeRecord>(r.u8());
    if (rec != WakeRecord::uart_rx) {
      ++stats_.errors;
      return;
    }
    const uint8_t port = r.u8();
    const uint16_t n = r.u16();
    const uint8_t* data = r.bytes(n);
    if (!data) {
      ++stats_.errors;
      return;
    }
    for (auto& u : uarts_) {
      if (u.sink && u.port == port) u.sink->deliver(data, n);
    }
  }
}

EventMask Link::wait(uint64_t until_us, EventMask mask) {
  if (broken_) return kEventShutdown;  // no simulator: nothing will ever wake us
  mask |= kEventShutdown;
  if (pending_ & mask) {  // already woken: no round trip
    const EventMask fired = pending_ & mask;
    pending_ &= ~fired;
    return fired;
  }
  if (until_us <= now_us_) return 0;
  uint8_t buf[12];
  Writer w(buf, sizeof(buf));
  if (until_us <= horizon_us_) {
    now_us_ = until_us;
    ++stats_.local_waits;
    w.u64(now_us_);
    post(Type::advance, buf, w.size());
    return 0;
  }
  w.u64(until_us);
  w.u32(mask);
  post(Type::wait, buf, w.size());
  ++stats_.waits;
  FrameView f{};
  if (!flush() || !read_frame(f)) return kEventShutdown;
  Reader r(f.payload, f.len);
  const uint64_t now = r.u64();
  const uint64_t horizon = r.u64();
  if (f.type != Type::wake || r.failed() || now < now_us_) {
    ++stats_.errors;
    broken_ = true;
    return kEventShutdown;
  }
  now_us_ = now;
  horizon_us_ = horizon;
  handle_wake(r);
  const EventMask fired = pending_ & mask;
  pending_ &= ~fired;
  return fired;
}

bool Link::attach_uart(uint8_t port, UartRxSink& sink) {
  for (auto& u : uarts_) {
    if (!u.sink) {
      u.port = port;
      u.sink = &sink;
      return true;
    }
  }
  return false;
}

bool Link::attach_pin(const GpioPin& pin, uint16_t id) {
  for (auto& p : pins_) {
    if (!p.pin || p.pin == &pin) {
      p.pin = &pin;
      p.id = id;
      return true;
    }
  }
  return false;
}

bool Link::pin_id(const GpioPin& pin, uint16_t& id) const {
  for (const auto& p : pins_) {
    if (p.pin == &pin) {
      id = p.id;
      return true;
    }
  }
  return false;
}

}  // namespace hal::wire
