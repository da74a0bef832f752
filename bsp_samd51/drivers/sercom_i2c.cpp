#include "bsp_samd51/drivers/sercom_i2c.hpp"

namespace swarmsat::bsp {
namespace {

namespace sercom = regs::sercom;
namespace i2cm = regs::i2cm;

constexpr uint64_t kNsPerS = 1000000000ull;
constexpr uint16_t kErrorBits = i2cm::kStatusBuserr | i2cm::kStatusArblost;
constexpr uint16_t kBusstateIdle = i2cm::kBusIdle << i2cm::kStatusBusstateShift;
constexpr uint8_t kBusFlags = i2cm::kIntMb | i2cm::kIntSb;

// I2C-bus specification minimum SCL low and high times.
struct SclTiming {
  uint64_t hz;
  uint64_t low_ns;
  uint64_t high_ns;
};
constexpr SclTiming timing_of(I2cSpeed speed) {
  return speed == I2cSpeed::standard_100k ? SclTiming{100000, 4700, 4000}
                                          : SclTiming{400000, 1300, 600};
}

constexpr uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

}  // namespace

bool i2c_baud_for(uint32_t ref_hz, I2cSpeed speed, uint32_t rise_ns, I2cBaud& out) {
  if (ref_hz == 0) return false;
  const SclTiming t = timing_of(speed);
  // Counts of f_ref per SCL period, scaled by 1e9 so the rise time stays exact.
  const uint64_t period = static_cast<uint64_t>(ref_hz) * kNsPerS / t.hz;
  const uint64_t fixed = 10 * kNsPerS + static_cast<uint64_t>(ref_hz) * rise_ns;
  if (period <= fixed) return false;
  const uint64_t counts = ceil_div(period - fixed, kNsPerS);  // BAUD + BAUDLOW, or 2 BAUD
  const uint64_t min_low = ceil_div(t.low_ns * ref_hz, kNsPerS);
  const uint64_t min_high = ceil_div(t.high_ns * ref_hz, kNsPerS);

  const uint64_t symmetric = ceil_div(counts, 2);
  if (symmetric + 5 >= min_low) {
    if (symmetric > 255) return false;
    out = I2cBaud{static_cast<uint8_t>(symmetric), 0};
    return true;
  }
  const uint64_t low = min_low - 5;
  if (low >= counts) return false;
  const uint64_t high = counts - low;
  if (high + 5 < min_high || high > 255 || low > 255) return false;
  out = I2cBaud{static_cast<uint8_t>(high), static_cast<uint8_t>(low)};
  return true;
}

hal::Status SercomI2c::init(I2cSpeed speed, uint32_t rise_ns) {
  ready_ = false;
  I2cBaud baud{};
  if (!i2c_baud_for(ref_hz_, speed, rise_ns, baud)) return hal::Status::invalid_argument;
  regs_.CTRLA = sercom::kCtrlaSwrst;
  if (!wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusySwrst) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  if (!port_set_function(port_, pins_.sda, pins_.function, true) ||
      !port_set_function(port_, pins_.scl, pins_.function, true))
    return hal::Status::invalid_argument;
  // SPEED 0 (standard and fast mode), smart mode off, no SCL low time-out
  // (it would need GCLK_SERCOM_SLOW; every wait here is bounded instead).
  regs_.CTRLA = sercom::ctrla_mode(sercom::kModeI2cMaster) |
                (i2cm::kSdahold450ns << i2cm::kCtrlaSdaholdShift);
  regs_.CTRLB = 0;
  regs_.BAUD = baud.baud | (static_cast<uint32_t>(baud.baudlow) << i2cm::kBaudLowShift);
  if (!set_enabled(true)) return hal::Status::timeout;
  // After enable BUSSTATE is "unknown" until forced or a STOP is seen.
  if (const hal::Status s = force_idle(); s != hal::Status::ok) return s;
  ready_ = true;
  return hal::Status::ok;
}

hal::Status SercomI2c::transfer(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                                size_t rlen) {
  if (addr > 0x7F || (wlen > 0 && wdata == nullptr) || (rlen > 0 && rdata == nullptr))
    return hal::Status::invalid_argument;
  if (!ready_) return hal::Status::io_error;
  if (const hal::Status s = ensure_idle(); s != hal::Status::ok) return s;
  return run(addr, wdata, wlen, rdata, rlen);
}

hal::Status SercomI2c::run(uint8_t addr, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                           size_t rlen) {
  const auto addr_w = static_cast<uint8_t>(addr << 1);
  if (wlen > 0 || rlen == 0) {
    if (const hal::Status s = start(addr_w, i2cm::kIntMb); s != hal::Status::ok) return s;
    for (size_t i = 0; i < wlen; ++i) {
      if (const hal::Status s = write_byte(wdata[i]); s != hal::Status::ok) return s;
    }
    if (rlen == 0) return stop();
  }
  // A repeated start when the write phase left us owning the bus.
  if (const hal::Status s = start(static_cast<uint8_t>(addr_w | 1u), i2cm::kIntSb); s != hal::Status::ok)
    return s;
  for (size_t i = 0; i < rlen; ++i) {
    rdata[i] = static_cast<uint8_t>(regs_.DATA & 0xFFu);  // no bus action: smart mode is off
    if (i + 1 == rlen) return command(i2cm::kCmdStop, true);  // NACK the last byte, then STOP
    if (const hal::Status s = command(i2cm::kCmdByteRead, false); s != hal::Status::ok) return s;
    if (const hal::Status s = await(i2cm::kIntSb); s != hal::Status::ok) return s;
  }
  return hal::Status::ok;
}

hal::Status SercomI2c::ensure_idle() {
  switch (i2cm::busstate(regs_.STATUS)) {
    case i2cm::kBusIdle: return hal::Status::ok;
    case i2cm::kBusUnknown: return force_idle();
    case i2cm::kBusOwner: return stop();  // a previous transaction kept the bus
    default: break;
  }
  // BUSY: another master, or a line held low since the last transaction.
  ++bus_errors_;
  return recover_bus() ? hal::Status::ok : hal::Status::bus_error;
}

hal::Status SercomI2c::sync_sysop() {
  if (wait_until([&] { return (regs_.SYNCBUSY & i2cm::kSyncbusySysop) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::ok;
  return hal::Status::timeout;
}

hal::Status SercomI2c::start(uint8_t addr_rw, uint8_t expect) {
  regs_.ADDR = addr_rw;  // START, or repeated START when we own the bus
  if (sync_sysop() != hal::Status::ok) return fail(hal::Status::timeout);
  return await(expect);
}

hal::Status SercomI2c::write_byte(uint8_t byte) {
  regs_.DATA = byte;
  if (sync_sysop() != hal::Status::ok) return fail(hal::Status::timeout);
  return await(i2cm::kIntMb);
}

hal::Status SercomI2c::command(uint32_t cmd, bool nack) {
  regs_.CTRLB = (nack ? i2cm::kCtrlbAckactNack : 0u) | (cmd << i2cm::kCtrlbCmdShift);
  if (sync_sysop() != hal::Status::ok) return fail(hal::Status::timeout);
  return hal::Status::ok;
}

hal::Status SercomI2c::stop() { return command(i2cm::kCmdStop, false); }

hal::Status SercomI2c::await(uint8_t expect) {
  if (!wait_until([&] { return (regs_.INTFLAG & kBusFlags) != 0; }, polls_for_us(kByteTimeoutUs),
                  hook_))
    return fail(hal::Status::timeout);
  const uint16_t status = regs_.STATUS;
  if ((status & kErrorBits) != 0) return fail(hal::Status::bus_error);
  const uint8_t flags = regs_.INTFLAG;
  if ((flags & i2cm::kIntMb) != 0 && (status & i2cm::kStatusRxnack) != 0) {
    ++nacks_;
    (void)stop();
    return hal::Status::nack;
  }
  // MB without NACK where a read byte was due (or the reverse): protocol fault.
  if ((flags & expect) == 0) return fail(hal::Status::bus_error);
  return hal::Status::ok;
}

hal::Status SercomI2c::fail(hal::Status why) {
  if (why == hal::Status::timeout) {
    ++timeouts_;
  } else {
    ++bus_errors_;
  }
  return recover_bus() ? why : hal::Status::bus_error;
}

hal::Status SercomI2c::force_idle() {
  regs_.STATUS = kBusstateIdle;
  return sync_sysop();
}

bool SercomI2c::set_enabled(bool enabled) {
  regs_.CTRLA = enabled ? (regs_.CTRLA | sercom::kCtrlaEnable) : (regs_.CTRLA & ~sercom::kCtrlaEnable);
  return wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusyEnable) == 0; }, kIoSyncPolls,
                    hook_);
}

bool SercomI2c::line_high(PinId pin) const {
  return (port_.GROUP[pin.group].IN & (1u << pin.pin)) != 0;
}

void SercomI2c::drive_low(PinId pin) { port_.GROUP[pin.group].DIRSET = 1u << pin.pin; }

void SercomI2c::release(PinId pin) { port_.GROUP[pin.group].DIRCLR = 1u << pin.pin; }

// A released SCL rises unless a slave stretches the clock; wait for it, bounded.
bool SercomI2c::scl_rises() {
  for (uint32_t waited = 0; waited < kSclStretchUs; waited += kRecoveryHalfPeriodUs) {
    if (line_high(pins_.scl)) return true;
    delay_(kRecoveryHalfPeriodUs);
  }
  return line_high(pins_.scl);
}

bool SercomI2c::recover_bus() {
  if (!pin_valid(pins_.sda) || !pin_valid(pins_.scl)) return false;
  ++recoveries_;
  (void)set_enabled(false);
  const PinId lines[] = {pins_.sda, pins_.scl};
  for (const PinId p : lines) {
    regs::PortGroup& g = port_.GROUP[p.group];
    g.PINCFG[p.pin] = regs::port::kPincfgInen;  // PORT owns the pin, input buffer on
    g.OUTCLR = 1u << p.pin;                      // so "output" means "pulled low"
    g.DIRCLR = 1u << p.pin;
  }
  const uint32_t half = kRecoveryHalfPeriodUs;
  delay_(half);
  // A slave stuck mid-byte holds SDA low; each SCL pulse shifts out one of
  // its bits, so at most 9 free it (8 data bits and the ACK). A clock held
  // low by a slave cannot be pulsed: stop at once.
  bool scl_free = scl_rises();
  for (uint32_t i = 0; i < kRecoveryPulses && scl_free && !line_high(pins_.sda); ++i) {
    drive_low(pins_.scl);
    delay_(half);
    release(pins_.scl);
    delay_(half);
    ++recovery_pulses_;
    scl_free = scl_rises();
  }
  if (!scl_free) ++scl_held_;
  // STOP: SDA rises while SCL is high, and every slave resets its state.
  drive_low(pins_.scl);
  delay_(half);
  drive_low(pins_.sda);
  delay_(half);
  release(pins_.scl);
  delay_(half);
  release(pins_.sda);
  delay_(half);
  const bool freed = line_high(pins_.sda) && line_high(pins_.scl);

  (void)port_set_function(port_, pins_.sda, pins_.function, true);
  (void)port_set_function(port_, pins_.scl, pins_.function, true);
  (void)set_enabled(true);
  regs_.STATUS = kErrorBits | kBusstateIdle;  // clear ARBLOST/BUSERR, force idle
  (void)sync_sysop();
  if (!freed) ++recovery_failures_;
  return freed;
}

}  // namespace swarmsat::bsp
