// SERCOM I2C master (hal::I2cBus), polled, smart mode off: every byte is an
// explicit command, so each step has its own bounded wait.
//  - address or data NACK: STOP, then nack.
//  - arbitration loss or bus error: recovery, then bus_error.
//  - a flag that never comes (SCL held low, unclocked SERCOM): recovery,
//    then timeout.
// Recovery releases the pins from the SERCOM, clocks SCL by hand (at most 9
// pulses) until the slave lets SDA go, makes a STOP, gives the pins back and
// re-enables the SERCOM with the bus forced idle. A released SCL that does
// not rise within kSclStretchUs (a slave holding the clock) ends the
// clocking at once: such a bus cannot be clocked free, and the attempt is
// counted as failed (scl_held()). Every step is bounded: at most
// half + 10 x (2 half + kSclStretchUs) + 4 half of bit-banging. SDA/SCL are open drain:
// a line is driven low by making the pin an output with OUT = 0 and released
// by making it an input (the board's pull-ups take it high).
#pragma once
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/sercom.hpp"
#include "hal/i2c.hpp"

namespace swarmsat::bsp {

// SDA is PAD0 and SCL PAD1 in 2-wire mode.
struct I2cPins {
  PinId sda;
  PinId scl;
  PortFunction function;
};

enum class I2cSpeed : uint8_t { standard_100k, fast_400k };

struct I2cBaud {
  uint8_t baud;     // SCL high time: (BAUD + 5) / f_ref
  uint8_t baudlow;  // SCL low time: (BAUDLOW + 5) / f_ref; 0 = same as high
};

// Datasheet: f_SCL = f_ref / (10 + BAUD + BAUDLOW + f_ref * t_rise), and with
// BAUDLOW = 0, f_ref / (10 + 2 BAUD + f_ref * t_rise). Rounded up so SCL never
// exceeds the nominal rate for the given rise time. When the symmetric split
// would make SCL low shorter than the I2C minimum (4.7 us at 100 kHz, 1.3 us
// at 400 kHz, which is the case at 400 kHz) the low time is lengthened with
// BAUDLOW and the high time shortened, keeping the period. False when the
// values do not fit 8 bits (f_ref above ~52 MHz for 100 kHz).
bool i2c_baud_for(uint32_t ref_hz, I2cSpeed speed, uint32_t rise_ns, I2cBaud& out);

class SercomI2c final : public hal::I2cBus {
 public:
  static constexpr uint32_t kRecoveryPulses = 9;
  static constexpr uint32_t kRecoveryHalfPeriodUs = 5;  // 100 kHz while bit-banging
  // Bound of one byte's flag wait: 9 bits at 100 kHz are 90 us; the rest is
  // clock stretching we tolerate before calling the bus stuck.
  static constexpr uint32_t kByteTimeoutUs = 2000;
  // How long a released SCL may stay low (clock stretching) during recovery.
  static constexpr uint32_t kSclStretchUs = 100;

  SercomI2c(regs::Sercom& regs, regs::Port& port, I2cPins pins, uint32_t ref_hz, DelayUs delay,
            PollHook hook = {})
      : regs_(regs.i2cm), port_(port), pins_(pins), ref_hz_(ref_hz), delay_(delay), hook_(hook) {}
  SercomI2c(const SercomI2c&) = delete;
  SercomI2c& operator=(const SercomI2c&) = delete;

  // rise_ns: SCL rise time of the board's bus (pull-ups x capacitance).
  hal::Status init(I2cSpeed speed, uint32_t rise_ns);

  // addr is 7-bit. Both lengths 0: an address probe (write, then STOP).
  hal::Status transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                       size_t rlen) override;

  // Clears a stuck bus as described above; true when SDA and SCL end high.
  bool recover_bus();

  uint32_t nacks() const { return nacks_; }
  uint32_t bus_errors() const { return bus_errors_; }
  uint32_t timeouts() const { return timeouts_; }
  uint32_t recoveries() const { return recoveries_; }
  uint32_t recovery_failures() const { return recovery_failures_; }
  uint32_t recovery_pulses() const { return recovery_pulses_; }  // SCL pulses clocked by hand
  uint32_t scl_held() const { return scl_held_; }  // recoveries that found SCL held low

 private:
  hal::Status run(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata, size_t rlen);
  hal::Status ensure_idle();
  hal::Status sync_sysop();
  hal::Status start(uint8_t addr_rw, uint8_t expect);
  hal::Status write_byte(uint8_t byte);
  hal::Status command(uint32_t cmd, bool nack);
  hal::Status await(uint8_t flags);
  hal::Status stop();
  hal::Status fail(hal::Status why);
  hal::Status force_idle();
  bool set_enabled(bool enabled);
  bool line_high(PinId pin) const;
  void drive_low(PinId pin);
  void release(PinId pin);
  bool scl_rises();

  regs::SercomI2cm& regs_;
  regs::Port& port_;
  I2cPins pins_;
  uint32_t ref_hz_;
  DelayUs delay_;
  PollHook hook_;
  bool ready_ = false;
  uint32_t nacks_ = 0;
  uint32_t bus_errors_ = 0;
  uint32_t timeouts_ = 0;
  uint32_t recoveries_ = 0;
  uint32_t recovery_failures_ = 0;
  uint32_t recovery_pulses_ = 0;
  uint32_t scl_held_ = 0;
};

}  // namespace swarmsat::bsp
