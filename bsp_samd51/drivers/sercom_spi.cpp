#include "bsp_samd51/drivers/sercom_spi.hpp"

namespace swarmsat::bsp {
namespace {

namespace sercom = regs::sercom;
namespace spi = regs::spi;

// The receive FIFO holds at most two bytes plus the shift register.
constexpr int kRxFlushReads = 4;

}  // namespace

uint32_t SercomSpiBus::ctrla_for(const SpiPins& pins, SpiMode mode) {
  const auto m = static_cast<uint8_t>(mode);
  uint32_t ctrla = sercom::ctrla_mode(sercom::kModeSpiMaster) |
                   (static_cast<uint32_t>(pins.dopo & 0x3u) << spi::kCtrlaDopoShift) |
                   (static_cast<uint32_t>(pins.dipo & 0x3u) << spi::kCtrlaDipoShift);
  if ((m & 0x2u) != 0) ctrla |= spi::kCtrlaCpol;
  if ((m & 0x1u) != 0) ctrla |= spi::kCtrlaCpha;
  return ctrla;  // FORM 0 (SPI frame), DORD 0 (MSB first)
}

hal::Status SercomSpiBus::init(const SpiConfig& initial) {
  initialized_ = false;
  ready_ = false;
  regs_.CTRLA = sercom::kCtrlaSwrst;
  if (!wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusySwrst) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  if (!port_set_function(port_, pins_.mosi, pins_.function, false) ||
      !port_set_function(port_, pins_.sck, pins_.function, false) ||
      !port_set_function(port_, pins_.miso, pins_.function, true))
    return hal::Status::invalid_argument;
  regs_.CTRLB = spi::kCtrlbRxen;  // CHSIZE 0: 8-bit; hardware SS off (MSSEN 0)
  if (!wait_until([&] { return (regs_.SYNCBUSY & spi::kSyncbusyCtrlb) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  initialized_ = true;
  return apply(initial);
}

hal::Status SercomSpiBus::select(const SpiConfig& config) {
  if (!initialized_) return hal::Status::io_error;
  if (ready_ && config == current_) return hal::Status::ok;
  return apply(config);
}

hal::Status SercomSpiBus::apply(const SpiConfig& config) {
  uint8_t baud = 0;
  if (!spi_baud_for(ref_hz_, config.clock_hz, baud)) return hal::Status::invalid_argument;
  ready_ = false;
  regs_.CTRLA = regs_.CTRLA & ~sercom::kCtrlaEnable;
  if (!wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusyEnable) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  const uint32_t ctrla = ctrla_for(pins_, config.mode);
  regs_.CTRLA = ctrla;
  regs_.BAUD = baud;
  regs_.CTRLA = ctrla | sercom::kCtrlaEnable;
  if (!wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusyEnable) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  current_ = config;
  sck_hz_ = spi_sck_hz(ref_hz_, baud);
  // One byte is 8 clocks; allow four byte times plus 10 us of bus latency.
  const uint32_t byte_us = (8u * 1000000u + sck_hz_ - 1) / sck_hz_;
  byte_polls_ = polls_for_us(4 * byte_us + 10);
  ready_ = true;
  return hal::Status::ok;
}

bool SercomSpiBus::wait_flag(uint8_t flag) {
  if (wait_until([&] { return (regs_.INTFLAG & flag) != 0; }, byte_polls_, hook_)) return true;
  ++timeouts_;
  return false;
}

hal::Status SercomSpiBus::exchange(const uint8_t* tx, uint8_t* rx, size_t len) {
  if (!ready_) return hal::Status::io_error;
  // A byte left from an aborted transfer would shift every answer by one.
  for (int i = 0; i < kRxFlushReads && (regs_.INTFLAG & spi::kIntRxc) != 0; ++i) (void)regs_.DATA;
  for (size_t i = 0; i < len; ++i) {
    if (!wait_flag(spi::kIntDre)) return hal::Status::timeout;
    regs_.DATA = tx != nullptr ? tx[i] : 0x00u;
    if (!wait_flag(spi::kIntRxc)) return hal::Status::timeout;
    const auto byte = static_cast<uint8_t>(regs_.DATA & 0xFFu);
    if (rx != nullptr) rx[i] = byte;
  }
  // TXC: the last bit has left the shift register, so chip select may rise.
  if (len > 0 && !wait_flag(spi::kIntTxc)) return hal::Status::timeout;
  return hal::Status::ok;
}

hal::Status park_chip_selects(regs::Port& port, const PinId* chip_selects, size_t count) {
  // One OUTSET and one DIRSET per group: the lines rise together, each is
  // high before it is driven (the configuration PortGpio gives an output).
  uint32_t masks[regs::kPortGroups] = {};
  hal::Status result = hal::Status::ok;
  for (size_t i = 0; i < count; ++i) {
    const PinId p = chip_selects[i];
    if (!pin_valid(p)) {
      result = hal::Status::invalid_argument;
      continue;
    }
    masks[p.group] |= 1u << p.pin;
  }
  for (uint32_t g = 0; g < regs::kPortGroups; ++g) {
    if (masks[g] == 0) continue;
    regs::PortGroup& group = port.GROUP[g];
    group.OUTSET = masks[g];
    for (uint8_t pin = 0; pin < 32; ++pin) {
      if ((masks[g] & (1u << pin)) != 0) group.PINCFG[pin] = regs::port::kPincfgInen;  // plain PORT pin
    }
    group.DIRSET = masks[g];
  }
  return result;
}

hal::Status SercomSpiDevice::init() {
  cs_.write(true);
  return cs_.configure(hal::PinMode::output, hal::Edge::none);
}

hal::Status SercomSpiDevice::transfer(const uint8_t* tx, uint8_t* rx, size_t len) {
  if (len == 0) return hal::Status::ok;
  if (const hal::Status s = bus_.select(config_); s != hal::Status::ok) return s;
  cs_.write(false);
  const hal::Status s = bus_.exchange(tx, rx, len);
  cs_.write(true);
  return s;
}

hal::Status SercomSpiDevice::poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index,
                                  uint8_t mask, uint8_t value, uint32_t interval_us,
                                  uint32_t timeout_us) {
  if (rx == nullptr || index >= len) return hal::Status::invalid_argument;
  if (const hal::Status s = bus_.select(config_); s != hal::Status::ok) return s;
  return spi_poll_bounded(*this, bus_.clock_hz(), delay_, tx, rx, len, index, mask, value, interval_us,
                          timeout_us);
}

hal::Status spi_poll_bounded(hal::SpiDevice& dev, uint32_t clock_hz, const DelayUs& delay, const uint8_t* tx,
                             uint8_t* rx, size_t len, size_t index, uint8_t mask, uint8_t value,
                             uint32_t interval_us, uint32_t timeout_us) {
  if (rx == nullptr || index >= len) return hal::Status::invalid_argument;
  if (clock_hz == 0) return hal::Status::io_error;
  const uint32_t interval = interval_us == 0 ? 1 : interval_us;
  const uint64_t transfer_us = (8ull * len * 1000000ull + clock_hz - 1) / clock_hz;
  uint64_t spent_us = 0;
  for (;;) {  // each turn spends at least 1 us of the budget, so it ends
    if (const hal::Status s = dev.transfer(tx, rx, len); s != hal::Status::ok) return s;
    spent_us += transfer_us;
    if ((rx[index] & mask) == value) return hal::Status::ok;
    if (spent_us + interval > timeout_us) return hal::Status::timeout;
    delay(interval);
    spent_us += interval;
  }
}

}  // namespace swarmsat::bsp
