#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <sstream>
#include <stdexcept>

#include "hal/wire/board_map.hpp"
#include "hal/wire/protocol.hpp"
#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

namespace {

// "key=value" fields of a console line.
std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> out;
  std::istringstream in(line);
  std::string tok;
  while (in >> tok) {
    const auto eq = tok.find('=');
    if (eq != std::string::npos) out[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  return out;
}

uint64_t to_u64(const std::string& s) {
  try {
    return std::stoull(s);
  } catch (...) {
    return 0;
  }
}

}  // namespace

// --- the conversation ---------------------------------------------------------

void Simulator::send(Node& n, Type type, const std::vector<uint8_t>& body) {
  std::vector<uint8_t> payload;
  payload.reserve(8 + body.size());
  // The horizon is re-granted on every reply: the node's own devices may
  // have brought it closer (a transmission it just started ends at a known time).
  n.horizon_us = horizon(n);
  put_u64(payload, n.local_us);
  put_u64(payload, n.horizon_us);
  payload.insert(payload.end(), body.begin(), body.end());
  uint8_t frame[hal::wire::kMaxFrame];
  const size_t len = hal::wire::encode_frame(type, payload.data(), payload.size(), frame,
                                             sizeof(frame));
  size_t off = 0;
  while (len && off < len && n.wfd >= 0) {
    const ssize_t w = ::write(n.wfd, frame + off, len - off);
    if (w <= 0) {
      if (w < 0 && errno == EINTR) continue;
      if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        pollfd p{n.wfd, POLLOUT, 0};
        if (::poll(&p, 1, opt_.unresponsive_s * 1000) > 0) continue;
      }
      break;
    }
    off += static_cast<size_t>(w);
  }
}

void Simulator::send_wake(Node& n, uint32_t fired) {
  std::vector<uint8_t> body;
  const uint32_t deliver = (n.pending | fired);
  put_u32(body, deliver);
  n.pending = 0;
  n.local_us = std::max(n.local_us, now_us_);
  n.horizon_us = horizon(n);
  for (auto& [port, bytes] : n.uart_rx) {
    size_t off = 0;
    while (off < bytes.size() && body.size() + 4 + 64 < hal::wire::kMaxPayload - 8) {
      const size_t chunk = std::min<size_t>(bytes.size() - off, hal::wire::kMaxPayload - 8 - body.size() - 4);
      body.push_back(static_cast<uint8_t>(hal::wire::WakeRecord::uart_rx));
      body.push_back(port);
      put_u16(body, static_cast<uint16_t>(chunk));
      body.insert(body.end(), bytes.begin() + off, bytes.begin() + off + chunk);
      off += chunk;
    }
    bytes.erase(bytes.begin(), bytes.begin() + off);
  }
  n.state = Node::State::running;
  ++n.sum.waits;
  send(n, Type::wake, body);
}

bool Simulator::read_frame(Node& n, FrameView& f) {
  while (true) {
    if (n.decoder.next(f)) return true;
    if (n.rfd < 0) return false;
    // Read first (the reply is often there already), poll only when not.
    // No spinning on EAGAIN: with three nodes and the simulator on two cores
    // a spin takes the CPU the node needs to answer (measured: pure poll was
    // 20-35 % faster than 200 spins on this machine kind, loaded or not).
    const ssize_t got = ::read(n.rfd, n.decoder.write_ptr(), n.decoder.write_space());
    if (got > 0) {
      n.decoder.commit(static_cast<size_t>(got));
      continue;
    }
    if (got == 0) return false;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return false;
    pollfd p{n.rfd, POLLIN, 0};
    const int r = ::poll(&p, 1, opt_.unresponsive_s * 1000);
    if (r == 0) {
      log(n, "fault", "unresponsive_s=" + std::to_string(opt_.unresponsive_s));
      return false;
    }
    if (r < 0 && errno != EINTR) return false;
  }
}

