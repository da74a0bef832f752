#include "firmware/tasks/downlink_task.hpp"

#include "firmware/core/endian.hpp"
#include "firmware/core/line_writer.hpp"
#include "firmware/log/log_record.hpp"

namespace swarmsat::tasks {
namespace {

// next() calls (each looks at up to its scan budget of records) one packet
// may spend before it goes out with what it has.
constexpr uint32_t kScanCallsPerPacket = 8;

uint64_t last_ms_of(uint32_t s) { return s == 0xFFFFFFFFu ? ~uint64_t{0} : uint64_t{s} * 1000 + 999; }

}  // namespace

Status DownlinkTask::start(const comms::DownlinkRequest& req, uint32_t session, uint64_t now_us) {
  if (!can_start() || !comms::downlink_request_valid(req)) return Status::invalid_argument;
  if (active_) ++stats_.sessions_aborted;  // replaced by the new request
  flight_log::LogFilter f;
  f.types = req.types;
  f.seq_min = req.seq_first;
  f.seq_max = req.seq_last;
  f.t_min_ms = uint64_t{req.t_first_s} * 1000;
  f.t_max_ms = last_ms_of(req.t_last_s);
  cursor_ = flight_log::LogCursor(f);
  req_ = req;
  session_ = session;
  active_ = true;
  fresh_ = true;
  has_pending_ = false;
  end_built_ = false;
  covers_from_ = req.seq_first;
  next_order_ = 0;
  started_us_ = now_us;
  burst_ = 0;
  burst_len_ = 0;
  burst_pos_ = 0;
  polls_ = 0;
  for (Slot& s : slots_) s.used = false;
  ++stats_.sessions;
  // From our own ack slot the reply to this command goes out first and the
  // new session follows it; otherwise start from a clean state.
  if (!in_sink_) {
    state_ = State::idle;
    sched_.cancel_wait(id_);
  }
  report("start", now_us);
  return Status::ok;
}

void DownlinkTask::abort() {
  if (active_) {
    ++stats_.sessions_aborted;
    report("aborted", 0);
  }
  active_ = false;
  release_radio();
  state_ = State::idle;
}

void DownlinkTask::report(const char* what, uint64_t now_us) {
  LineWriter<160> w;
  w.str("DOWNLINK").kv("event", what).kv("session", session_).kv("burst", burst_);
  w.kv("packets", stats_.packets_sent).kv("resent", stats_.packets_resent);
  w.kv("records", stats_.records_sent).kv("t_ms", now_us / 1000);
  console_.line(w);
}

bool DownlinkTask::take_radio() {
  if (radio_taken_) return true;
  if (beacon_ != nullptr && !beacon_->radio_idle()) return false;  // its window or reply
  const Status s = radio_.state() == drivers::Sx1276State::off ? radio_.init(cfg_.radio)
                                                               : radio_.configure(cfg_.radio);
  if (s != Status::ok) {
    ++stats_.tx_failures;
    return false;
  }
  radio_taken_ = true;
  return true;
}

void DownlinkTask::release_radio() {
  if (radio_taken_) (void)radio_.standby();
  radio_taken_ = false;
  sched_.cancel_wait(id_);
}

bool DownlinkTask::all_acked() const {
  for (const Slot& s : slots_)
    if (s.used) return false;
  return true;
}

void DownlinkTask::finish(app::ModeReason why, uint64_t now_us) {
  report(app::to_string(why), now_us);
  active_ = false;
  release_radio();
  state_ = State::idle;
  if (modes_.mode() == app::Mode::downlink) (void)modes_.request_mode(app::Mode::nominal, why);
}

bool DownlinkTask::build_packet(Slot& s) {
  size_t n = comms::kDownlinkDataHeaderSize;
  uint32_t last = 0;
  bool any = false;
  bool end = false;
  for (uint32_t calls = 0; calls < kScanCallsPerPacket;) {
    if (!has_pending_) {
      ++calls;
      const Result<bool> r = log_.next(cursor_, pending_);
      if (!r.ok()) {
        if (r.status() == Status::busy) continue;  // scanned past non-matching records
        ++stats_.log_errors;
        break;
      }
      if (!r.value()) {
        end = true;  // nothing more matches (now)
        break;
      }
      has_pending_ = true;
    }
    const flight_log::RecordHeader& h = pending_.header;
    if (n + h.size() > comms::kDownlinkMaxPacket) break;  // the next packet's first
    const size_t w = flight_log::encode_record(h.type, h.seq, h.timestamp_ms, pending_.payload, h.length,
                                               s.bytes + n, comms::kDownlinkMaxPacket - n);
    has_pending_ = false;
    if (w == 0) continue;  // not a record the log could have returned
    n += w;
    last = h.seq;
    any = true;
    ++stats_.records_sent;
    stats_.record_bytes_sent += static_cast<uint32_t>(w);
  }
  if (!any && !end) return false;

  comms::DownlinkDataHeader hdr;
  hdr.satellite_id = satellite_id_;
  hdr.session = session_;
  hdr.flags = end ? comms::kDownlinkFlagEnd : 0;
  hdr.covers_from = covers_from_;
  if (end) {
    // Everything up to the newest record there is now (within the range).
    const uint32_t newest = log_.has_records() ? log_.last_seq() : 0;
    uint32_t to = newest < req_.seq_last ? newest : req_.seq_last;
    if (any && last > to) to = last;
    // An empty end packet after the range's last record claims only what
    // earlier packets already covered (never a sequence past the range).
    if (to < covers_from_) hdr.covers_from = to;
    hdr.covers_to = to;
  } else {
    hdr.covers_to = last;
  }
  hdr.count = 1;  // burst, index and count are written when it is sent
  comms::encode_downlink_data_header(hdr, s.bytes);
  if (hdr.covers_to != 0xFFFFFFFFu) covers_from_ = hdr.covers_to + 1;
  s.len = static_cast<uint8_t>(n);
  s.used = true;
  s.end = end;
  s.order = next_order_++;
  s.sent = 0;
  if (end) end_built_ = true;
  return true;
}

void DownlinkTask::start_burst(uint64_t now_us) {
  fresh_ = false;
  burst_len_ = 0;
  burst_pos_ = 0;
  // What the ground has not acknowledged goes first, in the order it was built.
  for (uint8_t k = 0; k < comms::kDownlinkMaxBurst; ++k) {
    if (!slots_[k].used) continue;
    uint8_t at = burst_len_++;
    while (at > 0 && slots_[burst_slots_[at - 1]].order > slots_[k].order) {
      burst_slots_[at] = burst_slots_[at - 1];
      --at;
    }
    burst_slots_[at] = k;
  }
  const uint8_t limit = cfg_.burst_packets < 1                          ? 1
                        : cfg_.burst_packets > comms::kDownlinkMaxBurst ? comms::kDownlinkMaxBurst
                                                                        : cfg_.burst_packets;
  if (burst_len_ > limit) burst_len_ = limit;
  while (burst_len_ < limit && !end_built_) {
    uint8_t free_slot = comms::kDownlinkMaxBurst;
    for (uint8_t k = 0; k < comms::kDownlinkMaxBurst && free_slot == comms::kDownlinkMaxBurst; ++k)
      if (!slots_[k].used) free_slot = k;
    if (free_slot == comms::kDownlinkMaxBurst || !build_packet(slots_[free_slot])) break;
    burst_slots_[burst_len_++] = free_slot;
  }
  if (burst_len_ == 0) {
    if (end_built_) {
      ++stats_.sessions_done;
      finish(app::ModeReason::downlink_done, now_us);
    } else {
      state_ = State::idle;  // nothing found yet: the next tick scans on
    }
    return;
  }
  ++stats_.bursts;
  send_next(now_us);
}

void DownlinkTask::send_next(uint64_t now_us) {
  while (burst_pos_ < burst_len_) {
    Slot& s = slots_[burst_slots_[burst_pos_]];
    store_be16(s.bytes + 6, burst_);
    s.bytes[8] = burst_pos_;
    s.bytes[9] = burst_len_;
    ++burst_pos_;
    if (radio_.start_tx(s.bytes, s.len).ok()) {
      ++stats_.packets_sent;
      if (s.sent > 0) ++stats_.packets_resent;
      if (s.sent < 0xFF) ++s.sent;
      state_ = State::sending;
      sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_timeout_us());
      return;
    }
    ++stats_.tx_failures;
  }
  listen(now_us, now_us + uint64_t{cfg_.ack_window_ms} * 1000, true);
}

