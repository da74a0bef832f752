#include "firmware/tasks/dosimeter_task.hpp"

namespace swarmsat::tasks {

using drivers::Ads122c04Setup;
namespace reg = drivers::ads122c04;

comms::RadiationSummary radiation_summary_of(const DosimeterReading& r) {
  comms::RadiationSummary s;
  s.dosimeter1_v = r.radfet_valid[0] ? r.radfet_v[0] : 0.0;
  s.dosimeter2_v = r.radfet_valid[1] ? r.radfet_v[1] : 0.0;
  s.temperature_c = r.temperature_valid ? r.temperature_c : -1000.0;  // clamps to raw 0
  return s;
}

Ads122c04Setup DosimeterTask::setup_for(uint8_t channel) {
  // Both IDACs feed their sensor through both dosimeter conversions (one
  // settling), and are off for the temperature, so the sensors are unbiased
  // between readings.
  switch (channel) {
    case 0:
      return Ads122c04Setup::single_ended(reg::Mux::ain0_avss, reg::Vref::external, reg::Idac::ua10,
                                          reg::IdacPin::ain0, reg::IdacPin::ain1);
    case 1:
      return Ads122c04Setup::single_ended(reg::Mux::ain1_avss, reg::Vref::external, reg::Idac::ua10,
                                          reg::IdacPin::ain0, reg::IdacPin::ain1);
    default:
      return Ads122c04Setup::temperature();
  }
}

void DosimeterTask::store(int32_t code) {
  if (channel_ < kRadfetCount) {
    pending_.radfet_code[channel_] = code;
    // Single ended against AVSS: an open sensor drives the IDAC to its
    // compliance and the code to full scale; a short reads about zero.
    if (code <= 0 || code >= 0x7FFFFF) {
      ++stats_.out_of_range;
      return;
    }
    const Ads122c04Setup s = setup_for(channel_);
    pending_.radfet_v[channel_] = drivers::ads122c04_volts(code, cfg_.reference_v, s.gain());
    pending_.radfet_valid[channel_] = true;
    return;
  }
  pending_.temperature_code = code;
  pending_.temperature_c = drivers::ads122c04_temperature_c(code);
  pending_.temperature_valid = true;
}

void DosimeterTask::publish() {
  for (uint8_t i = 0; i < kRadfetCount; ++i)
    if (pending_.radfet_valid[i])
      pending_.dose_gy[i] = dose_gy(cfg_.radfet[i], pending_.radfet_v[i],
                                    pending_.temperature_valid ? pending_.temperature_c
                                                               : cfg_.radfet[i].t_ref_c);
  ++stats_.readings;
  pending_.sequence = stats_.readings;
  latest_ = pending_;
  state_ = State::idle;
  if (sink_) sink_->on_dosimeter_reading(latest_);
}

void DosimeterTask::fail(Status s, uint64_t now_us) {
  ++stats_.failed_readings;
  stats_.last_status = static_cast<uint32_t>(s);
  reading_failed_ = true;
  chip_ready_ = false;
  if (!failing_) {
    failing_ = true;
    LineWriter<120> w;
    w.str("DOSIMETER").kv("node", node_).kv("event", "fail").kv("status", to_string(s));
    w.kv("channel", channel_).kv("t_ms", now_us / 1000);
    console_.line(w);
  }
  channel_ = kChannels;  // the rest of this reading is abandoned
}

void DosimeterTask::finish(uint64_t now_us) {
  if (failing_ && !reading_failed_) {
    failing_ = false;
    LineWriter<96> w;
    w.str("DOSIMETER").kv("node", node_).kv("event", "recovered").kv("t_ms", now_us / 1000);
    console_.line(w);
  }
  publish();
}

// Starts the conversion of channel_ or, past the last channel, finishes.
void DosimeterTask::start_channels(uint64_t now_us) {
  if (channel_ < kChannels) {
    const Status s = adc_.start(setup_for(channel_), now_us);
    if (s == Status::ok) {
      state_ = State::converting;
      const uint64_t due = adc_.ready_at_us();
      sched_.wait_event(id_, 0, due > now_us ? static_cast<uint32_t>(due - now_us) : 1);
      return;
    }
    fail(s, now_us);
  }
  finish(now_us);
}

// A reading the guard does not let onto the bus: failed at once, published
// with no valid channel (the sink and the beacon see the cadence go on).
void DosimeterTask::skip(uint64_t now_us) {
  ++stats_.failed_readings;
  ++stats_.skipped_readings;
  reading_failed_ = true;
  chip_ready_ = false;
  channel_ = kChannels;
  finish(now_us);
}

void DosimeterTask::sync_guard(uint64_t now_us) {
  if (!guard_) return;
  stats_.i2c = guard_->stats();
  if (stats_.i2c.isolations == isolations_heard_) return;
  isolations_heard_ = stats_.i2c.isolations;
  LineWriter<120> w;
  w.str("DOSIMETER").kv("node", node_).kv("event", "isolated");
  w.kv("failures", stats_.i2c.consecutive_failures).kv("t_ms", now_us / 1000);
  console_.line(w);
}

void DosimeterTask::run(const core::RunContext& ctx) {
  step(ctx);
  sync_guard(ctx.now_us);
}

void DosimeterTask::step(const core::RunContext& ctx) {
  if (state_ == State::idle) {
    if (ctx.reason != core::Wake::periodic) return;
    pending_ = DosimeterReading{};
    pending_.t_us = ctx.now_us;
    channel_ = 0;
    reading_failed_ = false;
    if (guard_ && !guard_->admit()) {
      skip(ctx.now_us);
      return;
    }
    if (!chip_ready_) {
      const Status s = adc_.reset();
      if (s != Status::ok) {
        fail(s, ctx.now_us);
        finish(ctx.now_us);
        return;
      }
      chip_ready_ = true;
    }
    start_channels(ctx.now_us);
    return;
  }

  // Converting. A grid slot that falls inside a reading is skipped; the wait
  // for the conversion stays armed.
  if (ctx.reason == core::Wake::periodic) return;
  const Result<int32_t> r = adc_.collect(ctx.now_us);
  if (r.status() == Status::busy) {
    const uint64_t due = ctx.now_us < adc_.ready_at_us() ? adc_.ready_at_us()
                                                         : ctx.now_us + adc_.retry_us();
    const uint64_t until = due < adc_.deadline_us() ? due : adc_.deadline_us();
    sched_.wait_event(id_, 0, until > ctx.now_us ? static_cast<uint32_t>(until - ctx.now_us) : 1);
    return;
  }
  if (r.ok()) {
    store(r.value());
    ++channel_;
  } else {
    fail(r.status(), ctx.now_us);
  }
  start_channels(ctx.now_us);
}

}  // namespace swarmsat::tasks