bool Simulator::handshake(Node& n) {
  FrameView f{};
  if (!read_frame(n, f) || f.type != Type::hello) return false;
  Reader r(f.payload, f.len);
  const uint16_t version = r.u16();
  const auto cause = static_cast<uint8_t>(n.reset_cause);
  if (r.failed() || version != hal::wire::kVersion) {
    std::vector<uint8_t> body{static_cast<uint8_t>(hal::wire::ErrorCode::version_mismatch)};
    send(n, Type::error, body);
    log(n, "fault", "wire_version=" + std::to_string(version));
    return false;
  }
  std::string cfg = "name=" + n.spec.name;
  for (const auto& [k, v] : n.spec.config) cfg += " " + k + "=" + v;
  std::vector<uint8_t> body;
  put_u16(body, hal::wire::kVersion);
  put_u16(body, static_cast<uint16_t>(n.index));
  body.push_back(cause);
  put_u32(body, n.seed);
  body.insert(body.end(), cfg.begin(), cfg.end());
  send(n, Type::hello_ack, body);
  return true;
}

void Simulator::serve(Node& n) {
  while (n.state == Node::State::running) {
    if (n.resume) {
      const auto resume = std::move(n.resume);
      n.resume = nullptr;
      n.devices.advance_to(n.local_us);  // as handle() does for a request
      resume();
      continue;
    }
    FrameView f{};
    if (!read_frame(n, f)) {
      n.sum.wire_errors += n.decoder.stats().bad_crc + n.decoder.stats().oversized;
      finish(n, n.bye_code >= 0 ? "bye" : "link_closed");
      return;
    }
    handle(n, f);
    if (n.state == Node::State::running && ++n.requests_since_wait > opt_.runaway_limit) {
      ++n.sum.runaways;
      std::vector<uint8_t> body{static_cast<uint8_t>(hal::wire::ErrorCode::runaway)};
      send(n, Type::error, body);
      log(n, "fault", "runaway requests=" + std::to_string(n.requests_since_wait));
      restart(n, hal::ResetCause::watchdog, "runaway");
      return;
    }
  }
}

// A pin handshake (gpio_wait_level, spi_xfer_when): `reply` is called once
// the pin is at `level` (ok) or `timeout_us` of the node's time has passed
// (timeout), with the node's clock moved to that moment. A pin a model drives
// on its own (the SX1280's BUSY and DIO1) changes only at the node's device
// events: step through them up to the horizon; past it the node waits for the
// clock. Any other pin cannot change before the timeout: answer at once when
// the horizon covers it.
void Simulator::wait_level(Node& n, uint16_t pin, bool level, uint32_t timeout_us,
                           std::function<void(Status)> reply) {
  const uint64_t deadline = n.local_us + timeout_us;
  auto check = [&n, pin, level, deadline, reply = std::move(reply)](uint64_t now) {
    const bool at = n.gpio.read(pin) == level;
    if (at || now >= deadline) {
      n.local_us = std::max(n.local_us, std::min(now, deadline));
      reply(at ? Status::ok : Status::timeout);
      return true;
    }
    return false;
  };
  if (n.gpio.model_driven(pin)) {
    auto cursor = std::make_shared<uint64_t>(n.local_us);
    auto step = [&n, check, deadline, cursor](uint64_t limit) {
      if (check(*cursor)) return true;
      for (int guard = 0; guard < 100000 && *cursor < std::min(deadline, limit); ++guard) {
        *cursor = std::max(*cursor + 1, std::min({n.devices.next_event_us(), deadline, limit}));
        n.devices.advance_to(*cursor);
        if (check(*cursor)) return true;
      }
      return false;
    };
    if (!step(n.horizon_us)) {
      auto next = [&n, deadline, cursor] {
        return std::min(deadline, std::max(*cursor + 1, n.devices.next_event_us()));
      };
      n.blocked = Blocked{next(), [step, next, &n](uint64_t now) {
                            const bool done = step(now);
                            if (!done) n.blocked.next_check = next();
                            return done;
                          }};
      n.state = Node::State::blocked;
    }
    return;
  }
  if (!check(n.local_us) && !(deadline <= n.horizon_us && check(deadline))) {
    n.blocked = Blocked{deadline, check};
    n.state = Node::State::blocked;
  }
}

