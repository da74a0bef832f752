// `downlink`: drives the satellite's bulk downlink through a simulated ground
// station (docs/formats/downlink.md, docs/operator.md). At a beacon of the
// satellite it sends a signed downlink_start for what the archive still
// lacks, acknowledges every burst (its last packet, or a poll) with the
// bitmap of what arrived with every record's CRC good, and keeps the records
// and the coverage the satellite reports in an archive directory
// (ground/downlink_archive.hpp), so the next pass, or a restarted tool,
// resumes where this one stopped. At the end it writes one CSV per record
// type and reports the range as complete or as partial, with the missing
// sequence ranges; nothing is padded.
#pragma once
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "ground/downlink_archive.hpp"
#include "ground/key_file.hpp"
#include "ground/station.hpp"

namespace swarmsat::ground {

struct DownlinkToolConfig {
  explicit DownlinkToolConfig(Key k) : key(std::move(k)) {}
  Key key;               // signs downlink_start, verifies its reply, derives the ack key
  std::string seq_file;  // the command sequence file (shared with sign/station)
  uint8_t satellite_id = 0;
  uint16_t types = 0xFFFE;  // flight_log::kAllTypes
  uint32_t seq_first = 1;
  std::optional<uint32_t> seq_last;  // default: the newest record when the first session starts
  uint32_t t_first_s = 0;
  uint32_t t_last_s = 0xFFFFFFFFu;
  double after_s = 0;          // no session starts before this simulated time
  uint32_t max_sessions = 50;  // downlink_start commands sent, at most
  double ack_delay_ms = 0;     // after the packet that calls for it
  std::string out_dir;
};

struct DownlinkSessionRecord {
  uint32_t session = 0;  // the downlink_start's sequence
  uint64_t start_us = 0;
  uint64_t first_data_us = 0, last_data_us = 0;
  uint32_t packets = 0, bad_packets = 0, new_records = 0, new_bytes = 0, acks = 0, polls = 0;
  bool accepted = false, refused = false;
};

class DownlinkSession final : public LockstepSession {
 public:
  DownlinkSession(DownlinkToolConfig cfg, std::ostream& log, std::ostream& err);

  std::vector<Json> handle(const Json& msg) override;
  void add_line(const std::string&) override {}
  bool finished() const override { return finished_; }
  int action_errors() const override { return errors_; }
  std::string summary() const override;

  const DownlinkArchive& archive() const { return archive_; }
  // Every sequence of the target range is covered.
  bool complete() const;
  std::optional<uint32_t> target_last() const { return target_; }
  const std::vector<DownlinkSessionRecord>& sessions() const { return sessions_; }
  uint32_t passes() const { return passes_; }
  // Writes the CSVs and summary.json into the archive directory.
  void write_outputs();

 private:
  enum class Phase : uint8_t { waiting, starting, active };
  void on_beacon(uint64_t t_us, std::vector<Json>& out);
  void on_data(const Bytes& b, uint64_t t_us, std::vector<Json>& out);
  void on_poll(const Bytes& b, uint64_t t_us, std::vector<Json>& out);
  void on_reply(const Json& d, uint64_t t_us);
  void send_ack(uint16_t burst, uint64_t t_us, std::vector<Json>& out);
  void close_session();
  void log(Json j);
  Json summary_json() const;

  DownlinkToolConfig cfg_;
  std::ostream& log_;
  std::ostream& err_;
  DownlinkArchive archive_;
  uint8_t ack_key_[32] = {};
  Phase phase_ = Phase::waiting;
  std::optional<uint32_t> target_;
  std::vector<DownlinkSessionRecord> sessions_;
  std::map<uint16_t, uint16_t> bits_;  // burst -> packets received whole
  uint64_t last_data_us_ = 0;
  bool any_data_ = false;
  uint32_t passes_ = 0;
  uint32_t stale_packets_ = 0;
  int64_t next_tx_id_ = 1;
  int errors_ = 0;
  bool finished_ = false;
  uint64_t end_us_ = 0;
};

}  // namespace swarmsat::ground
