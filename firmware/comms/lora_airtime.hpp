// LoRa time on air, Semtech's formula (SX1276/77/78/79 datasheet §4.1.1.7;
// hardware-facts.md §2), in exact integer arithmetic.
//
// Every LoRa bandwidth of the SX127x is 500 kHz / d with d in
// {64, 48, 32, 24, 16, 12, 8, 4, 2, 1}, and a symbol lasts 2^SF / BW =
// 2^SF * d * 2 us. Counting the packet in quarter symbols (the preamble adds
// 4.25) makes the time on air q * 2^SF * d / 2 us: an exact integer number of
// microseconds for every SF >= 6, with no floating point and no libm, so the
// firmware and the simulator agree on it to the microsecond.
//
// The simulator has its own implementation (port_host/sim/rf/lora_airtime),
// because port_host/sim may not include firmware/; both are tested against
// the same vectors in tests/unit/test_lora_airtime.cpp.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::comms {

// The RegModemConfig1 BW field values of the SX127x.
enum class LoraBandwidth : uint8_t {
  bw7_8 = 0,   // 7.8125 kHz
  bw10_4 = 1,  // 10.417 kHz
  bw15_6 = 2,  // 15.625 kHz
  bw20_8 = 3,  // 20.833 kHz
  bw31_25 = 4,
  bw41_7 = 5,  // 41.667 kHz
  bw62_5 = 6,
  bw125 = 7,
  bw250 = 8,
  bw500 = 9,
};

// d such that BW = 500 kHz / d; 0 for a value outside the enum.
constexpr uint32_t lora_bandwidth_divider(LoraBandwidth bw) {
  constexpr uint32_t kDiv[10] = {64, 48, 32, 24, 16, 12, 8, 4, 2, 1};
  const auto i = static_cast<uint8_t>(bw);
  return i < 10 ? kDiv[i] : 0;
}
// Bandwidth in Hz, rounded down (10.4167 kHz -> 10416 Hz).
constexpr uint32_t lora_bandwidth_hz(LoraBandwidth bw) {
  const uint32_t d = lora_bandwidth_divider(bw);
  return d ? 500000u / d : 0;
}

struct LoraAirtimeParams {
  uint8_t spreading_factor = 7;  // 6..12
  LoraBandwidth bandwidth = LoraBandwidth::bw125;
  uint8_t coding_rate = 1;       // CR index: 4/(4+cr), 1..4
  uint16_t preamble_symbols = 8;  // programmed length (RegPreamble); on air + 4.25
  bool explicit_header = true;
  bool crc = true;
  bool low_data_rate_optimize = false;
};

// Symbol time in microseconds (exact).
constexpr uint32_t lora_symbol_time_us(uint8_t sf, LoraBandwidth bw) {
  return (uint32_t{1} << sf) * lora_bandwidth_divider(bw) * 2u;
}

// The SX1276 requires LowDataRateOptimize when a symbol lasts more than 16 ms.
constexpr bool lora_ldro_required(uint8_t sf, LoraBandwidth bw) {
  return lora_symbol_time_us(sf, bw) > 16000u;
}

// Payload symbols: 8 + max(ceil((8PL - 4SF + 28 + 16CRC - 20IH) / (4(SF - 2DE))) (CR + 4), 0).
constexpr uint32_t lora_payload_symbols(const LoraAirtimeParams& p, size_t payload_len) {
  const int32_t sf = p.spreading_factor;
  const int32_t num = 8 * static_cast<int32_t>(payload_len) - 4 * sf + 28 + (p.crc ? 16 : 0) -
                      (p.explicit_header ? 0 : 20);
  const int32_t den = 4 * (sf - (p.low_data_rate_optimize ? 2 : 0));
  const int32_t blocks = (num > 0 && den > 0) ? (num + den - 1) / den : 0;
  return 8u + static_cast<uint32_t>(blocks) * (p.coding_rate + 4u);
}

// The whole packet in quarter symbols: 4 * (preamble + 4.25 + payload symbols).
constexpr uint32_t lora_packet_quarter_symbols(const LoraAirtimeParams& p, size_t payload_len) {
  return 4u * p.preamble_symbols + 17u + 4u * lora_payload_symbols(p, payload_len);
}

// False for parameters the formula (and the SX1276) does not cover.
constexpr bool lora_airtime_params_valid(const LoraAirtimeParams& p) {
  return p.spreading_factor >= 6 && p.spreading_factor <= 12 && p.coding_rate >= 1 &&
         p.coding_rate <= 4 && lora_bandwidth_divider(p.bandwidth) != 0;
}

// Time on air in microseconds (exact for the SX127x bandwidths); 0 when the
// parameters are invalid or the payload is longer than 255 bytes.
uint32_t lora_time_on_air_us(const LoraAirtimeParams& p, size_t payload_len);

}  // namespace swarmsat::comms
