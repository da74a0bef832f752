#include "firmware/drivers/gps/gps_driver.hpp"

namespace swarmsat::drivers {

const char* to_string(GpsCommandState s) {
  switch (s) {
    case GpsCommandState::idle: return "idle";
    case GpsCommandState::pending: return "pending";
    case GpsCommandState::acked: return "acked";
    case GpsCommandState::nacked: return "nacked";
    case GpsCommandState::timed_out: return "timed_out";
  }
  return "unknown";
}

Status GpsDriver::power_on(uint64_t now_us) {
  if (!power_) return Status::not_supported;
  const Status s = power_->configure(hal::PinMode::output, hal::Edge::none);
  if (s != Status::ok) return s;
  power_->write(true);
  if (!on_) {
    on_ = true;
    ready_at_us_ = now_us + cfg_.warmup_us;
    ++counters_.power_ons;
  }
  return Status::ok;
}

Status GpsDriver::power_off() {
  if (!power_) return Status::not_supported;
  power_->write(false);
  if (on_) {
    on_ = false;
    ++counters_.power_offs;
    parser_.finish();  // a frame cut by the power loss is counted, an NMEA epoch closed
    parser_.reset();
    if (cmd_state_ == GpsCommandState::pending) {
      cmd_state_ = GpsCommandState::timed_out;
      ++counters_.ack_timeouts;
    }
  }
  return Status::ok;
}

uint32_t GpsDriver::poll(uint64_t now_us) {
  new_fixes_ = 0;
  uint8_t buf[64];
  uint32_t left = cfg_.max_bytes_per_poll;
  while (left > 0) {
    const size_t want = left < sizeof(buf) ? left : sizeof(buf);
    const size_t n = uart_.read(buf, want);
    if (n == 0) break;
    left -= static_cast<uint32_t>(n);
    if (!powered()) {
      counters_.bytes_while_off += n;  // noise from an unpowered line
      continue;
    }
    parser_.feed(buf, n);
    if (n < want) break;  // drained
  }
  if (left == 0) ++counters_.poll_limit_hits;
  if (cmd_state_ == GpsCommandState::pending && now_us >= cmd_deadline_us_) {
    cmd_state_ = GpsCommandState::timed_out;
    ++counters_.ack_timeouts;
  }
  return new_fixes_;
}

void GpsDriver::on_fix(const GpsFix& fix) {
  ++new_fixes_;
  if (listener_) listener_->on_fix(fix);
}

void GpsDriver::on_reply(uint8_t msg_id, bool ack) {
  if (cmd_state_ == GpsCommandState::pending && msg_id == cmd_id_) {
    cmd_state_ = ack ? GpsCommandState::acked : GpsCommandState::nacked;
    ++(ack ? counters_.acks : counters_.nacks);
  } else {
    ++counters_.stray_replies;
  }
  if (listener_) listener_->on_reply(msg_id, ack);
}

Status GpsDriver::send_command(const uint8_t* payload, size_t len, uint64_t now_us) {
  if (len == 0 || len > skytraq::kMaxCommand) {
    ++counters_.bad_commands;
    return Status::invalid_argument;
  }
  if (cmd_state_ == GpsCommandState::pending || !powered() || warming_up(now_us)) {
    ++counters_.busy_refusals;
    return Status::busy;
  }
  const size_t n = skytraq::encode_frame(payload, len, tx_, sizeof(tx_));
  if (n == 0) {
    ++counters_.bad_commands;
    return Status::invalid_argument;
  }
  const Status s = uart_.write(tx_, n);
  if (s != Status::ok) {
    ++counters_.write_errors;
    return s;
  }
  ++counters_.commands_sent;
  cmd_id_ = payload[0];
  cmd_state_ = GpsCommandState::pending;
  cmd_deadline_us_ = now_us + cfg_.ack_timeout_us;
  return Status::ok;
}

Status GpsDriver::send_built(size_t len, uint64_t now_us) {
  if (len == 0) {
    ++counters_.bad_commands;
    return Status::invalid_argument;
  }
  return send_command(cmd_, len, now_us);
}

Status GpsDriver::set_message_type(skytraq::MessageType type, skytraq::Attribute attr, uint64_t now_us) {
  return send_built(skytraq::configure_message_type(type, attr, cmd_), now_us);
}

Status GpsDriver::set_update_rate(uint8_t hz, skytraq::Attribute attr, uint64_t now_us) {
  return send_built(skytraq::configure_update_rate(hz, attr, cmd_), now_us);
}

Status GpsDriver::set_power_mode(skytraq::PowerMode mode, skytraq::Attribute attr, uint64_t now_us) {
  return send_built(skytraq::configure_power_mode(mode, attr, cmd_), now_us);
}

Status GpsDriver::set_nmea_intervals(const skytraq::NmeaIntervals& iv, skytraq::Attribute attr,
                                     uint64_t now_us) {
  return send_built(skytraq::configure_nmea(iv, attr, cmd_), now_us);
}

}  // namespace swarmsat::drivers
