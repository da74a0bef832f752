// Register access for bsp_samd51. Each peripheral is a struct of volatile
// registers laid out at their datasheet offsets (checked by static_assert in
// its header). Drivers take a reference to such a block, never an absolute
// address, so a host test can hand them an ordinary RAM block and read back
// what they wrote; only the board composition (board.cpp) names addresses.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp {

template <typename Block>
Block& block_at(uintptr_t address) {
  return *reinterpret_cast<Block*>(address);  // NOLINT(performance-no-int-to-ptr)
}

// Called on every iteration of a bounded hardware wait. On the board it is
// empty; a host test installs one to play the hardware (set a flag after N
// polls, clear SYNCBUSY, raise an error bit).
struct PollHook {
  void (*fn)(void* ctx) = nullptr;
  void* ctx = nullptr;
  void operator()() const {
    if (fn) fn(ctx);
  }
};

// Every wait on hardware is bounded: polls `done` at most `limit` times and
// reports whether it became true. Limits are chosen per wait from the
// datasheet's worst case at 120 MHz (a loop turn is >= 4 cycles).
template <typename Pred>
bool wait_until(Pred done, uint32_t limit, const PollHook& hook) {
  for (uint32_t i = 0; i < limit; ++i) {
    if (done()) return true;
    hook();
  }
  return done();
}

}  // namespace swarmsat::bsp
