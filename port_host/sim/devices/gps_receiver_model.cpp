#include "port_host/sim/devices/gps_receiver_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace swarmsat::sim {
namespace {

constexpr uint64_t kSecond = 1000000;
constexpr double kRadToDeg = 57.29577951308232;
constexpr double kKnotsPerMps = 1.0 / 0.514444;

void put16(std::vector<uint8_t>& b, uint32_t v) {
  b.push_back(static_cast<uint8_t>(v >> 8));
  b.push_back(static_cast<uint8_t>(v));
}
void put32(std::vector<uint8_t>& b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<uint8_t>(v >> s));
}
uint32_t s32(double v) { return static_cast<uint32_t>(static_cast<int32_t>(std::lround(v))); }

struct Civil {
  int year, month, day, hour, minute;
  double second;
};
// A UTC Julian date to the calendar (Fliegel & Van Flandern), to 0.01 s.
Civil civil_of(double jd) {
  const double jd_plus = jd + 0.5;
  long z = static_cast<long>(std::floor(jd_plus));
  double frac = jd_plus - static_cast<double>(z);
  long centis = std::lround(frac * 8640000.0);
  if (centis >= 8640000) {
    centis -= 8640000;
    ++z;
  }
  long l = z + 68569;
  const long n = 4 * l / 146097;
  l = l - (146097 * n + 3) / 4;
  const long i = 4000 * (l + 1) / 1461001;
  l = l - 1461 * i / 4 + 31;
  const long j = 80 * l / 2447;
  const int day = static_cast<int>(l - 2447 * j / 80);
  l = j / 11;
  const int month = static_cast<int>(j + 2 - 12 * l);
  const int year = static_cast<int>(100 * (n - 49) + i + l);
  return {year, month, day, static_cast<int>(centis / 360000), static_cast<int>(centis / 6000 % 60),
          static_cast<double>(centis % 6000) / 100.0};
}

std::string nmea_latlon(double deg, bool lat) {
  const char hemi = lat ? (deg >= 0 ? 'N' : 'S') : (deg >= 0 ? 'E' : 'W');
  const double a = std::fabs(deg);
  const int d = static_cast<int>(a);
  const double m = (a - d) * 60.0;
  char buf[32];
  std::snprintf(buf, sizeof(buf), lat ? "%02d%07.4f,%c" : "%03d%07.4f,%c", d, m, hemi);
  return buf;
}

}  // namespace

GpsReceiverModel::GpsReceiverModel(const GpsReceiverConfig& cfg, TruthFn truth, OutFn out)
    : cfg_(cfg), truth_(std::move(truth)), out_(std::move(out)), rng_(cfg.seed) {}

std::vector<uint8_t> GpsReceiverModel::binary_frame(const std::vector<uint8_t>& payload) {
  const size_t n = payload.size();
  std::vector<uint8_t> f(n + 7);
  f[0] = 0xA0;
  f[1] = 0xA1;
  f[2] = static_cast<uint8_t>(n >> 8);
  f[3] = static_cast<uint8_t>(n);
  uint8_t cs = 0;
  for (size_t i = 0; i < n; ++i) {
    f[4 + i] = payload[i];
    cs ^= payload[i];
  }
  f[4 + n] = cs;
  f[5 + n] = 0x0D;
  f[6 + n] = 0x0A;
  return f;
}

std::string GpsReceiverModel::nmea_sentence(const std::string& body) {
  uint8_t cs = 0;
  for (char c : body) cs ^= static_cast<uint8_t>(c);
  char tail[8];
  std::snprintf(tail, sizeof(tail), "*%02X\r\n", cs);
  return "$" + body + tail;
}

uint64_t GpsReceiverModel::wire_us(size_t bytes) const {
  return static_cast<uint64_t>(static_cast<double>(bytes) * 10.0 * 1e6 / std::max<uint32_t>(cfg_.baud, 1));
}

