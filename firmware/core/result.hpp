// Errors as values. Status comes from hal/ so that drivers pass hardware
// results up unchanged; Result<T> carries a value or the reason there is none.
#pragma once
#include <new>
#include <type_traits>
#include <utility>

#include "hal/status.hpp"

namespace swarmsat {

using hal::Status;

template <typename T>
class [[nodiscard]] Result {
  static_assert(std::is_trivially_destructible_v<T> || std::is_nothrow_destructible_v<T>);

 public:
  // Implicit on purpose: `return value;` and `return Status::timeout;` both work.
  // cppcheck-suppress noExplicitConstructor
  Result(const T& v) : ok_(true) { new (&storage_) T(v); }  // NOLINT
  // cppcheck-suppress noExplicitConstructor
  Result(T&& v) : ok_(true) { new (&storage_) T(std::move(v)); }  // NOLINT
  // cppcheck-suppress noExplicitConstructor
  Result(Status s) : ok_(false), status_(s == Status::ok ? Status::invalid_argument : s) {}  // NOLINT
  Result(const Result& o) : ok_(o.ok_), status_(o.status_) {
    if (ok_) new (&storage_) T(*o.ptr());
  }
  Result& operator=(const Result& o) {
    if (this != &o) {
      reset();
      ok_ = o.ok_;
      status_ = o.status_;
      if (ok_) new (&storage_) T(*o.ptr());
    }
    return *this;
  }
  ~Result() { reset(); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  Status status() const { return ok_ ? Status::ok : status_; }
  // Only valid when ok(); a broken invariant otherwise.
  T& value() { return *ptr(); }
  const T& value() const { return *ptr(); }
  T value_or(const T& fallback) const { return ok_ ? *ptr() : fallback; }

 private:
  T* ptr() { return std::launder(reinterpret_cast<T*>(&storage_)); }
  const T* ptr() const { return std::launder(reinterpret_cast<const T*>(&storage_)); }
  void reset() {
    if (ok_) ptr()->~T();
    ok_ = false;
  }
  alignas(T) unsigned char storage_[sizeof(T)] = {};
  bool ok_;
  Status status_ = Status::ok;
};

}  // namespace swarmsat
