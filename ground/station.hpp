// `station`: the operator's side of a simulated ground station
// (docs/ground-station-protocol.md). Every message the simulator stops its
// clock for (hello, rx, sent, tick) is answered at once with the tx lines
// of the actions it fires and a done, so the run never waits on a person
// and a scripted run is the same every time.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "ground/decode.hpp"
#include "ground/key_file.hpp"
#include "ground/script.hpp"

namespace swarmsat::ground {

struct StationConfig {
  std::optional<Key> key;  // signs commands, verifies replies
  std::string seq_file;    // empty: no commands
  std::vector<Action> actions;
};

// A protocol time field (t_us): a non-negative integer.
bool is_json_time(const Json& v);

// What run_station drives: the protocol logic of one tool without the
// socket (`station` here, `downlink` in ground/downlink.hpp).
class LockstepSession {
 public:
  virtual ~LockstepSession() = default;
  // Handles one simulator message. Returns the lines to send back (each a
  // JSON object: tx..., then done) -- empty for messages that are not
  // answered (refused, end, unknown types). Sets finished() on end.
  virtual std::vector<Json> handle(const Json& msg) = 0;
  // A line the operator typed (stdin) while running.
  virtual void add_line(const std::string& line) = 0;
  virtual bool finished() const = 0;
  // Failures that make the exit code 1 although the run reached its end.
  virtual int action_errors() const = 0;
  // The stderr summary.
  virtual std::string summary() const = 0;
};

// The protocol logic without the socket: one message in, the answer out.
class StationSession final : public LockstepSession {
 public:
  StationSession(StationConfig cfg, std::ostream& log, std::ostream& err);

  std::vector<Json> handle(const Json& msg) override;

  // Adds an action typed by the operator (stdin) while running; fires with
  // the next message. Errors are reported on err and the line is dropped.
  void add_line(const std::string& line) override;

  bool finished() const override { return finished_; }
  int action_errors() const override { return action_errors_; }
  // The stderr summary: packets heard per satellite, commands sent, replies verified.
  std::string summary() const override;

 private:
  struct Sent {
    std::string where, text;
    uint8_t satellite_id = 0;
    std::optional<uint32_t> sequence;  // commands only
    std::string hex;
  };
  struct Heard {
    uint32_t beacons = 0, bad_check = 0, replies = 0, commands = 0;
  };

  void fire(Action& a, uint64_t t_us, double delay_ms, std::vector<Json>& out);
  void fire_due(uint64_t t_us, const Json* beacon, std::vector<Json>& out);
  void log(const Json& line);
  Json base_line(const char* type, const Json& msg) const;

  StationConfig cfg_;
  std::ostream& log_;
  std::ostream& err_;
  std::string station_ = "?";
  std::map<uint8_t, uint32_t> beacon_count_;  // good beacons heard, per satellite
  std::map<uint8_t, Heard> heard_;
  std::map<uint8_t, std::string> last_sent_;  // hex of the last frame sent to a satellite
  std::map<int64_t, Sent> txs_;               // by tx id
  std::map<std::pair<uint8_t, uint32_t>, int64_t> tx_of_seq_;  // (sat, seq) -> tx id
  int64_t next_id_ = 1;
  int stdin_lines_ = 0;
  uint32_t packets_ = 0, crc_errors_ = 0, unknown_ = 0, sent_ = 0, refused_ = 0, requested_ = 0,
           replies_verified_ = 0;
  int action_errors_ = 0;
  bool finished_ = false;
};

struct StationRun {
  std::string socket_path;
  double connect_timeout_s = 10;
  bool read_stdin = false;  // operator lines on fd 0, read without blocking
  int stdin_fd = 0;
  std::string tool = "station";  // names the tool in error messages
};

// Connects, runs the session to `end`, prints the summary on err. Returns
// the exit code: 0, or 1 when the connection failed or was lost before end,
// the simulator broke the protocol, or an action could not be carried out.
int run_station(const StationRun& run, LockstepSession& session, std::ostream& err);

}  // namespace swarmsat::ground
