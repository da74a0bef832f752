// The operator side of a simulated ground station: a Unix stream socket
// speaking JSON lines in lockstep with the simulated clock
// (docs/ground-station-protocol.md). One tool at a time.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace swarmsat::sim {

class GroundToolLink {
 public:
  // What the tool asked the station to send, in answer to one message.
  struct TxRequest {
    std::vector<uint8_t> bytes;
    double delay_ms = 0;
    int64_t id = -1;   // the tool's id, echoed in `sent`/`refused`
    std::string error;  // non-empty: refuse it (bad_hex, too_long)
  };

  GroundToolLink() = default;
  ~GroundToolLink();
  GroundToolLink(const GroundToolLink&) = delete;
  GroundToolLink& operator=(const GroundToolLink&) = delete;

  // Creates the socket (replacing a stale one); throws std::runtime_error.
  void listen(const std::string& path);
  // Accepts a waiting tool: blocks up to timeout_s (0: just checks). True
  // when a tool is connected afterwards.
  bool accept(double timeout_s);
  bool connected() const { return fd_ >= 0; }

  // Sends msg and reads the answer up to `done`. False (and the link is
  // closed, `why` set) when the tool is gone or silent past timeout_s.
  bool exchange(const nlohmann::json& msg, double timeout_s, std::vector<TxRequest>& out,
                std::string& why);
  // Sends a message that is not answered (refused, end).
  void notify(const nlohmann::json& msg);
  void close();

  const std::string& path() const { return path_; }

 private:
  bool write_line(const std::string& line);
  bool read_line(std::string& line, double timeout_s, std::string& why);

  std::string path_;
  int listen_fd_ = -1;
  int fd_ = -1;
  std::string inbuf_;
};

}  // namespace swarmsat::sim
