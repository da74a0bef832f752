#include "ground/station.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "ground/error.hpp"
#include "ground/sign.hpp"

namespace swarmsat::ground {
namespace {

constexpr size_t kMaxLine = 64 * 1024;  // the protocol's bound on one JSON line

// Integral delays as integers in the tx line ("delay_ms":500, not 500.0).
Json number(double v) {
  if (v >= 0 && v < 9e15 && std::floor(v) == v) return static_cast<uint64_t>(v);
  return v;
}

uint64_t t_us_of(const Json& msg) {
  const auto t = msg.find("t_us");
  if (t == msg.end() || !is_json_time(*t))
    throw IoError("protocol: '" + msg.value("type", std::string("?")) + "' without a t_us >= 0");
  return t->get<uint64_t>();
}

}  // namespace

bool is_json_time(const Json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<int64_t>() >= 0);
}

StationSession::StationSession(StationConfig cfg, std::ostream& log, std::ostream& err)
    : cfg_(std::move(cfg)), log_(log), err_(err) {}

void StationSession::log(const Json& line) {
  log_ << line.dump() << '\n';
  log_.flush();  // a crash loses nothing already heard
}

Json StationSession::base_line(const char* type, const Json& msg) const {
  Json j;
  j["type"] = type;
  const auto t = msg.find("t_us");
  if (t != msg.end() && is_json_time(*t)) {
    j["t_us"] = *t;
    j["t_s"] = static_cast<double>(t->get<uint64_t>()) / 1e6;
  }
  j["station"] = station_;
  return j;
}

void StationSession::add_line(const std::string& line) {
  ++stdin_lines_;
  const std::string where = "stdin:" + std::to_string(stdin_lines_);
  try {
    std::optional<Action> a =
        parse_script_line(line, where, {cfg_.key.has_value(), !cfg_.seq_file.empty()});
    if (!a) return;
    if (a->trigger == Trigger::on_beacon && beacon_count_[a->satellite_id] >= a->beacon_n)
      err_ << where << ": beacon " << a->beacon_n << " of " << sat_hex(a->satellite_id)
           << " was already heard; this line will not fire\n";
    cfg_.actions.push_back(std::move(*a));
  } catch (const InputError& e) {
    err_ << e.what() << " (line ignored)\n";
  }
}

void StationSession::fire(Action& a, uint64_t t_us, double delay_ms, std::vector<Json>& out) {
  a.fired = true;
  Bytes frame;
  std::optional<uint32_t> seq;
  try {
    switch (a.kind) {
      case ActionKind::command: {
        const Key& k = a.key ? *a.key : *cfg_.key;
        const SignedFrame f = sign_command(a.satellite_id, a.command, k, cfg_.seq_file, a.seq);
        frame = f.bytes;
        seq = f.sequence;
        break;
      }
      case ActionKind::replay: {
        const auto it = last_sent_.find(a.satellite_id);
        if (it == last_sent_.end())
          throw InputError("replay: nothing was sent to " + sat_hex(a.satellite_id) + " yet");
        frame = parse_hex(it->second);
        break;
      }
      case ActionKind::raw: frame = a.raw; break;
    }
  } catch (const std::exception& e) {
    ++action_errors_;
    Json j;
    j["type"] = "error";
    j["t_us"] = t_us;
    j["t_s"] = static_cast<double>(t_us) / 1e6;
    j["station"] = station_;
    j["where"] = a.where;
    j["action"] = a.text;
    j["error"] = e.what();
    log(j);
    err_ << a.where << ": " << e.what() << " (not sent)\n";
    return;
  }
  const int64_t id = next_id_++;
  Sent s;
  s.where = a.where;
  s.text = a.text;
  s.satellite_id = a.satellite_id;
  s.sequence = seq;
  s.hex = to_hex(frame);
  txs_[id] = s;
  last_sent_[a.satellite_id] = s.hex;
  if (seq) tx_of_seq_[{a.satellite_id, *seq}] = id;
  ++requested_;

  Json tx;
  tx["type"] = "tx";
  tx["hex"] = s.hex;
  tx["delay_ms"] = number(delay_ms);
  tx["id"] = id;
  out.push_back(tx);

  Json j;
  j["type"] = "tx";
  j["t_us"] = t_us;
  j["t_s"] = static_cast<double>(t_us) / 1e6;
  j["station"] = station_;
  j["id"] = id;
  j["delay_ms"] = number(delay_ms);
  j["where"] = a.where;
  j["action"] = a.text;
  j["satellite_id"] = a.satellite_id;
  if (seq) j["sequence"] = *seq;
  j["hex"] = s.hex;
  log(j);
}

