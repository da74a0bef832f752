// ARM CMSDK APB UART (UART0 at 0x40004000 on the mps2-an386): the standalone
// console, which QEMU connects to its stdio with -nographic.
//
// Polled, no interrupts: the standalone modes only print a few lines, and
// QEMU holds received bytes back until the guest has read the one-byte
// holding register, so nothing is lost by polling. rx_event() is therefore 0
// (no wake source). The simulator's console goes over the wire instead
// (sim mode), because QEMU feeds a CMSDK UART only ~8 KB/s host->guest.
#pragma once
#include <cstddef>
#include <cstdint>

#include "hal/uart.hpp"

namespace swarmsat::bsp_qemu {

class CmsdkUart final : public hal::Uart {
 public:
  static constexpr uintptr_t kUart0Base = 0x40004000;

  CmsdkUart(uintptr_t base, uint32_t pclk_hz, uint32_t baud);

  // Waits at most one bounded poll per byte for room in the transmitter;
  // bytes that find none are dropped, counted and reported as overflow.
  hal::Status write(const uint8_t* data, size_t len) override;
  size_t read(uint8_t* out, size_t cap) override;
  uint32_t rx_overruns() const override { return rx_overruns_; }
  hal::EventMask rx_event() const override { return 0; }

  uint32_t tx_dropped() const { return tx_dropped_; }

 private:
  uintptr_t base_;
  uint32_t rx_overruns_ = 0;
  uint32_t tx_dropped_ = 0;
};

// For fault handlers, which must not trust any object: enables UART0's
// transmitter and writes the bytes with the same bounded polling.
void uart0_panic_write(const uint8_t* data, size_t len);

}  // namespace swarmsat::bsp_qemu
