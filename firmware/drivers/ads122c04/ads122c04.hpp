// ADS122C04 driver (register map: ads122c04_regs.hpp) over an I2C bus, for
// single-shot conversions that a task waits out without blocking:
//
//   start(setup, now)  writes the four configuration registers in one frame,
//                      reads them back (a flipped bit or a chip that reset
//                      itself is caught before it spoils a reading), then
//                      START/SYNC; the result is due at ready_at_us().
//   collect(now)       before ready_at: busy, no bus traffic. Then reads
//                      DRDY: set -> RDATA, the code; clear -> busy until the
//                      deadline (twice the conversion time plus 1 ms), then
//                      timeout, counted, and the conversion is abandoned.
//
// Every call is a few I2C transactions, each bounded by the bus's own
// timeout; nothing here loops or waits. Bus errors are returned and counted
// by kind; the caller decides when to try again (reset() puts the chip back
// in its power-on state).
#pragma once
#include <cstdint>

#include "firmware/core/result.hpp"
#include "firmware/drivers/ads122c04/ads122c04_regs.hpp"
#include "hal/i2c.hpp"

namespace swarmsat::drivers {

// The four configuration registers of one conversion.
struct Ads122c04Setup {
  uint8_t reg[ads122c04::kRegCount] = {};

  // A single-ended input against AVSS, PGA bypassed (gain 1), 20 SPS
  // normal mode, single shot, with IDAC current `idac` on the pins given.
  static Ads122c04Setup single_ended(ads122c04::Mux mux, ads122c04::Vref vref,
                                     ads122c04::Idac idac = ads122c04::Idac::off,
                                     ads122c04::IdacPin idac1 = ads122c04::IdacPin::none,
                                     ads122c04::IdacPin idac2 = ads122c04::IdacPin::none);
  // The internal temperature sensor (register 0 is ignored by the chip),
  // 20 SPS, single shot, IDACs off.
  static Ads122c04Setup temperature();

  bool temperature_mode() const { return (reg[1] & ads122c04::kTemperatureSensor) != 0; }
  uint32_t gain() const { return 1u << ((reg[0] >> ads122c04::kGainShift) & 7u); }
  ads122c04::Vref vref() const {
    return static_cast<ads122c04::Vref>((reg[1] >> ads122c04::kVrefShift) & 3u);
  }
  // Single-shot conversion time (Table 12), rounded up to a microsecond.
  uint32_t conversion_time_us() const;
};

// Pure conversions (tested against the data sheet's tables).
// Sign-extends the 24-bit two's complement code of three data bytes.
int32_t ads122c04_code(const uint8_t bytes[3]);
// Volts at the input for a code: code * 2 * vref / gain / 2^24.
double ads122c04_volts(int32_t code, double vref_v, uint32_t gain);
// Degrees Celsius for a temperature-mode code (its top 14 bits, two's complement).
double ads122c04_temperature_c(int32_t code);

struct Ads122c04Stats {
  uint32_t transfers = 0;       // I2C transactions attempted
  uint32_t nacks = 0;           // not acknowledged (absent or unpowered chip)
  uint32_t bus_errors = 0;      // stuck bus, arbitration loss, bus timeout
  uint32_t other_errors = 0;    // transport errors of any other kind
  uint32_t verify_failures = 0; // registers read back differently than written
  uint32_t timeouts = 0;        // conversions without DRDY by their deadline
  uint32_t conversions = 0;     // results read
  uint32_t resets = 0;
};

class Ads122c04 {
 public:
  Ads122c04(hal::I2cBus& bus, uint8_t address) : bus_(bus), address_(address) {}

  Status reset();
  Status start(const Ads122c04Setup& setup, uint64_t now_us);
  // busy before the result is due or while DRDY is clear before the
  // deadline; timeout after it; the bus status on a bus error; else the code.
  Result<int32_t> collect(uint64_t now_us);
  Status power_down();

  bool converting() const { return converting_; }
  uint64_t ready_at_us() const { return ready_at_us_; }
  uint64_t deadline_us() const { return deadline_us_; }
  const Ads122c04Setup& setup() const { return setup_; }
  const Ads122c04Stats& stats() const { return stats_; }
  uint8_t address() const { return address_; }

  // How long after DRDY was found clear to look again.
  uint32_t retry_us() const;

 private:
  Status xfer(const uint8_t* w, size_t wlen, uint8_t* r, size_t rlen);

  hal::I2cBus& bus_;
  uint8_t address_;
  Ads122c04Setup setup_{};
  bool converting_ = false;
  uint64_t ready_at_us_ = 0;
  uint64_t deadline_us_ = 0;
  Ads122c04Stats stats_;
};

}  // namespace swarmsat::drivers
