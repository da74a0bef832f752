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

std::optional<double> sx1280_sensitivity_dbm(int sf, double bw_hz) {
  static constexpr double kBw[4] = {203125.0, 406250.0, 812500.0, 1625000.0};
  static constexpr double kAt812[4] = {-105, -108, -112, -115};  // SF5..SF8
  constexpr double kNoiseFigureDb = 10.0;
  if (sf < 5 || sf > 12) return std::nullopt;
  bool known = false;
  for (double b : kBw) known = known || std::abs(bw_hz - b) <= 1.0;
  if (!known) return std::nullopt;
  if (sf <= 8) return kAt812[sf - 5] + 10.0 * std::log10(bw_hz / 812500.0);
  return -174.0 + 10.0 * std::log10(bw_hz) + kNoiseFigureDb + lora_snr_limit_db(sf);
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
  return lora_margin_db(sf, rssi_dbm, snr_db, sx1276_sensitivity_dbm(sf, bw_hz));
}

double lora_margin_db(int sf, double rssi_dbm, double snr_db, std::optional<double> sensitivity_dbm) {
  double margin = snr_db - lora_snr_limit_db(sf);
  if (sensitivity_dbm) margin = std::min(margin, rssi_dbm - *sensitivity_dbm);
  return margin;
}

}  // namespace swarmsat::sim::rf
