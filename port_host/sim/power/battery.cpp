#include "port_host/sim/power/battery.hpp"

#include <algorithm>
#include <stdexcept>

namespace swarmsat::sim::power {

std::vector<OcvPoint> default_ocv_table_2s_nmc() {
  return {{0.00, 7.00}, {0.05, 7.12}, {0.10, 7.20}, {0.20, 7.30}, {0.30, 7.38}, {0.40, 7.46},
          {0.50, 7.56}, {0.60, 7.68}, {0.70, 7.82}, {0.80, 7.96}, {0.90, 8.14}, {1.00, 8.40}};
}

void validate_ocv_table(const std::vector<OcvPoint>& t) {
  if (t.size() < 2) throw std::invalid_argument("the OCV table needs at least two points");
  if (t.front().soc != 0.0 || t.back().soc != 1.0)
    throw std::invalid_argument("the OCV table must run from SoC 0 to SoC 1");
  for (size_t i = 1; i < t.size(); ++i) {
    if (!(t[i].soc > t[i - 1].soc)) throw std::invalid_argument("the OCV table's SoC must ascend");
    if (t[i].v < t[i - 1].v) throw std::invalid_argument("the OCV table's voltage must not fall with SoC");
  }
  if (!(t.front().v > 0)) throw std::invalid_argument("the OCV table's voltages must be positive");
}

Battery::Battery(const BatterySpec& spec) : spec_(spec) {
  validate_ocv_table(spec_.ocv_table);
  if (!(spec_.capacity_mah > 0)) throw std::invalid_argument("battery capacity must be positive");
  if (!(spec_.internal_resistance_ohm >= 0)) throw std::invalid_argument("battery resistance must be >= 0");
  capacity_c_ = spec_.capacity_mah * 3.6;  // mAh -> C
  q_ = 0;
  set_soc(spec_.initial_soc.value_or(kDefaultInitialSoc));
}

void Battery::set_soc(double soc) { q_ = std::clamp(soc, 0.0, 1.0) * capacity_c_; }

double Battery::ocv_at(double soc) const {
  const auto& t = spec_.ocv_table;
  soc = std::clamp(soc, 0.0, 1.0);
  auto hi = std::upper_bound(t.begin(), t.end(), soc, [](double s, const OcvPoint& p) { return s < p.soc; });
  if (hi == t.end()) return t.back().v;
  if (hi == t.begin()) return t.front().v;
  const OcvPoint& b = *hi;
  const OcvPoint& a = *(hi - 1);
  return a.v + (b.v - a.v) * (soc - a.soc) / (b.soc - a.soc);
}

double Battery::soc_for_ocv(double v) const {
  const auto& t = spec_.ocv_table;
  if (v <= t.front().v) return 0.0;
  if (v >= t.back().v) return 1.0;
  for (size_t i = 1; i < t.size(); ++i) {
    if (v <= t[i].v) {
      const OcvPoint& a = t[i - 1];
      const OcvPoint& b = t[i];
      if (b.v == a.v) return a.soc;
      return a.soc + (b.soc - a.soc) * (v - a.v) / (b.v - a.v);
    }
  }
  return 1.0;
}

double Battery::terminal_v(double current_a) const {
  if (exhausted(current_a)) return spec_.collapse_v;
  return ocv() - current_a * spec_.internal_resistance_ohm;
}

double Battery::integrate(double current_a, double dt_s) {
  if (dt_s <= 0) return 0.0;
  const double q0 = q_;
  q_ = std::clamp(q_ - current_a * dt_s, 0.0, capacity_c_);
  return (q0 - q_) / dt_s;
}

void Battery::update_brownout(double v) {
  if (v < spec_.brownout_v) brown_out_ = true;
  else if (v >= spec_.recover_v) brown_out_ = false;
}

}  // namespace swarmsat::sim::power