// spi_batch_when: each transaction exactly as a spi_xfer_when of its own
// would be handled, one after the other: its BUSY wait through wait_level
// from the node's time after the previous transfer, under the horizon that
// the previous reply would have granted. A wait that blocks resumes the
// sequence where the node's next request would have been served (Node::resume).
void Simulator::run_batch(Node& n, const std::shared_ptr<SpiBatch>& b) {
  while (b->done < b->tx.size()) {
    if (b->done > 0) n.devices.advance_to(n.local_us);  // as handle() does for a request
    b->waiting = true;
    bool now = false;
    Status result = Status::ok;
    wait_level(n, b->pin, b->level, b->timeout_us, [this, &n, b, &now, &result](Status s) {
      if (b->waiting) {  // answered at once: the loop goes on
        now = true;
        result = s;
        return;
      }
      // Answered from the blocked wait: this transaction now, the rest from serve().
      if (finish_batch_step(n, *b, s)) n.resume = [this, &n, b] { run_batch(n, b); };
    });
    b->waiting = false;
    if (!now || !finish_batch_step(n, *b, result)) return;
  }
  send(n, Type::spi_batch_data, b->reply);  // an empty sequence
}

// One transaction after its wait: the transfer at the node's time, or the
// reply with the failure. False once the sequence replied.
bool Simulator::finish_batch_step(Node& n, SpiBatch& b, Status s) {
  if (s == Status::ok) {
    const std::vector<uint8_t>& tx = b.tx[b.done];
    const size_t at = b.reply.size();
    b.reply.resize(at + tx.size());
    n.devices.advance_to(n.local_us);
    b.m->transfer(n.local_us, tx.data(), b.reply.data() + at, tx.size());
    ++b.done;
  }
  if (s == Status::ok && b.done < b.tx.size()) {
    n.horizon_us = horizon(n);  // as the reply to this one would have granted
    return true;
  }
  b.reply[0] = static_cast<uint8_t>(s);
  b.reply[1] = static_cast<uint8_t>(b.done);
  b.reply[2] = static_cast<uint8_t>(b.done >> 8);
  send(n, Type::spi_batch_data, b.reply);
  return false;
}