void StationSession::fire_due(uint64_t t_us, const Json* beacon, std::vector<Json>& out) {
  // Index loop: fire() never adds actions, but add_line() may have.
  for (size_t i = 0; i < cfg_.actions.size(); ++i) {
    Action& a = cfg_.actions[i];
    if (a.fired) continue;
    switch (a.trigger) {
      case Trigger::on_beacon:
        if (beacon != nullptr && beacon->at("satellite_id").get<unsigned>() == a.satellite_id &&
            beacon_count_[a.satellite_id] == a.beacon_n)
          fire(a, t_us, a.delay_ms, out);
        break;
      case Trigger::at:
        if (a.at_us <= t_us) fire(a, t_us, 0, out);
        break;
      case Trigger::now: fire(a, t_us, 0, out); break;
    }
  }
}

std::vector<Json> StationSession::handle(const Json& msg) {
  std::vector<Json> out;
  if (!msg.is_object()) throw IoError("protocol: a line that is not a JSON object");
  const auto type_it = msg.find("type");
  if (type_it == msg.end() || !type_it->is_string())
    throw IoError("protocol: a message without \"type\"");
  const std::string type = type_it->get<std::string>();
  const Json done = {{"type", "done"}};

  if (type == "hello") {
    const uint64_t t = t_us_of(msg);
    station_ = msg.value("station", std::string("?"));
    Json j = base_line("hello", msg);
    for (auto it = msg.begin(); it != msg.end(); ++it)
      if (!j.contains(it.key())) j[it.key()] = *it;
    log(j);
    fire_due(t, nullptr, out);
    out.push_back(done);
  } else if (type == "rx") {
    const uint64_t t = t_us_of(msg);
    ++packets_;
    const bool crc_ok = msg.value("crc_ok", false);
    if (!crc_ok) ++crc_errors_;
    Json j = base_line("rx", msg);
    for (const char* k : {"rssi_dbm", "snr_db", "freq_hz"}) {
      const auto v = msg.find(k);
      if (v != msg.end()) j[k] = *v;
    }
    j["crc_ok"] = crc_ok;
    const std::string hex = msg.value("hex", std::string());
    j["hex"] = hex;
    Json d;
    try {
      d = decode_packet(parse_hex(hex), cfg_.key ? &*cfg_.key : nullptr);
    } catch (const InputError& e) {
      d = {{"kind", "unknown"}, {"reason", std::string("rx: ") + e.what()}};
    }
    for (auto it = d.begin(); it != d.end(); ++it)
      if (it.key() != "hex") j[it.key()] = *it;
    const std::string kind = d.value("kind", std::string("unknown"));
    const Json* beacon = nullptr;
    if (kind == "beacon") {
      const auto sat = d["satellite_id"].get<uint8_t>();
      const bool check_ok = d.value("check_ok", false);
      if (check_ok)
        ++heard_[sat].beacons;
      else
        ++heard_[sat].bad_check;
      if (crc_ok && check_ok) {
        ++beacon_count_[sat];
        j["beacon_n"] = beacon_count_[sat];
        beacon = &d;
      }
    } else if (kind == "reply") {
      const auto sat = d["satellite_id"].get<uint8_t>();
      ++heard_[sat].replies;
      ++replies_verified_;
      const auto it = tx_of_seq_.find({sat, d["sequence"].get<uint32_t>()});
      if (it != tx_of_seq_.end()) j["in_reply_to"] = it->second;
    } else if (kind == "command") {
      ++heard_[d["satellite_id"].get<uint8_t>()].commands;
    } else {
      ++unknown_;
    }
    if (msg.contains("truth")) j["truth"] = msg["truth"];
    log(j);
    fire_due(t, beacon, out);
    out.push_back(done);
  } else if (type == "sent") {
    const uint64_t t = t_us_of(msg);
    ++sent_;
    Json j = base_line("sent", msg);
    if (msg.contains("end_us")) j["end_us"] = msg["end_us"];
    if (msg.contains("id")) {
      j["id"] = msg["id"];
      const auto it =
          msg["id"].is_number_integer() ? txs_.find(msg["id"].get<int64_t>()) : txs_.end();
      if (it != txs_.end()) {
        j["where"] = it->second.where;
        j["action"] = it->second.text;
        j["satellite_id"] = it->second.satellite_id;
        if (it->second.sequence) j["sequence"] = *it->second.sequence;
        j["hex"] = it->second.hex;
      }
    }
    log(j);
    fire_due(t, nullptr, out);
    out.push_back(done);
  } else if (type == "refused") {
    ++refused_;
    ++action_errors_;
    Json j = base_line("refused", msg);
    j["reason"] = msg.value("reason", std::string("?"));
    if (msg.contains("id")) {
      j["id"] = msg["id"];
      const auto it =
          msg["id"].is_number_integer() ? txs_.find(msg["id"].get<int64_t>()) : txs_.end();
      if (it != txs_.end()) {
        j["where"] = it->second.where;
        j["action"] = it->second.text;
        j["hex"] = it->second.hex;
        err_ << it->second.where << ": the station refused the frame ("
             << j["reason"].get<std::string>() << ")\n";
      }
    }
    log(j);
  } else if (type == "tick") {
    fire_due(t_us_of(msg), nullptr, out);
    out.push_back(done);
  } else if (type == "end") {
    log(base_line("end", msg));
    finished_ = true;
  }
  // Other types: ignored, not answered (the protocol lets either side grow).
  return out;
}

