#include "port_host/sim/simulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "hal/wire/protocol.hpp"
#include "port_host/sim/devices/device_model.hpp"

namespace swarmsat::sim {

using hal::Status;
using hal::wire::FrameView;
using hal::wire::Reader;
using hal::wire::Type;

namespace {

constexpr uint64_t kNever = ~uint64_t{0};

double wall_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void put_u16(std::vector<uint8_t>& v, uint16_t x) {
  v.push_back(uint8_t(x));
  v.push_back(uint8_t(x >> 8));
}
void put_u32(std::vector<uint8_t>& v, uint32_t x) {
  for (int i = 0; i < 4; ++i) v.push_back(uint8_t(x >> (8 * i)));
}
void put_u64(std::vector<uint8_t>& v, uint64_t x) {
  for (int i = 0; i < 8; ++i) v.push_back(uint8_t(x >> (8 * i)));
}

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

// An operation the simulator answers later in simulated time: a storage
// program that takes milliseconds, a pin handshake, a register poll.
struct Simulator::Blocked {
  uint64_t next_check = kNever;
  // Called at next_check (and after device events); true once it replied.
  std::function<bool(uint64_t now)> check;
};

struct Simulator::Node {
  size_t index = 0;
  NodeSpec spec;
  uint32_t seed = 0;
  // link
  int rfd = -1, wfd = -1;
  pid_t pid = -1;
  std::thread thread;
  int thread_rc = -1;
  std::string fifo_prefix;
  hal::wire::FrameDecoder decoder;
  // lockstep state
  enum class State { running, waiting, blocked, off, finished } state = State::finished;
  uint64_t power_on_at = kNever;  // while off: when power comes back
  uint64_t wait_until = 0;
  uint32_t wait_mask = 0;
  uint32_t pending = 0;
  Blocked blocked;
  uint64_t requests_since_wait = 0;
  bool shutting_down = false;
  int bye_code = -1;
  // The node's own clock: at or ahead of the simulator's lockstep time, never
  // beyond the horizon it was granted in its last WAKE.
  uint64_t local_us = 0;
  uint64_t horizon_us = 0;
  hal::ResetCause reset_cause = hal::ResetCause::power_on;
  // devices
  ConsoleUart console;
  GpioBank gpio;
  std::unique_ptr<StorageDevice> nvm;
  DeviceRegistry devices;  // SPI and I2C models, by bus and chip select / address
  std::map<uint8_t, uint32_t> adc_mv;
  std::map<uint8_t, std::vector<uint8_t>> uart_rx;  // bytes waiting for the next WAKE
  // the node's watchdog
  bool wdt_started = false;
  uint64_t wdt_timeout_us = 0, wdt_last_kick = 0;
  NodeSummary sum;

