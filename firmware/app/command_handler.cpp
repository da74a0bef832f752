#include "firmware/app/command_handler.hpp"

#include "firmware/core/endian.hpp"

namespace swarmsat::app {

comms::TelemetrySnapshot CommandHandler::snapshot(uint64_t now_us) const {
  comms::TelemetrySnapshot s;
  plant_.fill_snapshot(s);
  s.format = comms::kTelemetrySnapshotFormat;
  s.uptime_ms = now_us / 1000;
  s.commands_accepted = auth_.accepted();
  for (size_t i = 0; i < comms::kRejectReasonCount; ++i)
    s.rejections[i] = comms::saturate_u16(auth_.rejections().by_reason[i]);
  s.time_offset_ms = time_offset_ms_;
  return s;
}

void CommandHandler::act(const comms::CommandFrame& f, uint64_t now_us, comms::AckResult& result,
                         uint8_t* data, size_t& data_len) {
  using comms::AckResult;
  using comms::HandlerKind;
  result = AckResult::executed;
  data_len = 0;
  // The authenticator accepted it, so the command exists and its arguments
  // are within bounds.
  const comms::CommandSpec* spec = comms::find_command(f.command_id);
  if (spec == nullptr) {
    result = AckResult::refused;
    return;
  }
  // Any accepted command but a confirm breaks an armed reboot (the confirm's
  // own sequence check says the same; this makes it explicit).
  if (spec->handler != HandlerKind::reboot_confirm) arming_.disarm();

  switch (spec->handler) {
    case HandlerKind::ping: break;

    case HandlerKind::set_mode:
      if (plant_.request_mode(static_cast<Mode>(f.args[0]), ModeReason::ground_command) !=
          Status::ok)
        result = AckResult::refused;  // the mode table forbids it from here
      break;

    case HandlerKind::set_parameter: {
      const comms::SetParameterArgs p = comms::decode_set_parameter(f.args);
      if (plant_.set_parameter(static_cast<comms::ParamId>(p.param_id), p.value) != Status::ok)
        result = AckResult::refused;
      break;
    }

    case HandlerKind::time_sync: {
      const uint64_t unix_ms = comms::decode_time_sync(f.args);  // bounded: < 2^42
      time_offset_ms_ = static_cast<int64_t>(unix_ms) - static_cast<int64_t>(now_us / 1000);
      time_synced_ = true;
      break;
    }

    case HandlerKind::telemetry_snapshot: {
      const uint8_t selector = f.arg_len ? f.args[0] : comms::kSnapshotSelectorFull;
      if (selector != comms::kSnapshotSelectorFull) {
        result = AckResult::refused;  // 1..3: reserved layouts
        break;
      }
      if (comms::encode_snapshot(snapshot(now_us), data, comms::kReplyMaxData) == Status::ok)
        data_len = comms::kTelemetrySnapshotSize;
      else
        result = AckResult::refused;
      break;
    }

    case HandlerKind::downlink_start: {
      const Result<uint32_t> newest =
          plant_.start_downlink(comms::decode_downlink_request(f.args), f.sequence, now_us);
      if (!newest.ok()) {
        result = AckResult::refused;  // no log, or not from this mode
        break;
      }
      store_be32(data, newest.value());  // the ground's target for "everything"
      data_len = 4;
      break;
    }

    case HandlerKind::set_range_calibration:
      if (plant_.set_range_calibration(comms::decode_range_calibration(f.args)) != Status::ok)
        result = AckResult::refused;
      break;

    case HandlerKind::reboot_arm:
      arming_.arm(f.sequence, now_us);
      result = AckResult::armed;
      break;

    case HandlerKind::reboot_confirm:
      if (arming_.confirm(f.sequence, now_us)) {
        reset_pending_ = true;  // after the reply has left
      } else {
        result = AckResult::refused;  // not armed, too late, or not arm + 1
      }
      break;
  }
}

size_t CommandHandler::on_uplink(const uint8_t* data, size_t len, float rssi_dbm, uint64_t now_us,
                                 uint8_t* reply, size_t reply_cap) {
  (void)rssi_dbm;  // the beacon task keeps the last one for telemetry
  const comms::Verdict v = auth_.check(data, len);
  if (!v.accepted) return 0;  // counted; an attacker learns nothing

  comms::AckResult result = comms::AckResult::executed;
  uint8_t out_data[comms::kReplyMaxData];
  size_t out_len = 0;
  act(v.frame, now_us, result, out_data, out_len);

  const comms::AckFrame ack{auth_.satellite_id(), v.frame.command_id, v.frame.sequence,
                            static_cast<uint8_t>(result)};
  const Result<size_t> n = comms::encode_reply(ack, out_data, out_len, key_, reply, reply_cap);
  if (!n.ok()) {
    // No reply will go out, so the beacon task will not call on_reply_done:
    // a confirmed reboot happens now rather than never.
    on_reply_done(false, now_us);
    return 0;
  }
  ++stats_.replies;
  return n.value();
}

void CommandHandler::on_reply_done(bool sent, uint64_t now_us) {
  (void)now_us;
  if (!sent) ++stats_.replies_unsent;
  if (!reset_pending_) return;
  // Reboot whether or not the reply made it: the confirm was accepted, and
  // a pending reset must not outlive this window.
  reset_pending_ = false;
  ++stats_.commanded_resets;
  plant_.commanded_reset();
}

nav::RangeFit range_fit_of(const comms::RangeCalibrationArgs& a) {
  nav::RangeFit f;
  f.a = 1.0 + static_cast<double>(a.scale_error_ppb) * 1e-9;
  f.b = static_cast<double>(a.offset_mm) * 1e-3;
  const double sa = static_cast<double>(a.sigma_scale_ppb) * 1e-9, sb = static_cast<double>(a.sigma_offset_mm) * 1e-3;
  f.var_a = sa * sa;
  f.var_b = sb * sb;
  f.cov_ab = 0;
  return f;
}

}  // namespace swarmsat::app
