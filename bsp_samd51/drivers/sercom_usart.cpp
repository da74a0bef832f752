#include "bsp_samd51/drivers/sercom_usart.hpp"

namespace swarmsat::bsp {
namespace {

namespace sercom = regs::sercom;
namespace usart = regs::usart;

constexpr uint16_t kRxErrorBits = usart::kStatusFerr | usart::kStatusPerr;

}  // namespace

hal::Status SercomUsart::init(uint32_t baud_hz, bool run_in_standby) {
  ready_ = false;
  uint16_t baud = 0;
  if (!usart_baud_for(ref_hz_, baud_hz, baud)) return hal::Status::invalid_argument;
  regs_.CTRLA = sercom::kCtrlaSwrst;
  if (!wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusySwrst) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  if (!port_set_function(port_, pins_.tx, pins_.function, false) ||
      !port_set_function(port_, pins_.rx, pins_.function, true))
    return hal::Status::invalid_argument;
  // Internal clock, asynchronous, 16x arithmetic sampling (SAMPR 0), no
  // parity (FORM 0), LSB first.
  uint32_t ctrla = sercom::ctrla_mode(sercom::kModeUsartInternalClock) | usart::kCtrlaDordLsbFirst |
                   (static_cast<uint32_t>(pins_.txpo & 0x3u) << usart::kCtrlaTxpoShift) |
                   (static_cast<uint32_t>(pins_.rxpo & 0x3u) << usart::kCtrlaRxpoShift);
  if (run_in_standby) ctrla |= sercom::kCtrlaRunstdby;
  regs_.CTRLA = ctrla;
  regs_.CTRLB = usart::kCtrlbTxen | usart::kCtrlbRxen;  // CHSIZE 0: 8 bits, one stop bit
  if (!wait_until([&] { return (regs_.SYNCBUSY & usart::kSyncbusyCtrlb) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  regs_.BAUD = baud;
  regs_.INTENSET = usart::kIntRxc | usart::kIntError;
  regs_.CTRLA = ctrla | sercom::kCtrlaEnable;
  if (!wait_until([&] { return (regs_.SYNCBUSY & sercom::kSyncbusyEnable) == 0; }, kIoSyncPolls, hook_))
    return hal::Status::timeout;
  ready_ = true;
  return hal::Status::ok;
}

hal::Status SercomUsart::write(const uint8_t* data, size_t len) {
  if (len > 0 && data == nullptr) return hal::Status::invalid_argument;
  if (!ready_) return hal::Status::io_error;
  size_t queued = 0;
  while (queued < len && tx_.push(data[queued])) ++queued;
  if (queued > 0) regs_.INTENSET = usart::kIntDre;  // the DRE handler drains the ring
  if (queued < len) {
    tx_dropped_ += static_cast<uint32_t>(len - queued);
    return hal::Status::overflow;
  }
  return hal::Status::ok;
}

size_t SercomUsart::read(uint8_t* out, size_t cap) {
  if (out == nullptr) return 0;
  size_t n = 0;
  while (n < cap && rx_.pop(out[n])) ++n;
  return n;
}

void SercomUsart::on_rx_interrupt() {
  // STATUS describes the character now at the head of the FIFO: read it first.
  const uint16_t status = regs_.STATUS;
  const uint16_t errors = status & (kRxErrorBits | usart::kStatusBufovf);
  if ((status & usart::kStatusBufovf) != 0) hw_overruns_ = hw_overruns_ + 1;
  if (errors != 0) regs_.STATUS = errors;  // write 1 to clear
  const uint8_t flags = regs_.INTFLAG;
  if ((flags & usart::kIntError) != 0) regs_.INTFLAG = usart::kIntError;
  if ((flags & usart::kIntRxc) != 0) {
    const auto byte = static_cast<uint8_t>(regs_.DATA & 0xFFu);  // clears RXC
    if ((status & kRxErrorBits) != 0) {
      rx_errors_ = rx_errors_ + 1;  // a garbled character is dropped, not parsed
    } else if (!rx_.push(byte)) {
      ring_overruns_ = ring_overruns_ + 1;
    }
  }
  if (!rx_.empty()) sink_(rx_event_);
}

void SercomUsart::on_tx_interrupt() {
  if ((regs_.INTFLAG & usart::kIntDre) == 0) return;
  uint8_t byte = 0;
  if (tx_.pop(byte)) regs_.DATA = byte;
  // DRE stays set while DATA is empty: stop the interrupt once nothing is left.
  if (tx_.empty()) regs_.INTENCLR = usart::kIntDre;
}

}  // namespace swarmsat::bsp