void Simulator::handle(Node& n, const FrameView& f) {
  Reader r(f.payload, f.len);
  ++n.sum.requests;
  n.devices.advance_to(n.local_us);  // a model's state as of the node's time
  auto reply_status = [&](Type t, Status s) {
    send(n, t, std::vector<uint8_t>{static_cast<uint8_t>(s)});
  };
  switch (f.type) {
    case Type::uart_config: {
      const uint8_t port = r.u8();
      (void)r.u32();  // baud: the models pace their own bytes
      n.uart_event[port] = r.u32();
      break;
    }
    case Type::uart_write: {
      const uint8_t port = r.u8();
      if (port == 0) n.console.receive(r.rest(), r.remaining());
      else if (port == hal::wire::board::kGpsUart && n.gps) n.gps->receive(n.local_us, r.rest(), r.remaining());
      break;
    }
    case Type::gpio_config: {
      const uint16_t pin = r.u16();
      const uint8_t mode = r.u8(), edge = r.u8();
      n.gpio.configure(pin, mode, edge, r.u32());
      break;
    }
    case Type::gpio_write: {
      const uint16_t pin = r.u16();
      n.gpio.node_write(pin, r.u8() != 0);
      break;
    }
    case Type::gpio_read: {
      const uint16_t pin = r.u16();
      send(n, Type::gpio_level, std::vector<uint8_t>{uint8_t(n.gpio.read(pin) ? 1 : 0)});
      break;
    }
    case Type::gpio_wait_level: {
      const uint16_t pin = r.u16();
      const bool level = r.u8() != 0;
      wait_level(n, pin, level, r.u32(), [this, &n](Status s) {
        send(n, Type::gpio_waited, std::vector<uint8_t>{static_cast<uint8_t>(s)});
      });
      break;
    }
    case Type::spi_xfer: {
      const uint8_t bus = r.u8(), cs = r.u8();
      std::vector<uint8_t> body(1 + r.remaining(), 0);
      SpiModel* m = n.devices.spi(bus, cs);
      if (m) m->transfer(n.local_us, r.rest(), body.data() + 1, r.remaining());
      body[0] = static_cast<uint8_t>(m ? Status::ok : Status::no_device);
      send(n, Type::spi_data, body);
      break;
    }
    case Type::spi_xfer_when: {
      const uint8_t bus = r.u8(), cs = r.u8();
      const uint16_t pin = r.u16();
      const bool level = r.u8() != 0;
      const uint32_t timeout = r.u32();
      SpiModel* m = n.devices.spi(bus, cs);
      if (!m) {
        reply_status(Type::spi_data, Status::no_device);
        break;
      }
      // The pin handshake as gpio_wait_level, then the transfer at the time
      // it ended, as a spi_xfer that followed it would be; nothing on timeout.
      std::vector<uint8_t> tx(r.rest(), r.rest() + r.remaining());
      wait_level(n, pin, level, timeout, [this, &n, m, tx = std::move(tx)](Status s) {
        std::vector<uint8_t> body(s == Status::ok ? 1 + tx.size() : 1, 0);
        body[0] = static_cast<uint8_t>(s);
        if (s == Status::ok) {
          n.devices.advance_to(n.local_us);
          m->transfer(n.local_us, tx.data(), body.data() + 1, tx.size());
        }
        send(n, Type::spi_data, body);
      });
      break;
    }
    case Type::spi_batch_when: {
      const uint8_t bus = r.u8(), cs = r.u8();
      const uint16_t pin = r.u16();
      const bool level = r.u8() != 0;
      const uint32_t timeout = r.u32();
      const uint16_t count = r.u16();
      auto b = std::make_shared<SpiBatch>();
      b->m = n.devices.spi(bus, cs);
      b->pin = pin;
      b->level = level;
      b->timeout_us = timeout;
      for (uint16_t i = 0; i < count && !r.failed(); ++i) {
        const uint16_t len = r.u16();
        const uint8_t* p = r.bytes(len);
        if (p) b->tx.emplace_back(p, p + len);
      }
      if (r.failed() || b->tx.size() != count || !b->m) {  // a short frame is also counted below
        const Status s = b->m ? Status::invalid_argument : Status::no_device;
        send(n, Type::spi_batch_data, std::vector<uint8_t>{static_cast<uint8_t>(s), 0, 0});
        break;
      }
      b->reply.assign(3, 0);
      run_batch(n, b);
      break;
    }
    case Type::spi_poll: {
      const uint8_t bus = r.u8(), cs = r.u8();
      const uint16_t index = r.u16();
      const uint8_t mask = r.u8(), value = r.u8();
      const uint32_t interval = r.u32();
      const uint64_t deadline = n.local_us + r.u32();
      std::vector<uint8_t> tx(r.rest(), r.rest() + r.remaining());
      SpiModel* m = n.devices.spi(bus, cs);
      if (!m || interval == 0 || index >= tx.size()) {
        std::vector<uint8_t> body(1 + tx.size(), 0);
        body[0] = static_cast<uint8_t>(m ? Status::invalid_argument : Status::no_device);
        send(n, Type::spi_data, body);
        break;
      }
      // The poll loop runs here, one transaction per interval of the node's
      // time, up to the horizon; past it the node waits for the clock.
      auto next_poll = std::make_shared<uint64_t>(n.local_us);
      auto poll = [this, &n, m, tx, index, mask, value, interval, deadline,
                   next_poll](uint64_t limit) {
        std::vector<uint8_t> body(1 + tx.size(), 0);
        while (*next_poll <= limit) {
          m->transfer(*next_poll, tx.data(), body.data() + 1, tx.size());
          const bool hit = (body[1 + index] & mask) == value;
          if (hit || *next_poll >= deadline) {
            n.local_us = std::max(n.local_us, *next_poll);
            body[0] = static_cast<uint8_t>(hit ? Status::ok : Status::timeout);
            send(n, Type::spi_data, body);
            return true;
          }
          *next_poll = std::min(*next_poll + interval, deadline);
        }
        return false;
      };
      if (!poll(n.horizon_us)) {
        n.blocked = Blocked{*next_poll, [poll, next_poll, &n](uint64_t now) {
                              const bool done = poll(now);
                              if (!done) n.blocked.next_check = *next_poll;
                              return done;
                            }};
        n.state = Node::State::blocked;
      }
      break;
    }
    case Type::i2c_xfer: {
      const uint8_t bus = r.u8(), addr = r.u8();
      const uint16_t rlen = r.u16();
      std::vector<uint8_t> body(1 + rlen, 0);
      // Through the node's bus: a stuck SDA fails any address, after the
      // backend's recovery attempt (I2cBusModel).
      const Status s = n.devices.i2c_transfer(bus, addr, n.local_us, r.rest(), r.remaining(),
                                              body.data() + 1, rlen);
      if (s != Status::ok) body.resize(1);
      body[0] = static_cast<uint8_t>(s);
      send(n, Type::i2c_data, body);
      break;
    }
    case Type::adc_read: {
      const uint8_t ch = r.u8();
      std::vector<uint8_t> body;
      namespace hb = hal::wire::board;
      if (n.power && (ch == hb::kBatteryAdc || ch == hb::kSolarAdc)) {  // from the power model
        advance_power(n, n.local_us);
        body.push_back(static_cast<uint8_t>(Status::ok));
        put_u32(body, ch == hb::kBatteryAdc ? n.power->battery_adc_mv() : n.power->solar_adc_mv());
        send(n, Type::adc_value, body);
        break;
      }
      auto it = n.adc_mv.find(ch);
      body.push_back(static_cast<uint8_t>(it == n.adc_mv.end() ? Status::no_device : Status::ok));
      put_u32(body, it == n.adc_mv.end() ? 0 : it->second);
      send(n, Type::adc_value, body);
      break;
    }
    case Type::store_info: {
      const uint8_t dev = r.u8();
      std::vector<uint8_t> body;
      if (dev != 0) {
        body.push_back(static_cast<uint8_t>(Status::no_device));
      } else {
        const NorGeometry& g = n.nvm->array().geometry();
        body.push_back(static_cast<uint8_t>(Status::ok));
        put_u32(body, g.size);
        put_u32(body, g.page_size);
        put_u32(body, g.erase_size);
      }
      send(n, Type::store_geometry, body);
      break;
    }
    case Type::store_read: {
      const uint8_t dev = r.u8();
      const uint32_t addr = r.u32();
      const uint16_t len = r.u16();
      std::vector<uint8_t> body(1 + len, 0);
      Status s = dev != 0 ? Status::no_device
                 : len > hal::wire::kMaxPayload - 16 ? Status::invalid_argument
                                                       : n.nvm->read(addr, body.data() + 1, len);
      if (s != Status::ok) body.resize(1);
      body[0] = static_cast<uint8_t>(s);
      send(n, Type::store_data, body);
      break;
    }
    case Type::store_program:
    case Type::store_erase: {
      const uint8_t dev = r.u8();
      const uint32_t addr = r.u32();
      Status s = Status::no_device;
      uint32_t takes = 0;
      if (dev == 0 && !r.failed()) {
        if (f.type == Type::store_program) {
          s = n.nvm->program(addr, r.rest(), r.remaining());
          takes = n.nvm->timing().program_us;
        } else {
          s = n.nvm->erase(addr);
          takes = n.nvm->timing().erase_us;
        }
      }
      if (s != Status::ok) {
        reply_status(Type::store_done, s);
        break;
      }
      // The part is busy for its program/erase time: the node waits that long.
      const uint64_t done = n.local_us + takes;
      auto complete = [this, &n, done](uint64_t now) {
        if (now < done) return false;
        n.local_us = std::max(n.local_us, done);
        send(n, Type::store_done, std::vector<uint8_t>{static_cast<uint8_t>(Status::ok)});
        return true;
      };
      // The NVM is the node's own: within its horizon it just takes the time.
      if (done <= n.horizon_us) {
        complete(done);
      } else {
        n.blocked = Blocked{done, complete};
        n.state = Node::State::blocked;
      }
      break;
    }
    case Type::wdt_start:
      n.wdt_started = true;
      n.wdt_timeout_us = uint64_t{r.u32()} * 1000;
      n.wdt_last_kick = n.local_us;
      break;
    case Type::wdt_kick:
      n.wdt_last_kick = n.local_us;
      break;
    case Type::advance: {
      const uint64_t t = r.u64();
      n.requests_since_wait = 0;
      ++n.sum.waits;
      if (t < n.local_us || t > n.horizon_us) {
        ++n.sum.wire_errors;
        log(n, "fault", "advance_outside_horizon t=" + std::to_string(t));
        finish(n, "protocol_error");
        break;
      }
      n.local_us = t;
      if (n.wdt_started && n.local_us > n.wdt_last_kick + n.wdt_timeout_us) {
        ++n.sum.watchdog_resets;
        restart(n, hal::ResetCause::watchdog, "watchdog");
      }
      break;
    }
    case Type::time_get:
      send(n, Type::time, {});
      break;
    case Type::wait: {
      n.requests_since_wait = 0;
      n.wait_until = r.u64();
      n.wait_mask = r.u32();
      if (n.shutting_down) {
        send_wake(n, hal::kEventShutdown);
      } else if ((n.pending & n.wait_mask) || n.wait_until <= n.local_us) {
        send_wake(n, 0);
      } else {
        n.state = Node::State::waiting;
      }
      break;
    }
    case Type::reset_request:
      restart(n, hal::ResetCause::software, "software_request");
      break;
    case Type::bye:
      n.bye_code = static_cast<int>(r.u32());
      break;
    default: {
      ++n.sum.wire_errors;
      std::vector<uint8_t> body{static_cast<uint8_t>(hal::wire::ErrorCode::unexpected_type)};
      send(n, Type::error, body);
      log(n, "fault", "unexpected_frame type=" + std::to_string(static_cast<int>(f.type)));
      finish(n, "protocol_error");
      break;
    }
  }
  if (r.failed()) {
    ++n.sum.wire_errors;
    log(n, "fault", "short_frame type=" + std::to_string(static_cast<int>(f.type)));
  }
}

