// LoRa time on air for the simulator (Semtech's formula, SX127x datasheet
// §4.1.1.7; hardware-facts.md §2). The simulator may not include firmware/,
// so this is a separate implementation, in double precision from the
// bandwidth in Hz, written from the formula rather than from the firmware's
// integer version; tests/unit/test_lora_airtime.cpp checks both against the
// same vectors and against each other.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::sim::rf {

struct LoraAirParams {
  int spreading_factor = 7;     // 6..12
  double bandwidth_hz = 125e3;  // e.g. 125e3, 500e3, 500e3/48 (10.4 kHz)
  int coding_rate = 1;          // 4/(4+cr), 1..4
  int preamble_symbols = 8;     // programmed; the modem adds 4.25 on air
  bool implicit_header = false;
  bool crc_on = true;
  bool low_data_rate = false;   // LowDataRateOptimize
};

// Bandwidth in Hz for the SX127x RegModemConfig1 BW code 0..9 (500 kHz / d);
// 0 for any other code.
double sx127x_bandwidth_hz(unsigned code);

double lora_symbol_time_s(const LoraAirParams& p);
// Number of symbols of the whole packet (preamble + 4.25 + payload).
double lora_packet_symbols(const LoraAirParams& p, size_t payload_len);
double lora_time_on_air_s(const LoraAirParams& p, size_t payload_len);
// Rounded to the nearest microsecond (exact for the SX127x bandwidths).
uint64_t lora_time_on_air_us(const LoraAirParams& p, size_t payload_len);

}  // namespace swarmsat::sim::rf