void DownlinkTask::listen(uint64_t now_us, uint64_t until_us, bool restart_rx) {
  listen_until_us_ = until_us;
  if (restart_rx && radio_.start_rx_continuous() != Status::ok) {
    ++stats_.tx_failures;
    ++stats_.sessions_timed_out;
    finish(app::ModeReason::downlink_timeout, now_us);
    return;
  }
  state_ = State::listening;
  sched_.wait_event(id_, radio_.dio0_event(),
                    until_us > now_us ? static_cast<uint32_t>(until_us - now_us) : 1);
}

void DownlinkTask::send_poll(uint64_t now_us) {
  ++polls_;
  ++stats_.polls;
  comms::encode_downlink_poll({satellite_id_, session_, burst_, burst_len_}, poll_);
  if (!radio_.start_tx(poll_, sizeof(poll_)).ok()) {
    ++stats_.tx_failures;
    listen(now_us, now_us + uint64_t{cfg_.ack_window_ms} * 1000, true);
    return;
  }
  state_ = State::polling;
  sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_timeout_us());
}

void DownlinkTask::apply_ack(const comms::DownlinkAck& a, uint64_t now_us) {
  ++stats_.acks;
  polls_ = 0;
  for (uint8_t i = 0; i < burst_len_; ++i)
    if (a.bitmap & (1u << i)) slots_[burst_slots_[i]].used = false;
  if (a.flags & comms::kDownlinkFlagStop) {
    ++stats_.sessions_stopped;
    finish(app::ModeReason::ground_command, now_us);
    return;
  }
  ++burst_;
  start_burst(now_us);
}