void Simulator::on_console_line(Node& n, const std::string& line) {
  ++n.sum.console_lines;
  log(n, "console", line);
  const auto sp = line.find(' ');
  const std::string word = line.substr(0, sp);
  if (word == "HB") {
    ++n.sum.heartbeats;
  } else if (word == "MODE") {
    ++n.sum.mode_changes;
    if (n.power) advance_power(n, n.local_us);  // the minutes before carry the mode it leaves
    n.sum.last_mode = fields(line)["to"];
    static const char* const kModes[] = {"deploy", "nominal", "low_power", "downlink", "safe"};
    for (int i = 0; i < 5; ++i)
      if (n.sum.last_mode == kModes[i]) n.mode_index = i;
    if (n.sum.last_mode == "low_power") ++n.sum.low_power_entries;
  } else if (word == "STATS") {
    auto f = fields(line);
    TaskSummary& t = n.sum.tasks[f["task"]];
    t.runs += to_u64(f["runs"]);
    t.overruns += to_u64(f["overruns"]);
    t.worst_us = std::max(t.worst_us, to_u64(f["worst_us"]));
  } else if (word == "SHUTDOWN") {
    n.sum.clean_shutdown = fields(line)["clean"] == "1";
  } else if (word == "RANGE") {
    try {
      range_report(n, fields(line));
    } catch (const std::exception&) {
      log(n, "range", "unreadable RANGE line");
    }
  } else if (word == "CHASER") {  // the nav task's chaser phase began (GPS off)
    if (n.chaser_start_t_s < 0) n.chaser_start_t_s = static_cast<double>(to_u64(fields(line)["t_ms"])) / 1000.0;
  } else if (word == "BULKTX" || word == "BULK" || word == "TEAM" || word == "SHARE") {
    try {
      swarm_report(n, word, fields(line));
    } catch (const std::exception&) {
      log(n, "swarm", "unreadable " + word + " line");
    }
  } else if (word == "NAV") {
    try {
      nav_report(n, fields(line));
    } catch (const std::exception&) {
      log(n, "nav", "unreadable NAV line");  // a node's malformed line is its problem, not the run's
    }
  }
}

