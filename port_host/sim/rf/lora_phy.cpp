#include "port_host/sim/rf/lora_phy.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::rf {

std::optional<double> sx1276_sensitivity_dbm(int sf, double bw_hz) {
  // Rows: 125, 250, 500 kHz; columns SF6..SF12.
  static constexpr double kTable[3][7] = {
      {-118, -123, -126, -129, -132, -133, -136},
      {-115, -120, -123, -125, -128, -130, -133},
      {-111, -116, -119, -122, -125, -128, -130},
  };
  static constexpr double kBw[3] = {125e3, 250e3, 500e3};
  if (sf < 6 || sf > 12) return std::nullopt;
  for (int row = 0; row < 3; ++row) {
    if (std::abs(bw_hz - kBw[row]) <= 1.0) return kTable[row][sf - 6];
  }
  return std::nullopt;
}

double lora_snr_limit_db(int sf) { return -7.5 - 2.5 * (sf - 7); }

double lora_packet_error_probability(double margin_db, size_t payload_bytes, const PerModel& m) {
  const double x = margin_db / m.scale_db;
  // Stable logistic: 1/(1+e^x).
  const double per_ref = x >= 0 ? std::exp(-x) / (1.0 + std::exp(-x)) : 1.0 / (1.0 + std::exp(x));
  const double chunks = static_cast<double>(std::max<size_t>(payload_bytes, 1)) / m.ref_bytes;
  // 1 − (1 − p)^k computed as −expm1(k·log1p(−p)) to keep small PERs exact.
  if (per_ref >= 1.0) return 1.0;
  return std::clamp(-std::expm1(chunks * std::log1p(-per_ref)), 0.0, 1.0);
}

double lora_margin_db(int sf, double bw_hz, double rssi_dbm, double snr_db) {
  double margin = snr_db - lora_snr_limit_db(sf);
  if (auto s = sx1276_sensitivity_dbm(sf, bw_hz)) margin = std::min(margin, rssi_dbm - *s);
  return margin;
}

}  // namespace swarmsat::sim::rf
