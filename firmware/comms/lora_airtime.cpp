#include "firmware/comms/lora_airtime.hpp"

namespace swarmsat::comms {

uint32_t lora_time_on_air_us(const LoraAirtimeParams& p, size_t payload_len) {
  if (!lora_airtime_params_valid(p) || payload_len > 255) return 0;
  // q * 2^SF * d / 2; at most (4*65535 + 17 + 4*(8 + 66*8)) * 4096 * 64 / 2 < 2^36,
  // so the product is formed in 64 bits and saturates at 32 (over 71 minutes).
  const uint64_t q = lora_packet_quarter_symbols(p, payload_len);
  const uint64_t us = q * (uint64_t{1} << p.spreading_factor) * lora_bandwidth_divider(p.bandwidth) / 2u;
  return us > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<uint32_t>(us);
}

}  // namespace swarmsat::comms
