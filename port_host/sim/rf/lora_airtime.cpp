#include "port_host/sim/rf/lora_airtime.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::rf {

double sx127x_bandwidth_hz(unsigned code) {
  static constexpr double kDiv[10] = {64, 48, 32, 24, 16, 12, 8, 4, 2, 1};
  return code < 10 ? 500e3 / kDiv[code] : 0.0;
}

double lora_symbol_time_s(const LoraAirParams& p) {
  return std::ldexp(1.0, p.spreading_factor) / p.bandwidth_hz;
}

double lora_packet_symbols(const LoraAirParams& p, size_t payload_len) {
  const double sf = p.spreading_factor;
  const double de = p.low_data_rate ? 1.0 : 0.0;
  const double numerator = 8.0 * static_cast<double>(payload_len) - 4.0 * sf + 28.0 +
                           16.0 * (p.crc_on ? 1.0 : 0.0) - 20.0 * (p.implicit_header ? 1.0 : 0.0);
  const double blocks = std::ceil(numerator / (4.0 * (sf - 2.0 * de)));
  const double payload = 8.0 + std::max(blocks * (p.coding_rate + 4), 0.0);
  return p.preamble_symbols + 4.25 + payload;
}

double lora_time_on_air_s(const LoraAirParams& p, size_t payload_len) {
  return lora_packet_symbols(p, payload_len) * lora_symbol_time_s(p);
}

uint64_t lora_time_on_air_us(const LoraAirParams& p, size_t payload_len) {
  return static_cast<uint64_t>(std::llround(lora_time_on_air_s(p, payload_len) * 1e6));
}

double sx1280_packet_symbols(const LoraAirParams& p, size_t payload_len) {
  const int sf = p.spreading_factor;
  if (sf >= 7) {
    LoraAirParams q = p;
    q.low_data_rate = sf >= 11;
    return lora_packet_symbols(q, payload_len);
  }
  const double bits = 8.0 * static_cast<double>(payload_len) + (p.crc_on ? 16.0 : 0.0) - 4.0 * sf +
                      (p.implicit_header ? 0.0 : 20.0);
  const double blocks = std::ceil(std::max(bits, 0.0) / (4.0 * sf));
  return p.preamble_symbols + 6.25 + 8.0 + blocks * (p.coding_rate + 4);
}

double sx1280_time_on_air_s(const LoraAirParams& p, size_t payload_len) {
  return sx1280_packet_symbols(p, payload_len) * lora_symbol_time_s(p);
}

uint64_t sx1280_time_on_air_us(const LoraAirParams& p, size_t payload_len) {
  return static_cast<uint64_t>(std::llround(sx1280_time_on_air_s(p, payload_len) * 1e6));
}

}  // namespace swarmsat::sim::rf
