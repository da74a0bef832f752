#include "ground/gps_replay.hpp"

#include <algorithm>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "firmware/drivers/gps/gps_driver.hpp"
#include "hal/uart.hpp"

namespace swarmsat::ground {

namespace {

using drivers::GpsFix;

// A receive-only UART over the capture: read() hands out what is left in
// the chunks the driver asks for; writes (the driver sends nothing here)
// are refused.
class ReplayUart final : public hal::Uart {
 public:
  explicit ReplayUart(const Bytes& data) : data_(data) {}
  hal::Status write(const uint8_t*, size_t) override { return hal::Status::not_supported; }
  size_t read(uint8_t* out, size_t cap) override {
    const size_t n = std::min(cap, data_.size() - pos_);
    std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(pos_), n, out);
    pos_ += n;
    return n;
  }
  uint32_t rx_overruns() const override { return 0; }
  hal::EventMask rx_event() const override { return 1; }
  bool drained() const { return pos_ == data_.size(); }

 private:
  const Bytes& data_;
  size_t pos_ = 0;
};

class JsonLines final : public drivers::GpsListener {
 public:
  JsonLines(std::ostream& out, uint64_t base) : out_(out), base_(base) {}
  // The driver whose byte count gives each record's offset.
  void attach(const drivers::GpsDriver* driver) { driver_ = driver; }
  void on_fix(const GpsFix& fix) override {
    out_ << gps_fix_json(fix, base_ + (driver_ ? driver_->parser_counters().bytes : 0)).dump() << "\n";
  }
  void on_reply(uint8_t, bool) override {}

 private:
  std::ostream& out_;
  uint64_t base_;
  const drivers::GpsDriver* driver_ = nullptr;
};

// v / 10^k by division, which gives the double nearest the decimal value,
// so that JSON prints 592.3, not 592.3000000000001.
double scaled(int64_t v, double power_of_ten) { return static_cast<double>(v) / power_of_ten; }

std::string two(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof(b), "%02u", v);
  return b;
}

// "hh:mm:ss.sss"; a leap second (ms of day past 86400000) is 23:59:60.
std::string time_of_day(uint32_t ms) {
  unsigned h = ms / 3600000, m = ms / 60000 % 60, s = ms / 1000 % 60;
  if (ms >= 86400000) {
    h = 23;
    m = 59;
    s = 60;
  }
  char b[24];
  std::snprintf(b, sizeof(b), "%02u:%02u:%02u.%03u", h, m, s, ms % 1000);
  return b;
}

}  // namespace

Bytes strip_capture_comments(const Bytes& file) {
  size_t at = 0;
  while (at < file.size() && file[at] == '#') {
    const auto nl = std::find(file.begin() + static_cast<std::ptrdiff_t>(at), file.end(), '\n');
    at = nl == file.end() ? file.size() : static_cast<size_t>(nl - file.begin()) + 1;
  }
  return Bytes(file.begin() + static_cast<std::ptrdiff_t>(at), file.end());
}

Json gps_fix_json(const GpsFix& f, uint64_t end_offset) {
  Json j;
  j["source"] = f.source == drivers::GpsSource::binary ? "binary" : "nmea";
  j["time_valid"] = f.time_valid;
  j["fix_valid"] = f.fix_valid;
  j["fix_mode"] = drivers::to_string(f.mode);
  j["satellites"] = f.satellites;
  if (f.has_gps_time) {
    j["gps_week"] = f.gps_week;
    j["tow_s"] = scaled(f.tow_cs, 100);
  }
  if (f.has_utc_time) {
    const std::string t = time_of_day(f.utc_ms_of_day);
    if (f.has_utc_date) {
      j["utc"] = std::to_string(f.utc_year) + "-" + two(f.utc_month) + "-" + two(f.utc_day) + "T" + t + "Z";
    } else {
      j["utc_time"] = t;  // no date in the stream (GGA without RMC)
    }
  }
  if (f.has_ecef) {
    j["ecef_m"] = {scaled(f.ecef_cm[0], 100), scaled(f.ecef_cm[1], 100), scaled(f.ecef_cm[2], 100)};
    j["ecef_vel_mps"] = {scaled(f.ecef_vel_cm_s[0], 100), scaled(f.ecef_vel_cm_s[1], 100),
                         scaled(f.ecef_vel_cm_s[2], 100)};
  }
  if (f.has_geodetic) {
    j["lat_deg"] = scaled(f.lat_e7, 1e7);
    j["lon_deg"] = scaled(f.lon_e7, 1e7);
  }
  if (f.has_alt_ellipsoid) j["alt_ellipsoid_m"] = scaled(f.alt_ellipsoid_cm, 100);
  if (f.has_alt_msl) j["alt_msl_m"] = scaled(f.alt_msl_cm, 100);
  if (f.has_ground_track) {
    j["speed_mps"] = scaled(f.speed_cm_s, 100);
    j["course_deg"] = scaled(f.course_cdeg, 100);
  }
  const std::pair<const char*, uint16_t> dops[] = {
      {"gdop", f.gdop}, {"pdop", f.pdop}, {"hdop", f.hdop}, {"vdop", f.vdop}, {"tdop", f.tdop}};
  for (const auto& [name, v] : dops)
    if (v) j[name] = scaled(v, 100);
  j["end_offset"] = end_offset;
  return j;
}

GpsReplaySummary replay_gps_stream(const Bytes& stream, std::ostream& out, uint64_t base_offset) {
  ReplayUart uart(stream);
  JsonLines lines(out, base_offset);
  drivers::GpsDriver gps(uart, nullptr, {}, &lines);
  lines.attach(&gps);
  // The driver reads at most max_bytes_per_poll a call, as in flight.
  uint64_t now_us = 0;
  while (!uart.drained()) {
    (void)gps.poll(now_us);
    now_us += 100000;
  }
  gps.finish();
  GpsReplaySummary s;
  s.parser = gps.parser_counters();
  return s;
}

std::string format_gps_summary(const std::string& name, const GpsReplaySummary& s) {
  const auto& c = s.parser;
  std::ostringstream o;
  o << "gps-replay " << name << ": " << c.bytes << " bytes (" << c.garbage_bytes << " outside frames), "
    << c.sentences << " NMEA sentences, " << c.binary_frames << " binary frames, " << c.ignored
    << " ignored; " << c.fixes << " records (" << c.position_fixes << " with a position, "
    << (c.fixes - c.position_fixes) << " time only), " << c.empty_epochs << " empty; " << c.acks << " ACK, "
    << c.nacks << " NACK; rejected " << c.total_rejected();
  for (size_t i = 0; i < drivers::kGpsRejectCount; ++i)
    o << " " << drivers::to_string(static_cast<drivers::GpsReject>(i)) << "=" << c.rejected[i];
  o << "\n";
  return o.str();
}

}  // namespace swarmsat::ground
