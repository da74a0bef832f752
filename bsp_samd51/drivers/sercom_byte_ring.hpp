// A single-producer single-consumer byte ring between an interrupt handler
// and a task (USART RX: the ISR produces; TX: the task produces). Indices
// run freely and are published with release/acquire, so the other side
// never sees an index before the byte it covers.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp {

template <size_t N>
class ByteRing {
  static_assert(N > 0 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::atomic<uint32_t>::is_always_lock_free);

 public:
  static constexpr size_t kCapacity = N;

  // Producer side.
  bool push(uint8_t byte) {
    const uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) return false;
    buf_[head % N] = byte;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side.
  bool pop(uint8_t& byte) {
    const uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == tail) return false;
    byte = buf_[tail % N];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  bool empty() const { return size() == 0; }

 private:
  uint8_t buf_[N] = {};
  std::atomic<uint32_t> head_{0};
  std::atomic<uint32_t> tail_{0};
};

}  // namespace swarmsat::bsp