// A NAV line (firmware/tasks/nav_task): the on-board estimate in ECEF at a
// GPS time, against the truth at that instant (GPS seconds = UTC + 18 s),
// and against the raw fix of that second (the receiver model's error).
void Simulator::nav_report(Node& n, std::map<std::string, std::string> f) {
  if (!rf_ || !rf_->has_orbit(n.index)) return;
  const auto gps_ms = static_cast<int64_t>(to_u64(f["gps_ms"]));
  const double t_s = (jd_of_gps_seconds(static_cast<double>(gps_ms) / 1000.0) - rf_->epoch_jd()) * 86400.0;
  if (t_s < 0) return;
  const auto t_us = static_cast<uint64_t>(t_s * 1e6 + 0.5);
  const orbit::StateVector truth = rf_->ecef_state_of(n.index, t_us);
  auto num = [&](const char* k, double scale) {
    return static_cast<double>(std::stoll(f[k].empty() ? "0" : f[k])) * scale;
  };
  auto dist = [](double dx, double dy, double dz) { return std::sqrt(dx * dx + dy * dy + dz * dz); };
  const double e = dist(num("x_cm", 0.01) - truth.r.x, num("y_cm", 0.01) - truth.r.y, num("z_cm", 0.01) - truth.r.z);
  const double ev =
      dist(num("vx_mm", 1e-3) - truth.v.x, num("vy_mm", 1e-3) - truth.v.y, num("vz_mm", 1e-3) - truth.v.z);
  NodeSummary& s = n.sum;
  if (s.nav_reports++ == 0) {
    // Warm-up: half an orbit from the first estimate (the bound).
    const double a = 6378137.0 + n.spec.orbit.altitude_km * 1000.0;
    s.nav_warmup_s = M_PI * std::sqrt(a * a * a / 3.986004418e14);
    n.nav_first_t_s = t_s;
  }
  s.nav_pos_err_m.add(e);
  s.nav_vel_err_mps.add(ev);
  if (t_s >= n.nav_first_t_s + s.nav_warmup_s) {
    s.nav_conv_pos_err_m.add(e);
    s.nav_conv_vel_err_mps.add(ev);
    const auto fix = n.gps_fix_err_m.find(gps_ms);
    if (fix != n.gps_fix_err_m.end()) {
      ++s.nav_compared;
      if (e < fix->second) ++s.nav_beats_fix;
    }
  }
  n.nav_samples.push_back({t_s, e, ev, num("sigma_cm", 0.01)});
  rtn_report(n, t_us, {num("x_cm", 0.01), num("y_cm", 0.01), num("z_cm", 0.01)}, truth.r);
  log(n, "nav", "error_m=" + std::to_string(e) + " vel_error_mps=" + std::to_string(ev));
}

}  // namespace swarmsat::sim
