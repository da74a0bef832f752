#include "bsp_qemu/cmsdk_uart.hpp"

#include "bsp_qemu/mmio.hpp"

namespace swarmsat::bsp_qemu {
namespace {

// Register offsets and bits (ARM CMSDK APB UART, as modelled by QEMU).
constexpr uintptr_t kData = 0x00;
constexpr uintptr_t kState = 0x04;
constexpr uintptr_t kCtrl = 0x08;
constexpr uintptr_t kBaudDiv = 0x10;
constexpr uint32_t kStateTxFull = 1u << 0;
constexpr uint32_t kStateRxFull = 1u << 1;
constexpr uint32_t kStateRxOverrun = 1u << 3;  // write 1 to clear
constexpr uint32_t kCtrlTxEnable = 1u << 0;
constexpr uint32_t kCtrlRxEnable = 1u << 1;

// One byte at 115200 baud is 87 us; at most ~120 MHz and >=3 cycles per poll
// this bound covers it with margin. QEMU's model is never full for long.
constexpr uint32_t kTxPollLimit = 4000;

bool put_byte(uintptr_t base, uint8_t b) {
  for (uint32_t i = 0; i < kTxPollLimit; ++i) {
    if ((reg32(base + kState) & kStateTxFull) == 0) {
      reg32(base + kData) = b;
      return true;
    }
  }
  return false;
}

}  // namespace

CmsdkUart::CmsdkUart(uintptr_t base, uint32_t pclk_hz, uint32_t baud) : base_(base) {
  // The divider must be >= 16 (the model refuses smaller ones); set it before
  // enabling.
  uint32_t div = baud ? pclk_hz / baud : 16;
  if (div < 16) div = 16;
  reg32(base_ + kBaudDiv) = div;
  reg32(base_ + kCtrl) = kCtrlTxEnable | kCtrlRxEnable;
}

hal::Status CmsdkUart::write(const uint8_t* data, size_t len) {
  size_t i = 0;
  for (; i < len; ++i) {
    if (!put_byte(base_, data[i])) break;
  }
  if (i == len) return hal::Status::ok;
  tx_dropped_ += static_cast<uint32_t>(len - i);
  return hal::Status::overflow;
}

size_t CmsdkUart::read(uint8_t* out, size_t cap) {
  const uint32_t state = reg32(base_ + kState);
  if (state & kStateRxOverrun) {
    ++rx_overruns_;
    reg32(base_ + kState) = kStateRxOverrun;
  }
  size_t n = 0;
  while (n < cap && (reg32(base_ + kState) & kStateRxFull)) {
    out[n++] = static_cast<uint8_t>(reg32(base_ + kData));
  }
  return n;
}

void uart0_panic_write(const uint8_t* data, size_t len) {
  const uintptr_t base = CmsdkUart::kUart0Base;
  if (reg32(base + kBaudDiv) < 16) reg32(base + kBaudDiv) = kSysClkHz / 115200;
  reg32(base + kCtrl) = reg32(base + kCtrl) | kCtrlTxEnable;
  for (size_t i = 0; i < len; ++i) {
    if (!put_byte(base, data[i])) return;
  }
}

}  // namespace swarmsat::bsp_qemu
