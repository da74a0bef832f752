// The SAMD51 external interrupt controller: edge detection on EXTINT lines
// 0-15, one wake-up bit per line. The board routes every EIC_n IRQ handler
// to on_interrupt(), which clears the flags it handles and raises their bits
// through the EventSink; the task waiting for that edge is then woken.
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/regs/eic.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "hal/gpio.hpp"
#include "hal/status.hpp"

namespace swarmsat::bsp {

// ULP32K runs in standby and needs no GCLK channel, at the price of up to
// ~3 cycles (~90 us) of synchronous edge latency; GCLK_EIC is faster but its
// generator must be configured (and run in standby for wake-up).
enum class EicClock : uint8_t { gclk, ulp32k };

class Eic {
 public:
  static constexpr uint8_t kLines = regs::eic::kLines;

  Eic(regs::Eic& regs, EventSink sink, PollHook hook = {}) : regs_(regs), sink_(sink), hook_(hook) {}
  Eic(const Eic&) = delete;
  Eic& operator=(const Eic&) = delete;

  // Software reset, clock select, enable. Call once before configure_line.
  hal::Status init(EicClock clock);

  // Sense and filter for one line; `event` is raised on each detected edge.
  // Edge::none disables the line. CONFIG is enable-protected, so the EIC is
  // briefly disabled: configure lines at start-up, not while edges matter.
  hal::Status configure_line(uint8_t line, hal::Edge edge, bool filter, hal::EventMask event);

  // From the EIC_0..EIC_15 IRQ handlers.
  void on_interrupt();

  hal::EventMask line_event(uint8_t line) const { return line < kLines ? events_[line] : 0; }
  uint32_t edges() const { return edges_; }              // flags handled, all lines
  uint32_t spurious_irqs() const { return spurious_; }   // IRQs with no enabled flag set

 private:
  hal::Status set_enabled(bool enabled);

  regs::Eic& regs_;
  EventSink sink_;
  PollHook hook_;
  bool initialized_ = false;
  uint8_t clock_bits_ = 0;  // CTRLA.CKSEL as chosen by init
  volatile uint32_t enabled_lines_ = 0;
  hal::EventMask events_[kLines] = {};
  uint32_t edges_ = 0;
  uint32_t spurious_ = 0;
};

}  // namespace swarmsat::bsp
