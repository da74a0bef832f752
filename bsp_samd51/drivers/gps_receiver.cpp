#include "bsp_samd51/drivers/gps_receiver.hpp"

#include <cstddef>

#include "bsp_samd51/drivers/clock_init.hpp"

namespace swarmsat::bsp {
namespace {

// The SERCOM's interrupt lines in use, from its first (hardware-facts §6.2):
// 0 = DRE, 2 = RXC, 3 = ERROR (and the rest); 1 = TXC is never enabled.
constexpr uint32_t kLines[] = {0, 2, 3};
constexpr size_t kLineCount = sizeof(kLines) / sizeof(kLines[0]);

}  // namespace

hal::Status GpsUart::start(const GpsUartClocking& c) {
  const hal::Status clocked = connect_sercom(c.mclk, c.gclk, wiring_.sercom, c.generator, hook_);
  if (clocked != hal::Status::ok) return clocked;
  const hal::Status started = usart_.init(wiring_.baud, false);
  if (started != hal::Status::ok) return started;
  uint32_t irqs[kLineCount] = {};
  for (size_t i = 0; i < kLineCount; ++i) irqs[i] = wiring_.sercom.irq_first + kLines[i];
  regs::nvic_enable_all(c.nvic, irqs, kLineCount, c.priority);
  return hal::Status::ok;
}

void GpsPowerSwitch::write(bool on) {
  // Held before the receiver can send its first byte, released only once
  // it cannot send another.
  if (on) sleep_.hold_out_of_standby(true);
  pin_.write(on);
  if (!on) sleep_.hold_out_of_standby(false);
}

}  // namespace swarmsat::bsp
