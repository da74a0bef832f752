#include "bsp_samd51/drivers/qspi_spi.hpp"

namespace swarmsat::bsp {
namespace {

namespace q = regs::qspi;

bool optional_pin_ok(PinId p) { return p == kNoPin || pin_valid(p); }

}  // namespace

uint32_t QspiSpi::ctrlb_for(uint32_t ahb_hz) {
  // MODE 0 = SPI, DATALEN 0 = 8 bits, DLYBCT 0, WDRBT: no shift before the
  // previous answer was read.
  return q::kCtrlbWdrbt | q::ctrlb_csmode(q::kCsmodeLastxfer) |
         q::ctrlb_dlycs(qspi_dlycs_for(ahb_hz, kCsIdleNs));
}

uint32_t QspiSpi::baud_reg_for(SpiMode mode, uint8_t baud) {
  const auto m = static_cast<uint8_t>(mode);
  uint32_t v = q::baud_baud(baud);  // DLYBS 0: half an SCK period after CS falls
  if ((m & 0x2u) != 0) v |= q::kBaudCpol;
  if ((m & 0x1u) != 0) v |= q::kBaudCpha;
  return v;
}

hal::Status QspiSpi::init(const SpiConfig& config) {
  initialized_ = false;
  ready_ = false;
  if (!pin_valid(pins_.mosi) || !pin_valid(pins_.miso) || !pin_valid(pins_.sck) || !pin_valid(pins_.cs) ||
      !optional_pin_ok(pins_.wp) || !optional_pin_ok(pins_.hold))
    return hal::Status::invalid_argument;
  uint8_t baud = 0;
  if (!qspi_baud_for(ahb_hz_, config.clock_hz, baud)) return hal::Status::invalid_argument;
  config_ = config;
  baud_ = baud;
  sck_hz_ = qspi_sck_hz(ahb_hz_, baud);
  // One character is 8 clocks; allow four character times plus 10 us of bus latency.
  const uint32_t byte_us = (8u * 1000000u + sck_hz_ - 1) / sck_hz_;
  byte_polls_ = polls_for_us(4 * byte_us + 10);

  // /WP, /HOLD and CS high (CS until the peripheral owns it), each high
  // before it is driven, one OUTSET/DIRSET per group.
  PinId high[3] = {pins_.cs};
  size_t n = 1;
  if (pin_valid(pins_.wp)) high[n++] = pins_.wp;
  if (pin_valid(pins_.hold)) high[n++] = pins_.hold;
  if (const hal::Status s = park_chip_selects(port_, high, n); s != hal::Status::ok) return s;
  initialized_ = true;

  if (const hal::Status s = configure(); s != hal::Status::ok) return s;
  (void)port_set_function(port_, pins_.mosi, pins_.function, false);
  (void)port_set_function(port_, pins_.miso, pins_.function, true);
  (void)port_set_function(port_, pins_.sck, pins_.function, false);
  (void)port_set_function(port_, pins_.cs, pins_.function, false);
  return hal::Status::ok;
}

hal::Status QspiSpi::configure() {
  ready_ = false;
  regs_.CTRLA = q::kCtrlaSwrst;
  if (!wait_until([&] { return (regs_.CTRLA & q::kCtrlaSwrst) == 0; }, kIoSyncPolls, hook_)) {
    ++counters_.timeouts;
    return hal::Status::timeout;
  }
  regs_.INTENCLR = q::kIntAll;  // polled: no interrupt
  regs_.CTRLB = ctrlb_for(ahb_hz_);
  regs_.BAUD = baud_reg_for(config_.mode, baud_);
  regs_.CTRLA = q::kCtrlaEnable;
  if (!wait_until([&] { return (regs_.STATUS & q::kStatusEnable) != 0; }, kIoSyncPolls, hook_)) {
    ++counters_.timeouts;
    return hal::Status::timeout;
  }
  ready_ = true;
  return hal::Status::ok;
}

bool QspiSpi::wait_flag(uint32_t flag) {
  if (wait_until([&] { return (regs_.INTFLAG & flag) != 0; }, byte_polls_, hook_)) return true;
  ++counters_.timeouts;
  return false;
}

// A wait ran out in the middle of a frame: ask for chip select to rise (the
// flash then ignores the unfinished command; a program or erase only starts
// on a complete one) and reset the peripheral before the next frame.
hal::Status QspiSpi::abort_frame() {
  regs_.CTRLA = q::kCtrlaEnable | q::kCtrlaLastxfer;
  ready_ = false;
  return hal::Status::timeout;
}

hal::Status QspiSpi::transfer(const uint8_t* tx, uint8_t* rx, size_t len) {
  if (!initialized_) return hal::Status::io_error;
  if (len == 0) return hal::Status::ok;
  if (!ready_) {
    ++counters_.resets;
    if (const hal::Status s = configure(); s != hal::Status::ok) return s;
  }
  // An answer left from an aborted frame would block the first character
  // (WDRBT) or shift every answer by one; old flags would end this one early.
  if ((regs_.INTFLAG & q::kIntRxc) != 0) (void)regs_.RXDATA;
  regs_.INTFLAG = q::kIntCsrise | q::kIntError;
  ++counters_.transfers;
  for (size_t i = 0; i < len; ++i) {
    if (!wait_flag(q::kIntDre)) return abort_frame();
    // Chip select rises after the character written next (datasheet: set
    // LASTXFER before writing the last data into TXDATA).
    if (i + 1 == len) regs_.CTRLA = q::kCtrlaEnable | q::kCtrlaLastxfer;
    regs_.TXDATA = tx != nullptr ? tx[i] : 0x00u;
    if (!wait_flag(q::kIntRxc)) return abort_frame();
    const auto byte = static_cast<uint8_t>(regs_.RXDATA & 0xFFu);
    if (rx != nullptr) rx[i] = byte;
  }
  // CSRISE: the last bit is out and chip select is high again.
  if (!wait_flag(q::kIntCsrise)) return abort_frame();
  const bool overrun = (regs_.INTFLAG & q::kIntError) != 0;
  regs_.INTFLAG = q::kIntCsrise | q::kIntError;
  if (overrun) {
    ++counters_.overruns;
    return hal::Status::io_error;
  }
  return hal::Status::ok;
}

hal::Status QspiSpi::poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask,
                          uint8_t value, uint32_t interval_us, uint32_t timeout_us) {
  if (!initialized_) return hal::Status::io_error;
  return spi_poll_bounded(*this, sck_hz_, delay_, tx, rx, len, index, mask, value, interval_us, timeout_us);
}

}  // namespace swarmsat::bsp
