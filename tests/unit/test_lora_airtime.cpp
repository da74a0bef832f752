// LoRa time on air: the firmware's integer formula (firmware/comms) and the
// simulator's double one (port_host/sim/rf) against the vectors of
// hardware-facts.md §2, hand-computed cases, and each other.
#include <gtest/gtest.h>

#include <cstdint>

#include "firmware/comms/lora_airtime.hpp"
#include "port_host/sim/rf/lora_airtime.hpp"

namespace {

using swarmsat::comms::LoraAirtimeParams;
using swarmsat::comms::LoraBandwidth;
namespace rf = swarmsat::sim::rf;

struct Vector {
  const char* name;
  uint8_t sf;
  LoraBandwidth bw;
  uint8_t cr;
  uint16_t preamble;
  bool explicit_header;
  bool crc;
  bool ldro;
  size_t len;
  uint32_t quarter_symbols;  // 4 x N_sym
  uint32_t toa_us;
};

// hardware-facts.md §2 (SX1276 rows), then cases computed by hand.
//
// Erratum in hardware-facts.md §2: its "SF12 ... with CRC on: 35.25 sym,
// 1155.072 ms" for PL 10 does not follow from its own formula. With LDRO the
// divisor is 4*(12 - 2) = 40: CRC off 60/40 -> 2 blocks, CRC on 76/40 -> 2
// blocks, so both are 30.25 sym / 991.232 ms. 35.25 sym / 1155.072 ms is
// PL 13 (the well-known empty LoRaWAN frame at SF12): 104 - 48 + 28 + 16 =
// 100, 100/40 -> 3 blocks -> 15 + 8 = 23 payload symbols.
//
// V-R3x beacon: 45 bytes, SF7, BW 500 kHz, CR 4/8, preamble 8, explicit, CRC.
//   Tsym = 2^7 / 500 kHz = 256 us; LDRO off (256 us < 16 ms).
//   numerator = 8*45 - 4*7 + 28 + 16 = 376; denominator = 4*7 = 28;
//   ceil(376/28) = ceil(13.43) = 14 blocks of (4+4) = 112; payload = 120 sym.
//   N = 8 + 4.25 + 120 = 132.25 sym; ToA = 132.25 * 256 us = 33 856 us.
// Implicit header, SF7 BW125 CR4/5, pre 8, CRC, PL 10:
//   numerator = 80 - 28 + 28 + 16 - 20 = 76; ceil(76/28) = 3 -> 15; payload 23;
//   N = 35.25 sym; Tsym = 1024 us; ToA = 36 096 us.
// Empty-ish SF12 BW125 CR4/5 LDRO, CRC off, implicit, PL 1:
//   numerator = 8 - 48 + 28 - 20 = -32 -> max(..., 0) = 0; payload = 8;
//   N = 20.25 sym; Tsym = 32 768 us; ToA = 663 552 us.
// SF9 BW 250 CR 4/6, pre 12, explicit, CRC, PL 64 (no LDRO: Tsym 2048 us):
//   numerator = 512 - 36 + 28 + 16 = 520; den 36; ceil(14.44) = 15 -> 90; payload 98;
//   N = 12 + 4.25 + 98 = 114.25; ToA = 114.25 * 2048 = 233 984 us.
// SF11 BW125 CR4/5 LDRO (Tsym 16 384 us > 16 ms), explicit, CRC, PL 45:
//   numerator = 360 - 44 + 28 + 16 = 360; den = 4*(11-2) = 36; ceil(10) = 10 -> 50;
//   payload 58; N = 70.25; ToA = 70.25 * 16 384 = 1 150 976 us.
constexpr Vector kVectors[] = {
    {"facts SF7 BW125 PL10", 7, LoraBandwidth::bw125, 1, 8, true, true, false, 10, 161, 41216},
    {"facts SF12 BW125 LDRO CRC off", 12, LoraBandwidth::bw125, 1, 8, true, false, true, 10, 121, 991232},
    {"facts SF12 BW125 LDRO CRC on, PL 10", 12, LoraBandwidth::bw125, 1, 8, true, true, true, 10, 121, 991232},
    {"facts SF12 BW125 LDRO CRC on, PL 13", 12, LoraBandwidth::bw125, 1, 8, true, true, true, 13, 141, 1155072},
    {"V-R3x beacon", 7, LoraBandwidth::bw500, 4, 8, true, true, false, 45, 529, 33856},
    {"implicit header", 7, LoraBandwidth::bw125, 1, 8, false, true, false, 10, 141, 36096},
    {"negative numerator", 12, LoraBandwidth::bw125, 1, 8, false, false, true, 1, 81, 663552},
    {"SF9 BW250 CR4/6", 9, LoraBandwidth::bw250, 2, 12, true, true, false, 64, 457, 233984},
    {"SF11 BW125 LDRO", 11, LoraBandwidth::bw125, 1, 8, true, true, true, 45, 281, 1150976},
};

LoraAirtimeParams fw(const Vector& v) {
  LoraAirtimeParams p;
  p.spreading_factor = v.sf;
  p.bandwidth = v.bw;
  p.coding_rate = v.cr;
  p.preamble_symbols = v.preamble;
  p.explicit_header = v.explicit_header;
  p.crc = v.crc;
  p.low_data_rate_optimize = v.ldro;
  return p;
}

rf::LoraAirParams sim(const LoraAirtimeParams& f) {
  rf::LoraAirParams p;
  p.spreading_factor = f.spreading_factor;
  p.bandwidth_hz = rf::sx127x_bandwidth_hz(static_cast<unsigned>(f.bandwidth));
  p.coding_rate = f.coding_rate;
  p.preamble_symbols = f.preamble_symbols;
  p.implicit_header = !f.explicit_header;
  p.crc_on = f.crc;
  p.low_data_rate = f.low_data_rate_optimize;
  return p;
}

TEST(LoraAirtime, FirmwareMatchesVectors) {
  for (const Vector& v : kVectors) {
    SCOPED_TRACE(v.name);
    EXPECT_EQ(swarmsat::comms::lora_packet_quarter_symbols(fw(v), v.len), v.quarter_symbols);
    EXPECT_EQ(swarmsat::comms::lora_time_on_air_us(fw(v), v.len), v.toa_us);
  }
}

TEST(LoraAirtime, SimulatorMatchesVectors) {
  for (const Vector& v : kVectors) {
    SCOPED_TRACE(v.name);
    const rf::LoraAirParams p = sim(fw(v));
    EXPECT_DOUBLE_EQ(rf::lora_packet_symbols(p, v.len), v.quarter_symbols / 4.0);
    EXPECT_EQ(rf::lora_time_on_air_us(p, v.len), v.toa_us);
    EXPECT_NEAR(rf::lora_time_on_air_s(p, v.len), v.toa_us * 1e-6, 1e-12);
  }
}

TEST(LoraAirtime, SymbolTimeAndLdroRule) {
  using swarmsat::comms::lora_ldro_required;
  using swarmsat::comms::lora_symbol_time_us;
  EXPECT_EQ(lora_symbol_time_us(7, LoraBandwidth::bw500), 256u);
  EXPECT_EQ(lora_symbol_time_us(7, LoraBandwidth::bw125), 1024u);
  EXPECT_EQ(lora_symbol_time_us(12, LoraBandwidth::bw125), 32768u);
  EXPECT_EQ(lora_symbol_time_us(6, LoraBandwidth::bw7_8), 8192u);  // 64 / 7812.5 Hz
  // Symbol time > 16 ms: SF11 and SF12 at 125 kHz, SF12 at 250 kHz.
  EXPECT_FALSE(lora_ldro_required(10, LoraBandwidth::bw125));
  EXPECT_TRUE(lora_ldro_required(11, LoraBandwidth::bw125));
  EXPECT_TRUE(lora_ldro_required(12, LoraBandwidth::bw250));
  EXPECT_FALSE(lora_ldro_required(11, LoraBandwidth::bw250));
  EXPECT_FALSE(lora_ldro_required(12, LoraBandwidth::bw500));
  EXPECT_TRUE(lora_ldro_required(8, LoraBandwidth::bw10_4));  // 256 / 10417 Hz = 24.6 ms
  EXPECT_EQ(swarmsat::comms::lora_bandwidth_hz(LoraBandwidth::bw10_4), 10416u);
}

TEST(LoraAirtime, InvalidParametersGiveZero) {
  LoraAirtimeParams p;
  p.spreading_factor = 5;
  EXPECT_EQ(swarmsat::comms::lora_time_on_air_us(p, 10), 0u);
  p.spreading_factor = 7;
  p.coding_rate = 0;
  EXPECT_EQ(swarmsat::comms::lora_time_on_air_us(p, 10), 0u);
  p.coding_rate = 1;
  EXPECT_EQ(swarmsat::comms::lora_time_on_air_us(p, 256), 0u);
  p.bandwidth = static_cast<LoraBandwidth>(10);
  EXPECT_EQ(swarmsat::comms::lora_time_on_air_us(p, 10), 0u);
}

// The two implementations agree to the microsecond over the whole space the
// SX1276 driver can configure (every SF, BW, CR, header/CRC/LDRO, lengths).
TEST(LoraAirtime, FirmwareAndSimulatorAgreeEverywhere) {
  int cases = 0;
  for (uint8_t sf = 6; sf <= 12; ++sf)
    for (uint8_t bw = 0; bw <= 9; ++bw)
      for (uint8_t cr = 1; cr <= 4; ++cr)
        for (int flags = 0; flags < 8; ++flags)
          for (size_t len : {0, 1, 2, 13, 45, 64, 100, 222, 255}) {
            LoraAirtimeParams p;
            p.spreading_factor = sf;
            p.bandwidth = static_cast<LoraBandwidth>(bw);
            p.coding_rate = cr;
            p.preamble_symbols = static_cast<uint16_t>(6 + (len % 11));
            p.explicit_header = flags & 1;
            p.crc = flags & 2;
            p.low_data_rate_optimize = flags & 4;
            ASSERT_EQ(swarmsat::comms::lora_time_on_air_us(p, len), rf::lora_time_on_air_us(sim(p), len))
                << "sf " << int(sf) << " bw " << int(bw) << " cr " << int(cr) << " flags " << flags
                << " len " << len;
            ++cases;
          }
  EXPECT_EQ(cases, 7 * 10 * 4 * 8 * 9);
}

}  // namespace