bool DownlinkTask::on_packet(uint64_t now_us) {
  uint8_t buf[comms::kDownlinkMaxPacket];
  const Result<drivers::Sx1276Packet> p = radio_.read_packet(buf, sizeof(buf));
  if (!p.ok()) return false;
  const size_t len = p.value().length;
  if (len == comms::kDownlinkAckSize && buf[1] == comms::kDownlinkAck) {
    const Result<comms::DownlinkAck> a = comms::verify_downlink_ack(buf, len, key_);
    if (!a.ok() || a.value().satellite_id != satellite_id_ || a.value().session != session_ ||
        a.value().burst != burst_) {
      ++stats_.bad_acks;  // forged, another satellite's, or an old burst's
      return false;
    }
    apply_ack(a.value(), now_us);
    return true;
  }
  if (comms::is_broadcast_beacon(buf, len) || sink_ == nullptr) return false;
  ++stats_.commands_heard;
  in_sink_ = true;
  const size_t n = sink_->on_uplink(buf, len, p.value().rssi_dbm, now_us, reply_, sizeof(reply_));
  in_sink_ = false;
  if (n == 0) return false;
  if (!radio_.start_tx(reply_, n).ok()) {
    ++stats_.tx_failures;
    sink_->on_reply_done(false, now_us);
    if (active_) listen(now_us, listen_until_us_, true);
    return true;
  }
  state_ = State::replying;
  sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_timeout_us());
  return true;
}

bool DownlinkTask::finish_tx_or_wait(const core::RunContext& ctx, bool& ok) {
  const Status s = radio_.finish_tx();
  if (s == Status::busy) {
    // Woken before TxDone: wait again, bounded by the driver's TX deadline
    // (a periodic wake leaves the armed wait as it is).
    if (ctx.reason != core::Wake::periodic)
      sched_.wait_event(id_, radio_.dio0_event(), radio_.tx_wait_left_us(ctx.now_us));
    return false;
  }
  ok = s == Status::ok;
  if (!ok) ++stats_.tx_failures;
  return true;
}

void DownlinkTask::on_ack_slot(const core::RunContext& ctx) {
  const uint64_t now = ctx.now_us;
  if (ctx.reason == core::Wake::event) {
    if (on_packet(now) || state_ != State::listening) return;
    if (now < listen_until_us_) {  // still in RX continuous: only the wait is re-armed
      sched_.wait_event(id_, radio_.dio0_event(), static_cast<uint32_t>(listen_until_us_ - now));
      return;
    }
  } else if (now < listen_until_us_) {
    return;  // a periodic tick inside the slot: the wait stays armed
  }
  if (polls_ >= cfg_.max_polls) {
    ++stats_.sessions_timed_out;
    finish(app::ModeReason::downlink_timeout, now);
    return;
  }
  send_poll(now);
}

void DownlinkTask::run(const core::RunContext& ctx) {
  const uint64_t now = ctx.now_us;
  const bool in_mode = modes_.mode() == app::Mode::downlink;
  const bool transmitting =
      state_ == State::sending || state_ == State::polling || state_ == State::replying;
  if (!transmitting) {
    if (!active_) {
      // Downlink mode without a session (set_mode downlink): nothing to send.
      if (in_mode && ctx.reason == core::Wake::periodic) {
        release_radio();
        (void)modes_.request_mode(app::Mode::nominal, app::ModeReason::downlink_done);
      }
      return;
    }
    if (!in_mode) {
      abort();
      return;
    }
    if (now - started_us_ > uint64_t{cfg_.session_limit_s} * 1000000) {
      ++stats_.sessions_timed_out;
      finish(app::ModeReason::downlink_timeout, now);
      return;
    }
  }

  bool ok = false;
  switch (state_) {
    case State::idle:
      if (take_radio()) start_burst(now);
      return;

    case State::sending:
      if (!finish_tx_or_wait(ctx, ok)) return;
      if (!active_ || !in_mode) {
        abort();
        return;
      }
      send_next(now);
      return;

    case State::polling:
      if (!finish_tx_or_wait(ctx, ok)) return;
      if (!active_ || !in_mode) {
        abort();
        return;
      }
      listen(now, now + uint64_t{cfg_.ack_window_ms} * 1000, true);
      return;

    case State::replying:
      if (!finish_tx_or_wait(ctx, ok)) return;
      if (sink_ != nullptr) sink_->on_reply_done(ok, now);
      if (!active_ || modes_.mode() != app::Mode::downlink) {
        abort();
        return;
      }
      if (fresh_) {
        start_burst(now);  // a new downlink_start came in our ack slot
      } else {
        listen(now, listen_until_us_, true);
      }
      return;

    case State::listening:
      on_ack_slot(ctx);
      return;
  }
}

}  // namespace swarmsat::tasks
