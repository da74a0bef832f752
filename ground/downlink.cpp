#include "ground/downlink.hpp"

#include <cstdio>
#include <fstream>

#include "firmware/comms/beacon.hpp"
#include "firmware/comms/command_table.hpp"
#include "firmware/comms/downlink_frame.hpp"
#include "firmware/log/log_record.hpp"
#include "ground/decode.hpp"
#include "ground/error.hpp"
#include "ground/record_types.hpp"
#include "ground/reply.hpp"
#include "ground/sign.hpp"

namespace swarmsat::ground {
namespace {

// Data further apart than this belongs to different passes (a LEO pass
// lasts at most ~15 min; the next one is over an hour away).
constexpr uint64_t kPassGapUs = 20ull * 60 * 1000000;

std::string ranges_text(const std::vector<std::pair<uint32_t, uint32_t>>& r) {
  std::string s;
  for (const auto& [a, b] : r) {
    if (!s.empty()) s += ", ";
    s += a == b ? std::to_string(a) : std::to_string(a) + "-" + std::to_string(b);
  }
  return s;
}

}  // namespace

DownlinkSession::DownlinkSession(DownlinkToolConfig cfg, std::ostream& log, std::ostream& err)
    : cfg_(std::move(cfg)), log_(log), err_(err), archive_(cfg_.out_dir) {
  comms::derive_downlink_key(cfg_.key.ref(), ack_key_);
  if (!archive_.load_note().empty()) err_ << "downlink: " << archive_.load_note() << "\n";
  if (cfg_.seq_last) target_ = cfg_.seq_last;
}

void DownlinkSession::log(Json j) {
  log_ << j.dump() << '\n';
  log_.flush();
}

bool DownlinkSession::complete() const {
  return target_.has_value() && archive_.coverage().contains(cfg_.seq_first, *target_);
}

void DownlinkSession::close_session() {
  if (phase_ == Phase::waiting) return;
  phase_ = Phase::waiting;
  bits_.clear();
  archive_.save();
  (void)archive_.write_csvs();  // the tables as of this session, in case the tool is killed
}

void DownlinkSession::on_beacon(uint64_t t_us, std::vector<Json>& out) {
  // A beacon means the satellite is not (or no longer) in downlink mode.
  if (phase_ != Phase::waiting) {
    Json j{{"type", "session_end"}, {"t_us", t_us}, {"session", sessions_.back().session}};
    log(j);
    close_session();
  }
  if (complete() || static_cast<double>(t_us) < cfg_.after_s * 1e6) return;
  if (sessions_.size() >= cfg_.max_sessions) return;
  // Ask for what is still missing: from the first gap to the target.
  const uint32_t last = target_ ? *target_ : 0xFFFFFFFFu;
  const auto gaps = archive_.coverage().missing(cfg_.seq_first, last);
  comms::DownlinkRequest q;
  q.types = cfg_.types;
  q.seq_first = gaps.empty() ? cfg_.seq_first : gaps.front().first;
  q.seq_last = last;
  q.t_first_s = cfg_.t_first_s;
  q.t_last_s = cfg_.t_last_s;
  CommandRequest cmd;
  cmd.command_id = static_cast<uint8_t>(comms::CommandId::downlink_start);
  cmd.args.resize(comms::kDownlinkRequestSize);
  comms::encode_downlink_request(q, cmd.args.data());
  cmd.text = "downlink-start " + std::to_string(q.seq_first) + ".." + std::to_string(q.seq_last);
  SignedFrame f;
  try {
    f = sign_command(cfg_.satellite_id, cmd, cfg_.key, cfg_.seq_file);
  } catch (const std::exception& e) {
    ++errors_;
    err_ << "downlink: cannot sign downlink_start: " << e.what() << "\n";
    return;
  }
  DownlinkSessionRecord s;
  s.session = f.sequence;
  s.start_us = t_us;
  sessions_.push_back(s);
  phase_ = Phase::starting;
  out.push_back({{"type", "tx"}, {"hex", to_hex(f.bytes)}, {"delay_ms", 0}, {"id", next_tx_id_++}});
  log({{"type", "start"},
       {"t_us", t_us},
       {"session", f.sequence},
       {"seq_first", q.seq_first},
       {"seq_last", q.seq_last},
       {"types", q.types}});
}

void DownlinkSession::on_reply(const Json& d, uint64_t t_us) {
  if (phase_ == Phase::waiting || sessions_.empty()) return;
  DownlinkSessionRecord& s = sessions_.back();
  if (d.value("sequence", 0u) != s.session ||
      d.value("command_id", 0u) != static_cast<unsigned>(comms::CommandId::downlink_start))
    return;
  if (d.value("result", 1u) != static_cast<unsigned>(comms::AckResult::executed)) {
    s.refused = true;
    log({{"type", "refused"}, {"t_us", t_us}, {"session", s.session}});
    err_ << "downlink: " << sat_hex(cfg_.satellite_id) << " refused downlink_start (session " << s.session
         << "): not in nominal mode, or no log\n";
    phase_ = Phase::waiting;
    return;
  }
  s.accepted = true;
  phase_ = Phase::active;
  const Bytes data = parse_hex(d.value("data", std::string()));
  if (data.size() >= 4 && !target_) {
    const uint32_t newest = (uint32_t(data[0]) << 24) | (uint32_t(data[1]) << 16) | (uint32_t(data[2]) << 8) | data[3];
    target_ = newest;
  }
  log({{"type", "accepted"}, {"t_us", t_us}, {"session", s.session}, {"target_last", target_ ? *target_ : 0}});
}

void DownlinkSession::send_ack(uint16_t burst, uint64_t t_us, std::vector<Json>& out) {
  DownlinkSessionRecord& s = sessions_.back();
  const comms::DownlinkAck a{cfg_.satellite_id, s.session, burst, bits_[burst], 0};
  uint8_t frame[comms::kDownlinkAckSize];
  if (!comms::encode_downlink_ack(a, comms::KeyRef{ack_key_, sizeof(ack_key_)}, frame, sizeof(frame)).ok()) {
    ++errors_;
    return;
  }
  ++s.acks;
  out.push_back({{"type", "tx"},
                 {"hex", to_hex(frame, sizeof(frame))},
                 {"delay_ms", cfg_.ack_delay_ms},
                 {"id", next_tx_id_++}});
  archive_.save();
  (void)t_us;
}

void DownlinkSession::on_data(const Bytes& b, uint64_t t_us, std::vector<Json>& out) {
  const Result<comms::DownlinkDataHeader> hr = comms::decode_downlink_data_header(b.data(), b.size());
  if (!hr.ok() || sessions_.empty() || phase_ == Phase::waiting || hr.value().session != sessions_.back().session) {
    ++stale_packets_;  // another session's, or not ours to acknowledge
    return;
  }
  const comms::DownlinkDataHeader& h = hr.value();
  DownlinkSessionRecord& s = sessions_.back();
  if (phase_ == Phase::starting) {  // the reply was lost, the data says it started
    phase_ = Phase::active;
    s.accepted = true;
  }
  ++s.packets;
  if (!any_data_ || t_us - last_data_us_ > kPassGapUs) ++passes_;
  any_data_ = true;
  last_data_us_ = t_us;
  if (s.first_data_us == 0) s.first_data_us = t_us;
  s.last_data_us = t_us;

  // Every record whole and CRC-good, or the packet counts as not received
  // (not acknowledged: the satellite sends it again).
  std::vector<Bytes> recs;
  bool good = true;
  size_t at = comms::kDownlinkDataHeaderSize;
  while (at < b.size()) {
    flight_log::RecordHeader rh;
    const uint8_t* payload = nullptr;
    if (!flight_log::decode_record(b.data() + at, b.size() - at, rh, &payload) || rh.seq < h.covers_from ||
        rh.seq > h.covers_to) {
      good = false;
      break;
    }
    recs.emplace_back(b.begin() + static_cast<long>(at), b.begin() + static_cast<long>(at + rh.size()));
    at += rh.size();
  }
  if (good) {
    for (const Bytes& r : recs) {
      const size_t before = archive_.records().size();
      if (!archive_.add_record(r)) {
        good = false;  // same sequence, other bytes: keep what we had, say so
        continue;
      }
      if (archive_.records().size() > before) {
        ++s.new_records;
        s.new_bytes += static_cast<uint32_t>(r.size());
      }
    }
    if (good) {
      archive_.add_coverage(h.covers_from, h.covers_to);
      // The reply (which carries the newest sequence) was lost: the end of
      // the range says where "everything" ends just as well.
      if (!target_ && (h.flags & comms::kDownlinkFlagEnd)) target_ = h.covers_to;
      bits_[h.burst] = static_cast<uint16_t>(bits_[h.burst] | (1u << h.index));
    }
  }
  if (!good) ++s.bad_packets;
  if (h.index + 1 == h.count) send_ack(h.burst, t_us, out);
}

void DownlinkSession::on_poll(const Bytes& b, uint64_t t_us, std::vector<Json>& out) {
  const Result<comms::DownlinkPoll> p = comms::decode_downlink_poll(b.data(), b.size());
  if (!p.ok() || sessions_.empty() || phase_ == Phase::waiting || p.value().session != sessions_.back().session)
    return;
  if (phase_ == Phase::starting) {
    phase_ = Phase::active;
    sessions_.back().accepted = true;
  }
  ++sessions_.back().polls;
  send_ack(p.value().burst, t_us, out);
}

std::vector<Json> DownlinkSession::handle(const Json& msg) {
  std::vector<Json> out;
  if (!msg.is_object() || !msg.contains("type") || !msg["type"].is_string())
    throw IoError("protocol: a message without \"type\"");
  const std::string type = msg["type"].get<std::string>();
  const Json done = {{"type", "done"}};
  const auto t_it = msg.find("t_us");
  const uint64_t t = t_it != msg.end() && is_json_time(*t_it) ? t_it->get<uint64_t>() : 0;
  if (type == "rx") {
    if (msg.value("crc_ok", false)) {
      Bytes b;
      try {
        b = parse_hex(msg.value("hex", std::string()));
      } catch (const InputError&) {
        b.clear();
      }
      if (b.size() >= 2 && b[0] == cfg_.satellite_id && b[1] == comms::kDownlinkData) {
        on_data(b, t, out);
      } else if (b.size() >= 2 && b[0] == cfg_.satellite_id && b[1] == comms::kDownlinkPoll) {
        on_poll(b, t, out);
      } else {
        const Json d = decode_packet(b, &cfg_.key);
        const std::string kind = d.value("kind", std::string());
        if (kind == "beacon" && d.value("check_ok", false) &&
            d.value("satellite_id", 0u) == cfg_.satellite_id)
          on_beacon(t, out);
        else if (kind == "reply" && d.value("satellite_id", 0u) == cfg_.satellite_id)
          on_reply(d, t);
      }
    }
    out.push_back(done);
  } else if (type == "hello" || type == "sent" || type == "tick") {
    out.push_back(done);
  } else if (type == "refused") {
    ++errors_;
    err_ << "downlink: the station refused a frame (" << msg.value("reason", std::string("?")) << ")\n";
  } else if (type == "end") {
    end_us_ = t;
    close_session();
    write_outputs();
    finished_ = true;
  }
  return out;
}

Json DownlinkSession::summary_json() const {
  Json j;
  j["satellite_id"] = cfg_.satellite_id;
  j["types"] = cfg_.types;
  j["seq_first"] = cfg_.seq_first;
  if (target_) j["seq_last"] = *target_;
  j["complete"] = complete();
  Json missing = Json::array();
  if (target_)
    for (const auto& [a, b] : archive_.coverage().missing(cfg_.seq_first, *target_)) missing.push_back({a, b});
  j["missing"] = missing;
  j["records"] = archive_.records().size();
  std::map<std::string, size_t> per_type;
  uint64_t bytes = 0;
  for (const auto& [seq, r] : archive_.records()) {
    ++per_type[record_type_name(static_cast<uint8_t>(r[0] & 0x0F))];
    bytes += r.size();
  }
  for (const auto& [name, n] : per_type) j["records_by_type"][name] = n;
  j["record_bytes"] = bytes;
  uint64_t session_us = 0, session_bytes = 0, packets = 0, bad = 0;
  Json ss = Json::array();
  for (const DownlinkSessionRecord& s : sessions_) {
    const uint64_t dur = s.last_data_us > s.first_data_us ? s.last_data_us - s.first_data_us : 0;
    session_us += dur;
    session_bytes += s.new_bytes;
    packets += s.packets;
    bad += s.bad_packets;
    ss.push_back({{"session", s.session},
                  {"start_s", static_cast<double>(s.start_us) / 1e6},
                  {"accepted", s.accepted},
                  {"refused", s.refused},
                  {"packets", s.packets},
                  {"bad_packets", s.bad_packets},
                  {"new_records", s.new_records},
                  {"new_bytes", s.new_bytes},
                  {"acks", s.acks},
                  {"polls", s.polls},
                  {"data_s", static_cast<double>(dur) / 1e6}});
  }
  j["sessions"] = ss;
  j["passes"] = passes_;
  j["packets"] = packets;
  j["bad_packets"] = bad;
  j["stale_packets"] = stale_packets_;
  j["conflicts"] = archive_.conflicts();
  // New record bytes per second of session (first to last data packet): the
  // user's throughput, after headers, resends, acks and polls.
  j["throughput_bps"] = session_us ? static_cast<double>(session_bytes) * 8e6 / static_cast<double>(session_us) : 0.0;
  return j;
}

void DownlinkSession::write_outputs() {
  archive_.save();
  (void)archive_.write_csvs();
  std::ofstream out(archive_.dir() + "/summary.json", std::ios::trunc);
  out << summary_json().dump(2) << "\n";
  if (!out) throw IoError(archive_.dir() + "/summary.json: write failed");
}

std::string DownlinkSession::summary() const {
  const Json j = summary_json();
  char rate[64];
  std::snprintf(rate, sizeof(rate), "%.1f kbit/s", j["throughput_bps"].get<double>() / 1000.0);
  std::string s = "downlink " + sat_hex(cfg_.satellite_id) + ": ";
  if (!target_ && !any_data_)
    return s + "no session was accepted; nothing received (" + std::to_string(sessions_.size()) +
           " downlink_start sent)";
  s += complete() ? "COMPLETE" : "PARTIAL";
  s += " seq " + std::to_string(cfg_.seq_first) + ".." + (target_ ? std::to_string(*target_) : "?") + ": " +
       std::to_string(archive_.records().size()) + " records, " + std::to_string(j["record_bytes"].get<uint64_t>()) +
       " bytes, in " + std::to_string(passes_) + " pass(es), " + std::to_string(sessions_.size()) + " session(s), " +
       rate;
  if (!target_)
    s += "; the range's last sequence is unknown (no reply to downlink_start and no end of range heard)";
  else if (!complete())
    s += "; missing seq " + ranges_text(archive_.coverage().missing(cfg_.seq_first, *target_));
  if (archive_.conflicts()) s += "; " + std::to_string(archive_.conflicts()) + " conflicting records refused";
  return s + "; archive " + archive_.dir();
}

}  // namespace swarmsat::ground
