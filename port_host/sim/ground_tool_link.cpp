#include "port_host/sim/ground_tool_link.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace swarmsat::sim {
namespace {

constexpr size_t kMaxLine = 64 * 1024;

double wall() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

bool parse_hex(const std::string& s, std::vector<uint8_t>& out) {
  auto nib = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  if (s.size() % 2) return false;
  out.clear();
  for (size_t i = 0; i < s.size(); i += 2) {
    const int a = nib(s[i]), b = nib(s[i + 1]);
    if (a < 0 || b < 0) return false;
    out.push_back(static_cast<uint8_t>(a << 4 | b));
  }
  return true;
}

}  // namespace

GroundToolLink::~GroundToolLink() {
  close();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (!path_.empty()) ::unlink(path_.c_str());
}

void GroundToolLink::listen(const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof(addr.sun_path))
    throw std::runtime_error(path + ": socket path longer than " + std::to_string(sizeof(addr.sun_path) - 1) +
                             " characters (use a shorter --out)");
  ::unlink(path.c_str());
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw std::runtime_error(path + ": socket: " + std::strerror(errno));
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 1) != 0)
    throw std::runtime_error(path + ": cannot listen: " + std::strerror(errno));
  path_ = path;
}

bool GroundToolLink::accept(double timeout_s) {
  if (fd_ >= 0) return true;
  if (listen_fd_ < 0) return false;
  pollfd p{listen_fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0) return false;
  fd_ = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
  inbuf_.clear();
  return fd_ >= 0;
}

void GroundToolLink::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool GroundToolLink::write_line(const std::string& line) {
  size_t off = 0;
  while (off < line.size()) {
    const ssize_t w = ::send(fd_, line.data() + off, line.size() - off, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    off += static_cast<size_t>(w);
  }
  return true;
}

bool GroundToolLink::read_line(std::string& line, double timeout_s, std::string& why) {
  const double deadline = wall() + timeout_s;
  for (;;) {
    const size_t nl = inbuf_.find('\n');
    if (nl != std::string::npos) {
      line = inbuf_.substr(0, nl);
      inbuf_.erase(0, nl + 1);
      return true;
    }
    if (inbuf_.size() > kMaxLine) {
      why = "line longer than 64 KiB";
      return false;
    }
    const double left = deadline - wall();
    if (left <= 0) {
      why = "timeout";
      return false;
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left * 1000) + 1);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char buf[4096];
    const ssize_t got = ::read(fd_, buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      why = "gone";
      return false;
    }
    inbuf_.append(buf, static_cast<size_t>(got));
  }
}

bool GroundToolLink::exchange(const nlohmann::json& msg, double timeout_s, std::vector<TxRequest>& out,
                              std::string& why) {
  if (fd_ < 0) {
    why = "gone";
    return false;
  }
  if (!write_line(msg.dump() + "\n")) {
    why = "gone";
    close();
    return false;
  }
  std::string line;
  while (read_line(line, timeout_s, why)) {
    if (line.empty()) continue;
    nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("type") || !j.at("type").is_string()) continue;  // ignored
    const std::string type = j.at("type").get<std::string>();
    if (type == "done") return true;
    if (type != "tx") continue;
    TxRequest tx;
    if (j.contains("id") && j.at("id").is_number_integer()) tx.id = j.at("id").get<int64_t>();
    if (j.contains("delay_ms") && j.at("delay_ms").is_number())
      tx.delay_ms = std::max(0.0, j.at("delay_ms").get<double>());
    const std::string hex = j.contains("hex") && j.at("hex").is_string() ? j.at("hex").get<std::string>() : "";
    if (!parse_hex(hex, tx.bytes) || tx.bytes.empty())
      tx.error = "bad_hex";
    else if (tx.bytes.size() > 255)
      tx.error = "too_long";
    out.push_back(std::move(tx));
  }
  close();
  return false;
}

void GroundToolLink::notify(const nlohmann::json& msg) {
  if (fd_ >= 0 && !write_line(msg.dump() + "\n")) close();
}

}  // namespace swarmsat::sim
