// The two callbacks the board hands to the bus and pin drivers, and the poll
// budget rule shared by their bounded waits.
//  - DelayUs: a real microsecond delay on the board (from its time base); a
//    host test counts the calls and plays the hardware in them.
//  - EventSink: how an interrupt handler raises wake-up bits in the board's
//    pending-events word (WfiPower::raise on the PyCubed board).
#pragma once
#include <cstdint>

#include "hal/clock.hpp"
#include "hal/status.hpp"

namespace swarmsat::bsp {

struct DelayUs {
  void (*fn)(void* ctx, uint32_t us) = nullptr;
  void* ctx = nullptr;
  void operator()(uint32_t us) const {
    if (fn) fn(ctx, us);
  }
};

struct EventSink {
  void (*fn)(void* ctx, hal::EventMask events) = nullptr;
  void* ctx = nullptr;
  void operator()(hal::EventMask events) const {
    if (fn && events != 0) fn(ctx, events);
  }
};

// A register poll costs at least 4 cycles at 120 MHz (mmio.hpp), so this many
// polls last at least `us` microseconds. Polls through the APB bridge are
// slower, which only makes a bounded wait longer, never shorter.
inline constexpr uint32_t kPollsPerUs = 30;
constexpr uint32_t polls_for_us(uint32_t us) { return us * kPollsPerUs; }

// Synchronisation of a SERCOM/EIC/ADC register write takes a few cycles of
// the slowest clock involved (32 kHz for the EIC on ULP32K): 1 ms is ample.
inline constexpr uint32_t kIoSyncPolls = polls_for_us(1000);

// The board's DelayUs: spins on its microsecond clock. Also bounded by a poll
// count, so a clock that stopped (unclocked timer) cannot hang it.
inline void spin_on_clock(void* clock, uint32_t us) {
  auto& c = *static_cast<hal::Clock*>(clock);
  const uint64_t start = c.now_us();
  const uint64_t limit = static_cast<uint64_t>(us) * kPollsPerUs + 1;
  for (uint64_t i = 0; i < limit && c.now_us() - start < us; ++i) {
  }
}
inline DelayUs delay_on(hal::Clock& clock) { return DelayUs{&spin_on_clock, &clock}; }

}  // namespace swarmsat::bsp