void GpsReceiverModel::queue(uint64_t t_us, std::vector<uint8_t> bytes) {
  stats_.bytes += bytes.size();
  pending_.emplace_back(t_us, std::move(bytes));
  std::stable_sort(pending_.begin(), pending_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
}

void GpsReceiverModel::set_power(uint64_t t_us, bool on) {
  if (on == on_) return;
  on_ = on;
  if (on) {
    on_since_us_ = t_us;
    binary_ = false;  // configuration in RAM is lost with the power
    rx_.clear();
    // The first epoch: the first whole second at least 1 s after power-on.
    next_epoch_us_ = (t_us + kSecond + kSecond - 1) / kSecond * kSecond;
  } else {
    next_epoch_us_ = kNoEvent;
    pending_.clear();  // a sentence cut off mid-way never arrives
  }
}

uint64_t GpsReceiverModel::next_event_us() const {
  uint64_t t = on_ ? next_epoch_us_ : kNoEvent;
  if (!pending_.empty()) t = std::min(t, pending_.front().first);
  return t;
}

void GpsReceiverModel::advance_to(uint64_t now_us) {
  for (int guard = 0; guard < 100000; ++guard) {
    const uint64_t epoch = on_ ? next_epoch_us_ : kNoEvent;
    const uint64_t out = pending_.empty() ? kNoEvent : pending_.front().first;
    if (std::min(epoch, out) > now_us) return;
    if (out <= epoch) {
      auto item = std::move(pending_.front());
      pending_.erase(pending_.begin());
      out_(item.first, item.second);
    } else {
      emit_epoch(epoch);
      next_epoch_us_ = epoch + kSecond;
    }
  }
}

void GpsReceiverModel::emit_epoch(uint64_t epoch_us) {
  ++stats_.epochs;
  const double age_s = static_cast<double>(epoch_us - on_since_us_) / 1e6;
  const double t_s = static_cast<double>(epoch_us) / 1e6;
  const GpsTruth truth = truth_(epoch_us);
  bool fix = age_s >= cfg_.ttff_s;
  const bool time_valid = age_s >= cfg_.ttff_s / 2;
  for (const auto& [a, b] : cfg_.outages)
    if (t_s >= a && t_s < b) fix = false;
  const double speed = std::sqrt(truth.v_ecef.x * truth.v_ecef.x + truth.v_ecef.y * truth.v_ecef.y +
                                 truth.v_ecef.z * truth.v_ecef.z);
  const orbit::Geodetic truth_geo = orbit::ecef_to_geodetic(truth.r_ecef);
  if (cfg_.cocom_limits && (truth_geo.alt_m > 18000.0 || speed > 515.0)) fix = false;
  fix ? ++stats_.fixes : ++stats_.no_fix;

  std::normal_distribution<double> n01(0, 1);
  orbit::Vec3 r = truth.r_ecef, v = truth.v_ecef;
  if (fix) {
    r = r + orbit::Vec3{n01(rng_), n01(rng_), n01(rng_)} * cfg_.pos_sigma_m;
    v = v + orbit::Vec3{n01(rng_), n01(rng_), n01(rng_)} * cfg_.vel_sigma_mps;
  }
  const orbit::Geodetic g = orbit::ecef_to_geodetic(r);
  const double gps_s = gps_seconds_of_jd(truth.jd_utc);
  const uint32_t week = static_cast<uint32_t>(std::floor(gps_s / 604800.0));
  const double tow = gps_s - week * 604800.0;
  const int svs = fix ? 9 : 0;
  if (fix && fix_listener_) {
    const orbit::Vec3 dr = r - truth.r_ecef, dv = v - truth.v_ecef;
    fix_listener_({gps_s, std::sqrt(dr.x * dr.x + dr.y * dr.y + dr.z * dr.z),
                   std::sqrt(dv.x * dv.x + dv.y * dv.y + dv.z * dv.z)});
  }

  std::vector<uint8_t> bytes;
  if (binary_) {
    std::vector<uint8_t> p{0xA8, static_cast<uint8_t>(fix ? 2 : 0), static_cast<uint8_t>(svs)};
    put16(p, time_valid ? week : 0);
    put32(p, time_valid ? static_cast<uint32_t>(std::lround(tow * 100.0)) : 0);
    put32(p, fix ? s32(g.lat_rad * kRadToDeg * 1e7) : 0);
    put32(p, fix ? s32(g.lon_rad * kRadToDeg * 1e7) : 0);
    put32(p, fix ? s32(g.alt_m * 100.0) : 0);
    put32(p, fix ? s32(g.alt_m * 100.0) : 0);  // MSL: no geoid model
    for (double dop : {1.9, 1.6, 0.9, 1.3, 0.9}) put16(p, fix ? static_cast<uint32_t>(dop * 100) : 9999);
    for (double c : {r.x, r.y, r.z}) put32(p, fix ? s32(c * 100.0) : 0);
    for (double c : {v.x, v.y, v.z}) put32(p, fix ? s32(c * 100.0) : 0);
    bytes = binary_frame(p);
  } else {
    const Civil c = civil_of(truth.jd_utc);
    char hms[16], date[8];
    std::snprintf(hms, sizeof(hms), "%02d%02d%05.2f", c.hour, c.minute, c.second);
    std::snprintf(date, sizeof(date), "%02d%02d%02d", c.day, c.month, c.year % 100);
    const std::string time_field = time_valid ? hms : "";
    const std::string lat = fix ? nmea_latlon(g.lat_rad * kRadToDeg, true) : ",";
    const std::string lon = fix ? nmea_latlon(g.lon_rad * kRadToDeg, false) : ",";
    char alt[24] = "";
    if (fix) std::snprintf(alt, sizeof(alt), "%.1f", g.alt_m);
    std::string s;
    s += nmea_sentence("GPGGA," + time_field + "," + lat + "," + lon + "," + (fix ? "1" : "0") + "," +
                       (fix ? "09" : "00") + "," + (fix ? "0.9" : "") + "," + alt + ",M,0.0,M,,");
    std::string gsa = std::string("GPGSA,A,") + (fix ? "3" : "1");
    for (int i = 0; i < 12; ++i) {
      gsa += ',';
      if (i < svs) gsa += std::to_string(2 + 3 * i);  // PRNs in use
    }
    gsa += fix ? ",1.6,0.9,1.3" : ",,,";
    s += nmea_sentence(gsa);
    // RMC: ground speed in knots and the track from the ECEF velocity's
    // local horizontal components.
    const double sl = std::sin(g.lat_rad), cl = std::cos(g.lat_rad), so = std::sin(g.lon_rad),
                 co = std::cos(g.lon_rad);
    const double ve = -so * v.x + co * v.y, vn = -sl * co * v.x - sl * so * v.y + cl * v.z;
    char spd[48] = ",";
    if (fix) {
      double track = std::atan2(ve, vn) * kRadToDeg;
      if (track < 0) track += 360.0;
      std::snprintf(spd, sizeof(spd), "%.1f,%.1f", std::sqrt(ve * ve + vn * vn) * kKnotsPerMps, track);
    }
    s += nmea_sentence("GPRMC," + time_field + "," + (fix ? "A" : "V") + "," + lat + "," + lon + "," + spd + "," +
                       (time_valid ? date : "") + ",,," + (fix ? "A" : "N"));
    bytes.assign(s.begin(), s.end());
  }
  const uint64_t at = epoch_us + static_cast<uint64_t>(cfg_.latency_s * 1e6) + wire_us(bytes.size());
  queue(at, std::move(bytes));
}

void GpsReceiverModel::reply(uint64_t t_us, uint8_t id, bool ack) {
  ack ? ++stats_.acks : ++stats_.nacks;
  std::vector<uint8_t> f = binary_frame({static_cast<uint8_t>(ack ? 0x83 : 0x84), id});
  const uint64_t at = t_us + 1000 + wire_us(f.size());
  queue(at, std::move(f));
}

void GpsReceiverModel::receive(uint64_t t_us, const uint8_t* data, size_t len) {
  if (!on_) return;  // an unpowered receiver hears nothing
  rx_.insert(rx_.end(), data, data + len);
  for (int guard = 0; guard < 1000; ++guard) {
    // Resynchronise on A0 A1 (a lone trailing A0 may begin the next frame).
    size_t start = 0;
    while (start + 1 < rx_.size() && !(rx_[start] == 0xA0 && rx_[start + 1] == 0xA1)) ++start;
    if (start + 1 >= rx_.size()) {
      const bool keep = !rx_.empty() && rx_.back() == 0xA0;
      rx_.clear();
      if (keep) rx_.push_back(0xA0);
      return;
    }
    rx_.erase(rx_.begin(), rx_.begin() + static_cast<long>(start));
    if (rx_.size() < 4) return;
    const size_t pl = (static_cast<size_t>(rx_[2]) << 8) | rx_[3];
    if (pl == 0 || pl > 1024) {
      rx_.erase(rx_.begin());
      continue;
    }
    if (rx_.size() < 4 + pl + 3) return;
    uint8_t cs = 0;
    for (size_t i = 0; i < pl; ++i) cs ^= rx_[4 + i];
    const bool framed = rx_[4 + pl] == cs && rx_[5 + pl] == 0x0D && rx_[6 + pl] == 0x0A;
    const std::vector<uint8_t> body(rx_.begin() + 4, rx_.begin() + 4 + static_cast<long>(pl));
    rx_.erase(rx_.begin(), rx_.begin() + static_cast<long>(framed ? 4 + pl + 3 : 1));
    if (!framed) continue;  // a bad checksum gets no answer
    ++stats_.commands;
    const uint8_t id = body[0];
    switch (id) {
      case 0x09:  // message type: 1 NMEA, 2 binary
        if (body.size() >= 2 && (body[1] == 1 || body[1] == 2)) {
          binary_ = body[1] == 2;
          reply(t_us, id, true);
        } else {
          reply(t_us, id, false);
        }
        break;
      case 0x0E: {  // update rate: 1 Hz is all this model produces
        const bool ok = body.size() >= 2 && body[1] == 1;
        reply(t_us, id, ok);
        break;
      }
      case 0x04:  // factory defaults
        binary_ = false;
        reply(t_us, id, true);
        break;
      case 0x02:  // software version: ACK then 0x80
        reply(t_us, id, true);
        queue(t_us + 5000, binary_frame({0x80, 0x01, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3}));
        break;
      case 0x05:  // serial port: baud code 0..5
        if (body.size() >= 3 && body[2] <= 5) {
          static constexpr uint32_t kBauds[] = {4800, 9600, 19200, 38400, 57600, 115200};
          reply(t_us, id, true);
          cfg_.baud = kBauds[body[2]];
        } else {
          reply(t_us, id, false);
        }
        break;
      case 0x08:  // NMEA intervals
      case 0x0C:  // power mode
      case 0x3E:  // 1PPS
        reply(t_us, id, true);
        break;
      default: reply(t_us, id, false); break;
    }
  }
}

}  // namespace swarmsat::sim
