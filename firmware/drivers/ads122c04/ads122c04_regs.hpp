// TI ADS122C04: 24-bit, 4-input delta-sigma ADC with an I2C interface, a PGA,
// a 2.048 V reference, two excitation current sources (IDACs) and a
// temperature sensor. Command set and register map from the data sheet
// (SBAS751B, October 2018): §8.5.3 commands, §8.6 registers (Table 17),
// §8.3.6 conversion times (Table 12), §8.3.10 temperature sensor (Table 13),
// §8.5.1.1 I2C address (Table 14).
#pragma once
#include <cstdint>

namespace swarmsat::drivers::ads122c04 {

// Commands (§8.5.3): one byte each; RREG/WREG carry the register in bits 3..2.
inline constexpr uint8_t kCmdReset = 0x06;      // 0000 011x
inline constexpr uint8_t kCmdStartSync = 0x08;  // 0000 100x
inline constexpr uint8_t kCmdPowerDown = 0x02;  // 0000 001x
inline constexpr uint8_t kCmdRdata = 0x10;      // 0001 xxxx, then 3 data bytes MSB first
inline constexpr uint8_t kCmdRreg = 0x20;       // 0010 rrxx, then 1 data byte
inline constexpr uint8_t kCmdWreg = 0x40;       // 0100 rrxx dddd dddd
constexpr uint8_t rreg(uint8_t reg) { return static_cast<uint8_t>(kCmdRreg | (reg & 3u) << 2); }
constexpr uint8_t wreg(uint8_t reg) { return static_cast<uint8_t>(kCmdWreg | (reg & 3u) << 2); }

inline constexpr uint8_t kRegCount = 4;

// Register 0: MUX[3:0] GAIN[2:0] PGA_BYPASS.
inline constexpr uint8_t kMuxShift = 4;
enum class Mux : uint8_t {
  ain0_ain1 = 0, ain0_ain2, ain0_ain3, ain1_ain0, ain1_ain2, ain1_ain3, ain2_ain3, ain3_ain2,
  ain0_avss = 8, ain1_avss, ain2_avss, ain3_avss,
  refp_refn_div4 = 12, avdd_avss_div4 = 13, shorted_mid_supply = 14,
};
inline constexpr uint8_t kGainShift = 1;  // GAIN code g: gain 2^g (1..128)
inline constexpr uint8_t kPgaBypass = 0x01;

// Register 1: DR[2:0] MODE CM VREF[1:0] TS.
inline constexpr uint8_t kDrShift = 5;  // normal mode 20, 45, 90, 175, 330, 600, 1000 SPS
inline constexpr uint8_t kModeTurbo = 0x10;
inline constexpr uint8_t kContinuous = 0x08;
inline constexpr uint8_t kVrefShift = 1;
enum class Vref : uint8_t { internal_2v048 = 0, external = 1, avdd = 2 };
inline constexpr uint8_t kTemperatureSensor = 0x01;

// Register 2: DRDY DCNT CRC[1:0] BCS IDAC[2:0].
inline constexpr uint8_t kDrdy = 0x80;  // read only: a new result is ready (cleared by reading it)
inline constexpr uint8_t kBurnOut = 0x08;
enum class Idac : uint8_t { off = 0, ua10, ua50, ua100, ua250, ua500, ua1000, ua1500 };

// Register 3: I1MUX[2:0] I2MUX[2:0] 0 0.
inline constexpr uint8_t kI1muxShift = 5;
inline constexpr uint8_t kI2muxShift = 2;
enum class IdacPin : uint8_t { none = 0, ain0, ain1, ain2, ain3, refp, refn };

// Single-shot conversion times in modulator clocks (tCLK = 1 / 1.024 MHz,
// Table 12), by DR code; normal mode, then turbo. The turbo entries for DR
// codes 5 and 6 follow the table's +4 pattern (the excerpt at hand ends
// before them).
inline constexpr uint32_t kSingleShotClocks[2][7] = {
    {51213, 22805, 11557, 5941, 3141, 1749, 1061},
    {51217, 22809, 11561, 5945, 3145, 1753, 1065},
};
inline constexpr uint32_t kClockHz = 1024000;

// Data: 24-bit two's complement, 1 LSB = 2 * VREF / gain / 2^24 (§8.5.2).
inline constexpr double kInternalRefV = 2.048;
// Temperature: the 14 most significant bits, two's complement, 0.03125 °C per step.
inline constexpr double kTemperatureLsbC = 0.03125;

// A0 = A1 = DGND (Table 14).
inline constexpr uint8_t kAddressA0A1Low = 0x40;

}  // namespace swarmsat::drivers::ads122c04
