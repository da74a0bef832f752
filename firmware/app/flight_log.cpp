#include "firmware/app/flight_log.hpp"

#include <cmath>

namespace swarmsat::app {
namespace {

uint16_t sat_u16(double v) { return v <= 0 ? 0 : v >= 65535 ? 65535 : static_cast<uint16_t>(v + 0.5); }
int16_t sat_i16(double v) {
  return v <= -32768 ? -32768 : v >= 32767 ? 32767 : static_cast<int16_t>(std::lround(v));
}

}  // namespace

Status FlightLog::start(hal::ResetCause cause) {
  ready_ = false;
  const Status s = nor_.init();
  if (s != Status::ok) return s;
  const bool flash_lost_power = cause == hal::ResetCause::power_on || cause == hal::ResetCause::brown_out ||
                                cause == hal::ResetCause::unknown;
  const Status m = store_.mount(flash_lost_power ? flight_log::MountMode::fresh_sector
                                                 : flight_log::MountMode::resume_if_clean);
  ready_ = m == Status::ok;
  return m;
}

void FlightLog::on_nav_state(const flight_log::NavStateRecord& r, uint64_t now_us) {
  uint8_t p[flight_log::kNavStateSize];
  flight_log::encode_nav_state(r, p);
  append(flight_log::RecordType::nav_state, now_us, p, sizeof(p));
}

void FlightLog::append(flight_log::RecordType type, uint64_t now_us, const uint8_t* payload, size_t len) {
  if (!ready_) return;
  const Result<uint32_t> r = store_.append(type, now_us / 1000, payload, len);
  if (r.ok())
    ++counters_.records;
  else
    ++counters_.failures;
}

void FlightLog::on_dosimeter_reading(const tasks::DosimeterReading& r) {
  for (size_t ch = 0; ch < tasks::kRadfetCount; ++ch) {
    flight_log::DosimeterSample d;
    d.channel = static_cast<uint8_t>(ch);
    d.flags = r.radfet_valid[ch] ? 0 : flight_log::kDoseAdcError;
    d.raw_mv = r.radfet_valid[ch] ? sat_u16(r.radfet_v[ch] * 1000.0) : 0;
    const double ugy = r.dose_gy[ch] * 1e6;
    d.dose_ugy = ugy <= 0 ? 0 : ugy >= 4294967295.0 ? 0xFFFFFFFFu : static_cast<uint32_t>(ugy);
    d.sensor_temp_cc = r.temperature_valid ? sat_i16(r.temperature_c * 100.0) : 0;
    uint8_t buf[flight_log::kDosimeterSampleSize];
    flight_log::encode_dosimeter_sample(d, buf);
    append(flight_log::RecordType::dosimeter, r.t_us, buf, sizeof buf);
  }
}

void FlightLog::log_power(uint64_t now_us, const Telemetry& tlm, Mode mode, bool charging) {
  flight_log::PowerSample p;
  p.battery_mv = sat_u16(tlm.battery_mv);
  p.solar_ma = sat_u16(tlm.solar_ma);
  p.mode = static_cast<uint8_t>(mode);
  p.flags = charging ? flight_log::kPowerCharging : 0;
  uint8_t buf[flight_log::kPowerSampleSize];
  flight_log::encode_power_sample(p, buf);
  append(flight_log::RecordType::power_sample, now_us, buf, sizeof buf);
}

void FlightLog::log_event(uint64_t now_us, uint16_t code, uint32_t arg0, uint32_t arg1, const char* text) {
  flight_log::EventRecord e;
  e.code = code;
  e.arg0 = arg0;
  e.arg1 = arg1;
  while (text && text[e.text_len] && e.text_len < flight_log::kMaxEventText) {
    e.text[e.text_len] = text[e.text_len];
    ++e.text_len;
  }
  uint8_t buf[flight_log::kEventFixedSize + flight_log::kMaxEventText];
  const size_t n = flight_log::encode_event(e, buf, sizeof buf);
  if (n) append(flight_log::RecordType::event, now_us, buf, n);
}

}  // namespace swarmsat::app