  explicit Node(std::function<void(const std::string&)> on_line) : console(std::move(on_line)) {}
};

bool SimSummary::ok() const {
  for (const NodeSummary& n : nodes)
    if (n.exit_code != 0 || n.watchdog_resets || n.runaways || !n.clean_shutdown) return false;
  return !nodes.empty();
}

uint64_t SimSummary::total_overruns() const {
  uint64_t t = 0;
  for (const NodeSummary& n : nodes)
    for (const auto& [name, ts] : n.tasks) t += ts.overruns;
  return t;
}

Simulator::Simulator(Scenario scenario, SimOptions options)
    : scenario_(std::move(scenario)), opt_(std::move(options)) {
  if (opt_.launch.empty()) opt_.launch = scenario_.launch;
  end_us_ = static_cast<uint64_t>(scenario_.duration_s * 1e6 + 0.5);
  for (size_t i = 0; i < scenario_.nodes.size(); ++i) {
    auto n = std::make_unique<Node>(nullptr);
    Node* raw = n.get();
    n->console = ConsoleUart([this, raw](const std::string& l) { on_console_line(*raw, l); });
    n->index = i;
    n->spec = scenario_.nodes[i];
    n->seed = static_cast<uint32_t>((scenario_.seed * 1000003u + i * 7919u) & 0xFFFFFFFFu);
    n->nvm = std::make_unique<StorageDevice>(NorGeometry{}, StorageTiming{}, n->seed);
    // Battery through the PyCubed divider (316k over 110k) at ADC channel 0.
    n->adc_mv[0] = static_cast<uint32_t>(n->spec.battery_v * 1000.0 * 110.0 / 426.0 + 0.5);
    n->sum.name = n->spec.name;
    n->sum.kind = n->spec.kind;
    nodes_.push_back(std::move(n));
  }
}

Simulator::~Simulator() {
  for (auto& n : nodes_) stop(*n);
}

uint64_t Simulator::horizon(const Node& n) const {
  // Nothing outside a node can reach it yet (no shared devices such as a
  // radio channel exist), so a node may run ahead up to a quantum, bounded
  // only to keep the log buffer small and progress visible. Device models
  // with their own future events for the node must bound this too.
  if (n.shutting_down) return n.local_us;
  uint64_t h = std::min(end_us_, n.local_us + opt_.quantum_us);
  for (size_t i = next_fault_; i < scenario_.faults.size(); ++i)
    if (scenario_.faults[i].node == n.spec.name) {
      h = std::min(h, std::max(n.local_us, fault_us(scenario_.faults[i])));
      break;
    }
  return h;
}

void Simulator::log(const Node& n, const std::string& kind, const std::string& text) {
  log_.add(n.local_us, n.index, n.spec.name, kind, text);
}

// --- launching nodes --------------------------------------------------------

void Simulator::launch(Node& n, hal::ResetCause cause) {
  n.decoder = hal::wire::FrameDecoder();
  n.pending = 0;
  n.wdt_started = false;
  n.requests_since_wait = 0;
  n.bye_code = -1;
  n.shutting_down = false;
  n.uart_rx.clear();
  n.local_us = std::max(n.local_us, now_us_);
  n.horizon_us = n.local_us;
  if (n.spec.kind == "qemu") {
    launch_qemu(n);
  } else if (opt_.launch == "thread") {
    launch_thread(n);
  } else {
    launch_process(n);
  }
  ::fcntl(n.rfd, F_SETFL, ::fcntl(n.rfd, F_GETFL) | O_NONBLOCK);
  n.state = Node::State::running;
  ++n.sum.boots;
  log(n, "start", std::string("kind=") + n.spec.kind + " reset=" + hal::to_string(cause));
  n.reset_cause = cause;  // told to the node in the handshake
  if (!handshake(n)) {
    finish(n, "handshake_failed");
    return;
  }
  serve(n);
}

void Simulator::launch_process(Node& n) {
  if (opt_.node_exe.empty()) throw std::runtime_error("no node executable for process launch");
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(sv[0]);
    const int fd = ::dup(sv[1]);  // dup clears CLOEXEC for the child's copy
    const std::string fds = std::to_string(fd);
    ::execl(opt_.node_exe.c_str(), opt_.node_exe.c_str(), "--fd", fds.c_str(),
            static_cast<char*>(nullptr));
    std::fprintf(stderr, "swarmsat-sim: cannot run %s: %s\n", opt_.node_exe.c_str(),
                 std::strerror(errno));
    ::_exit(127);
  }
  ::close(sv[1]);
  n.pid = pid;
  n.rfd = n.wfd = sv[0];
}

void Simulator::launch_thread(Node& n) {
  if (!opt_.thread_entry) throw std::runtime_error("no node entry for thread launch");
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
  n.rfd = n.wfd = sv[0];
  NodeThreadEntry entry = opt_.thread_entry;
  Node* raw = &n;
  const int fd = sv[1];
  n.thread = std::thread([entry, raw, fd] {
    raw->thread_rc = entry(fd);
    ::close(fd);
  });
}

void Simulator::launch_qemu(Node& n) {
  const std::string elf = n.spec.elf.empty() ? opt_.qemu_elf : n.spec.elf;
  if (elf.empty()) throw std::runtime_error(n.spec.name + ": kind qemu needs an elf (--qemu-elf)");
  if (!std::filesystem::exists(elf)) throw std::runtime_error(n.spec.name + ": no image " + elf);
  n.fifo_prefix = std::filesystem::absolute(opt_.out_dir).string() + "/" + n.spec.name;
  const std::string g2s = n.fifo_prefix + ".g2s", s2g = n.fifo_prefix + ".s2g";
  for (const std::string& p : {g2s, s2g}) {
    ::unlink(p.c_str());
    if (::mkfifo(p.c_str(), 0600) != 0)
      throw std::runtime_error("mkfifo " + p + ": " + std::strerror(errno));
  }
  n.rfd = ::open(g2s.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (n.rfd < 0) throw std::runtime_error("open " + g2s + ": " + std::strerror(errno));
  const std::string qlog = opt_.out_dir + "/" + n.spec.name + ".qemu.log";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    const int lf = ::open(qlog.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (lf >= 0) {
      ::dup2(lf, 1);
      ::dup2(lf, 2);
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    const std::string append = "sim " + n.fifo_prefix;
    ::execlp(opt_.qemu_bin.c_str(), opt_.qemu_bin.c_str(), "-M", "mps2-an386", "-nographic",
             "-monitor", "none", "-semihosting-config", "enable=on,target=native", "-kernel",
             elf.c_str(), "-append", append.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "cannot run %s: %s\n", opt_.qemu_bin.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  n.pid = pid;
  // The guest opens g2s for writing, then s2g for reading; wait for the latter.
  const double give_up = wall_now() + opt_.unresponsive_s;
  while ((n.wfd = ::open(s2g.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC)) < 0) {
    int status = 0;
    if (errno != ENXIO || ::waitpid(pid, &status, WNOHANG) == pid || wall_now() > give_up) {
      n.pid = -1;
      throw std::runtime_error(n.spec.name + ": QEMU did not open the wire (see " + qlog + ")");
    }
    ::usleep(2000);
  }
  ::fcntl(n.wfd, F_SETFL, ::fcntl(n.wfd, F_GETFL) & ~O_NONBLOCK);
}

void Simulator::stop(Node& n) {
  n.wdt_started = false;  // a board without power has no watchdog running
  if (n.rfd >= 0) ::close(n.rfd);
  if (n.wfd >= 0 && n.wfd != n.rfd) ::close(n.wfd);
  n.rfd = n.wfd = -1;
  if (n.thread.joinable()) {
    n.thread.join();
    n.sum.exit_code = n.thread_rc;
  }
  if (n.pid > 0) {
    int status = 0;
    const double give_up = wall_now() + 10;
    while (::waitpid(n.pid, &status, WNOHANG) == 0) {
      if (wall_now() > give_up) {
        ::kill(n.pid, SIGKILL);
        ::waitpid(n.pid, &status, 0);
        break;
      }
      ::usleep(1000);
    }
    n.sum.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    n.pid = -1;
  }
  if (!n.fifo_prefix.empty()) {
    ::unlink((n.fifo_prefix + ".g2s").c_str());
    ::unlink((n.fifo_prefix + ".s2g").c_str());
    n.fifo_prefix.clear();
  }
}

void Simulator::finish(Node& n, const std::string& why) {
  if (n.state == Node::State::finished) return;
  n.state = Node::State::finished;
  n.console.flush();
  stop(n);
  if (n.sum.exit_code < 0 && n.bye_code >= 0) n.sum.exit_code = n.bye_code;
  log(n, "exit", "why=" + why + " code=" + std::to_string(n.sum.exit_code));
}

void Simulator::restart(Node& n, hal::ResetCause cause, const std::string& why) {
  log(n, "reset", "why=" + why);
  n.state = Node::State::finished;
  n.console.flush();
  stop(n);
  if (n.sum.restarts >= static_cast<uint32_t>(opt_.max_restarts)) {
    log(n, "exit", "why=too_many_restarts");
    return;
  }
  ++n.sum.restarts;
  n.sum.exit_code = -1;
  launch(n, cause);
}

// --- the conversation ---------------------------------------------------------

void Simulator::send(Node& n, Type type, const std::vector<uint8_t>& body) {
  std::vector<uint8_t> payload;
  payload.reserve(8 + body.size());
  put_u64(payload, n.local_us);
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
  put_u64(body, n.horizon_us);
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
  constexpr int kSpinReads = 200;
  int spins = 0;
  while (true) {
    if (n.decoder.next(f)) return true;
    if (n.rfd < 0) return false;
    // Read first (the reply is usually there already), poll only when not.
    const ssize_t got = ::read(n.rfd, n.decoder.write_ptr(), n.decoder.write_space());
    if (got > 0) {
      n.decoder.commit(static_cast<size_t>(got));
      continue;
    }
    if (got == 0) return false;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return false;
    // The answer is usually microseconds away: spinning briefly saves the
    // scheduler wake-up that dominates a round trip on a loaded VM.
    if (++spins < kSpinReads) continue;
    spins = 0;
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

void Simulator::handle(Node& n, const FrameView& f) {
  Reader r(f.payload, f.len);
  ++n.sum.requests;
  auto reply_status = [&](Type t, Status s) {
    send(n, t, std::vector<uint8_t>{static_cast<uint8_t>(s)});
  };
  switch (f.type) {
    case Type::uart_config:
      break;  // baud and event bits matter once models send bytes
    case Type::uart_write: {
      const uint8_t port = r.u8();
      if (port == 0) n.console.receive(r.rest(), r.remaining());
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
      const uint64_t deadline = n.local_us + r.u32();
      auto check = [this, &n, pin, level, deadline](uint64_t now) {
        if (n.gpio.read(pin) == level || now >= deadline) {
          n.local_us = std::max(n.local_us, std::min(now, deadline));
          send(n, Type::gpio_waited,
               std::vector<uint8_t>{uint8_t(n.gpio.read(pin) == level ? Status::ok : Status::timeout)});
          return true;
        }
        return false;
      };
      // No model drives a pin on its own yet, so a pin that does not match
      // now cannot change before the timeout: answer at once when the node's
      // horizon covers it.
      if (!check(n.local_us) && !(deadline <= n.horizon_us && check(deadline))) {
        n.blocked = Blocked{deadline, check};
        n.state = Node::State::blocked;
      }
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
      I2cModel* m = n.devices.i2c(bus, addr);
      const Status s = m ? m->transfer(n.local_us, r.rest(), r.remaining(), body.data() + 1, rlen)
                         : Status::nack;
      if (s != Status::ok) body.resize(1);
      body[0] = static_cast<uint8_t>(s);
      send(n, Type::i2c_data, body);
      break;
    }
    case Type::adc_read: {
      const uint8_t ch = r.u8();
      std::vector<uint8_t> body;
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
    n.sum.last_mode = fields(line)["to"];
  } else if (word == "STATS") {
    auto f = fields(line);
    TaskSummary& t = n.sum.tasks[f["task"]];
    t.runs += to_u64(f["runs"]);
    t.overruns += to_u64(f["overruns"]);
    t.worst_us = std::max(t.worst_us, to_u64(f["worst_us"]));
  } else if (word == "SHUTDOWN") {
    n.sum.clean_shutdown = fields(line)["clean"] == "1";
  }
}

// --- the clock ----------------------------------------------------------------

uint64_t Simulator::fault_us(const Fault& f) { return static_cast<uint64_t>(f.at_s * 1e6 + 0.5); }

void Simulator::apply_faults() {
  while (next_fault_ < scenario_.faults.size() &&
         fault_us(scenario_.faults[next_fault_]) <= now_us_) {
    const Fault& f = scenario_.faults[next_fault_++];
    for (auto& np : nodes_) {
      Node& n = *np;
      if (n.spec.name != f.node || n.state == Node::State::off) continue;
      n.local_us = std::max(n.local_us, now_us_);
      if (f.kind == "reset") {
        restart(n, hal::ResetCause::external, "reset_line");
      } else {
        log(n, "power", "off off_s=" + std::to_string(static_cast<uint64_t>(f.off_s)));
        n.state = Node::State::finished;
        n.console.flush();
        stop(n);
        n.state = Node::State::off;
        n.power_on_at = now_us_ + static_cast<uint64_t>(f.off_s * 1e6 + 0.5);
      }
    }
  }
}

uint64_t Simulator::next_time() const {
  uint64_t t = kNever;
  if (next_fault_ < scenario_.faults.size()) t = fault_us(scenario_.faults[next_fault_]);
  for (const auto& np : nodes_) {
    const Node& n = *np;
    if (n.state == Node::State::waiting)
      t = std::min(t, (n.pending & n.wait_mask) ? now_us_ : n.wait_until);
    if (n.state == Node::State::blocked) t = std::min(t, n.blocked.next_check);
    if (n.state == Node::State::off) t = std::min(t, n.power_on_at);
    if (n.state == Node::State::waiting && n.wdt_started)
      t = std::min(t, n.wdt_last_kick + n.wdt_timeout_us + 1);
  }
  return t;
}

void Simulator::progress(bool final) {
  if (!opt_.progress) return;
  const double w = wall_now();
  if (!final && w - last_progress_ < 5.0) return;
  last_progress_ = w;
  const double sim_s = static_cast<double>(now_us_) / 1e6;
  const double el = w - wall_start_;
  std::fprintf(stderr, "swarmsat-sim: %s t=%.0f/%.0f s (%.0f%%) %.0fx real time\n",
               scenario_.name.c_str(), sim_s, scenario_.duration_s,
               100.0 * sim_s / scenario_.duration_s, el > 0 ? sim_s / el : 0.0);
}

const SimSummary& Simulator::run() {
  std::filesystem::create_directories(opt_.out_dir);
  if (!log_.open(opt_.out_dir + "/events.log"))
    throw std::runtime_error("cannot write " + opt_.out_dir + "/events.log");
  ::signal(SIGPIPE, SIG_IGN);
  wall_start_ = last_progress_ = wall_now();
  for (auto& n : nodes_) launch(*n, hal::ResetCause::power_on);

  while (true) {
    const uint64_t t = std::min(next_time(), end_us_);
    if (t > now_us_) now_us_ = t;
    apply_faults();
    // Every node due at this instant is woken first and then served in
    // scenario order: the nodes compute in parallel, yet each request is
    // answered in a fixed order, so the log does not depend on scheduling.
    std::vector<Node*> woken;
    for (auto& np : nodes_) {
      Node& n = *np;
      if (n.state == Node::State::waiting && n.wdt_started &&
          now_us_ > n.wdt_last_kick + n.wdt_timeout_us) {
        ++n.sum.watchdog_resets;
        n.local_us = std::max(n.local_us, n.wdt_last_kick + n.wdt_timeout_us);
        restart(n, hal::ResetCause::watchdog, "watchdog");
        continue;
      }
      if (n.state == Node::State::off && n.power_on_at <= now_us_) {
        n.local_us = std::max(n.local_us, n.power_on_at);
        n.power_on_at = kNever;
        log(n, "power", "on");
        ++n.sum.restarts;
        n.sum.exit_code = -1;
        launch(n, hal::ResetCause::power_on);
        continue;
      }
      if (n.state == Node::State::blocked && n.blocked.next_check <= now_us_) {
        if (n.blocked.check(now_us_)) {
          n.state = Node::State::running;
          n.horizon_us = std::max(n.horizon_us, n.local_us);
          woken.push_back(&n);
        }
      } else if (n.state == Node::State::waiting &&
                 ((n.pending & n.wait_mask) || n.wait_until <= now_us_)) {
        send_wake(n, 0);
        woken.push_back(&n);
      }
    }
    for (Node* n : woken) serve(*n);
    log_.flush_before(now_us_);
    progress(false);
    if (woken.empty() && now_us_ >= end_us_) break;
    bool any = false;
    for (auto& np : nodes_) any = any || np->state != Node::State::finished;
    if (!any) break;
  }

  // The end: every node is told to shut down and may finish its work (its
  // last storage writes take their time on the node's own clock).
  for (auto& np : nodes_) {
    Node& n = *np;
    n.shutting_down = true;
    if (n.state == Node::State::off) {
      log(n, "exit", "why=powered_off_at_end");
      n.state = Node::State::finished;
    }
    while (n.state != Node::State::finished) {
      if (n.state == Node::State::waiting) {
        send_wake(n, hal::kEventShutdown);
        serve(n);
      } else if (n.state == Node::State::blocked) {
        if (n.blocked.check(std::max(now_us_, n.blocked.next_check))) {
          n.state = Node::State::running;
          serve(n);
        }
      } else if (n.state == Node::State::running) {
        serve(n);
      }
    }
  }
  progress(true);
  summary_.scenario = scenario_.name;
  summary_.seed = scenario_.seed;
  summary_.simulated_s = static_cast<double>(end_us_) / 1e6;
  summary_.wall_s = wall_now() - wall_start_;
  summary_.nodes.clear();
  for (auto& np : nodes_) summary_.nodes.push_back(np->sum);
  log_.close();
  return summary_;
}

}  // namespace swarmsat::sim