std::string StationSession::summary() const {
  std::string s = "station " + station_ + ": heard " + std::to_string(packets_) + " packets (" +
                  std::to_string(crc_errors_) + " with CRC errors, " + std::to_string(unknown_) +
                  " unknown)";
  for (const auto& [sat, h] : heard_) {
    s += "; " + sat_hex(sat) + ": " + std::to_string(h.beacons) + " beacons";
    if (h.bad_check) s += " (+" + std::to_string(h.bad_check) + " failing the XOR)";
    if (h.replies) s += ", " + std::to_string(h.replies) + " replies";
    if (h.commands) s += ", " + std::to_string(h.commands) + " command frames";
  }
  s += "; commands: " + std::to_string(requested_) + " requested, " + std::to_string(sent_) +
       " sent, " + std::to_string(refused_) + " refused by the station";
  s += "; replies verified: " + std::to_string(replies_verified_);
  if (action_errors_) s += "; action errors: " + std::to_string(action_errors_);
  return s;
}

namespace {

int connect_unix(const std::string& path, double timeout_s) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof(addr.sun_path))
    throw InputError(path + ": socket path longer than " +
                     std::to_string(sizeof(addr.sun_path) - 1) + " bytes");
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw IoError(std::string("socket: ") + std::strerror(errno));
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0) return fd;
    const int e = errno;
    ::close(fd);
    // The simulator may not have created the socket yet: wait for it.
    if ((e == ENOENT || e == ECONNREFUSED) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    throw IoError(path + ": cannot connect: " + std::strerror(e));
  }
}

void send_all(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::send(fd, s.data() + done, s.size() - done, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(std::string("send to the simulator: ") + std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
}

// Whatever the operator has typed so far, without waiting for more.
class StdinLines {
 public:
  StdinLines(int fd, bool on) : fd_(fd), open_(on) {}
  void drain(LockstepSession& s) {
    while (open_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0 || (p.revents & (POLLIN | POLLHUP | POLLERR)) == 0) return;
      char b[4096];
      const ssize_t n = ::read(fd_, b, sizeof(b));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        open_ = false;  // EOF (or an error): no more lines
        if (!buf_.empty()) s.add_line(buf_);
        buf_.clear();
        return;
      }
      buf_.append(b, static_cast<size_t>(n));
      size_t pos;
      while ((pos = buf_.find('\n')) != std::string::npos) {
        s.add_line(buf_.substr(0, pos));
        buf_.erase(0, pos + 1);
      }
    }
  }

 private:
  int fd_;
  bool open_;
  std::string buf_;
};

}  // namespace

int run_station(const StationRun& run, LockstepSession& session, std::ostream& err) {
  int rc = kExitOk;
  int fd = -1;
  try {
    fd = connect_unix(run.socket_path, run.connect_timeout_s);
    StdinLines input(run.stdin_fd, run.read_stdin);
    std::string buf;
    char chunk[8192];
    while (!session.finished()) {
      const ssize_t n = ::read(fd, chunk, sizeof(chunk));
      if (n < 0) {
        if (errno == EINTR) continue;
        throw IoError(std::string("read from the simulator: ") + std::strerror(errno));
      }
      if (n == 0) throw IoError("the simulator closed the connection before 'end'");
      buf.append(chunk, static_cast<size_t>(n));
      size_t pos;
      while (!session.finished() && (pos = buf.find('\n')) != std::string::npos) {
        const std::string line = buf.substr(0, pos);
        buf.erase(0, pos + 1);
        if (trim(line).empty()) continue;
        input.drain(session);
        Json msg;
        try {
          msg = Json::parse(line);
        } catch (const nlohmann::json::exception& e) {
          throw IoError(std::string("protocol: a line that is not JSON: ") + e.what());
        }
        std::string answer;
        for (const Json& r : session.handle(msg)) answer += r.dump() + "\n";
        if (!answer.empty()) send_all(fd, answer);
      }
      if (buf.size() > kMaxLine) throw IoError("protocol: a line longer than 64 KiB");
    }
  } catch (const InputError& e) {
    err << "swarmsat-ground " << run.tool << ": " << e.what() << "\n";
    rc = kExitBadInput;
  } catch (const std::exception& e) {
    err << "swarmsat-ground " << run.tool << ": " << e.what() << "\n";
    rc = kExitFailure;
  }
  if (fd >= 0) ::close(fd);
  err << session.summary() << "\n";
  if (rc == kExitOk && session.action_errors() > 0) rc = kExitFailure;
  return rc;
}

}  // namespace swarmsat::ground
