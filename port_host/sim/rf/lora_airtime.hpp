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

// The SX1280's LoRa time on air (hardware-facts §2, the Semtech form):
//   SF5/SF6:  N = N_pre + 6.25 + 8 + ceil(max(8PL + 16CRC - 4SF + 20·explicit, 0) / 4SF)·(CR+4)
//   SF7..12:  the SX127x form above, with LowDataRateOptimize forced for
//             SF11/SF12 (the SX1280's divisor 4(SF-2) is inherent; p's flag
//             is ignored) and off for SF5..SF10.
// Long-interleaved coding rates are not covered (pass the plain CR).
double sx1280_packet_symbols(const LoraAirParams& p, size_t payload_len);
double sx1280_time_on_air_s(const LoraAirParams& p, size_t payload_len);
uint64_t sx1280_time_on_air_us(const LoraAirParams& p, size_t payload_len);

}  // namespace swarmsat::sim::rf
