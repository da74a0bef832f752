// A vector with its capacity fixed at compile time: no heap. push_back on a
// full vector fails and returns false instead of growing.
#pragma once
#include <cstddef>

namespace swarmsat {

template <typename T, size_t N>
class FixedVector {
 public:
  bool push_back(const T& v) {
    if (size_ == N) return false;
    items_[size_++] = v;
    return true;
  }
  void pop_back() {
    if (size_) --size_;
  }
  void clear() { size_ = 0; }
  size_t size() const { return size_; }
  static constexpr size_t capacity() { return N; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }
  T& operator[](size_t i) { return items_[i]; }
  const T& operator[](size_t i) const { return items_[i]; }
  T* begin() { return items_; }
  T* end() { return items_ + size_; }
  const T* begin() const { return items_; }
  const T* end() const { return items_ + size_; }

 private:
  T items_[N]{};
  size_t size_ = 0;
};

// A FIFO ring of fixed capacity. push on a full ring fails (the caller counts
// the loss); the oldest data is never overwritten silently.
template <typename T, size_t N>
class RingBuffer {
 public:
  bool push(const T& v) {
    if (count_ == N) return false;
    items_[(head_ + count_) % N] = v;
    ++count_;
    return true;
  }
  bool pop(T& out) {
    if (count_ == 0) return false;
    out = items_[head_];
    head_ = (head_ + 1) % N;
    --count_;
    return true;
  }
  const T& front() const { return items_[head_]; }
  size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  bool full() const { return count_ == N; }
  static constexpr size_t capacity() { return N; }
  void clear() { head_ = count_ = 0; }

 private:
  T items_[N]{};
  size_t head_ = 0;
  size_t count_ = 0;
};

}  // namespace swarmsat
