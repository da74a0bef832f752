#include "firmware/app/power_policy.hpp"

namespace swarmsat::app {

void MedianFilter::push(uint32_t v) {
  if (count_ < kMedianWindow) {
    ring_[(head_ + count_) % kMedianWindow] = v;
    ++count_;
    return;
  }
  ring_[head_] = v;  // the oldest makes room
  head_ = static_cast<uint8_t>((head_ + 1) % kMedianWindow);
}

void MedianFilter::drop_oldest() {
  if (count_ == 0) return;
  head_ = static_cast<uint8_t>((head_ + 1) % kMedianWindow);
  --count_;
}

uint32_t MedianFilter::value() const {
  if (count_ == 0) return 0;
  uint32_t v[kMedianWindow] = {};
  for (uint8_t i = 0; i < count_; ++i) v[i] = ring_[(head_ + i) % kMedianWindow];
  for (uint8_t i = 1; i < count_; ++i)  // insertion sort of at most five
    for (uint8_t j = i; j > 0 && v[j - 1] > v[j]; --j) {
      const uint32_t t = v[j];
      v[j] = v[j - 1];
      v[j - 1] = t;
    }
  return v[count_ / 2];
}

PowerPolicy::PowerPolicy(const PowerPolicyConfig& cfg) : cfg_(cfg.valid() ? cfg : PowerPolicyConfig{}) {}

void PowerPolicy::sample(uint64_t now_us, uint32_t battery_mv) {
  last_us_ = now_us;
  filter_.push(battery_mv);
  const uint32_t f = filter_.value();
  if (f < cfg_.enter_mv) {
    if (below_since_us_ == kNone) below_since_us_ = now_us;
  } else {
    below_since_us_ = kNone;
  }
  if (f > cfg_.exit_mv) {
    if (above_since_us_ == kNone) above_since_us_ = now_us;
  } else {
    above_since_us_ = kNone;
  }
  if (low_held()) latched_low_ = true;
  if (high_held()) latched_low_ = false;
}

void PowerPolicy::sample_failed(uint64_t now_us) {
  last_us_ = now_us;
  filter_.drop_oldest();
  // A condition must be seen without a gap to count as held.
  below_since_us_ = kNone;
  above_since_us_ = kNone;
}

PowerDecision PowerPolicy::decide(Mode mode, ModeReason reason) const {
  if (!has_filtered()) return PowerDecision::none;
  switch (mode) {
    case Mode::nominal:
    case Mode::downlink:
      return low_held() ? PowerDecision::enter_low_power : PowerDecision::none;
    case Mode::low_power:
      return reason == ModeReason::battery_low && high_held() ? PowerDecision::leave_low_power
                                                             : PowerDecision::none;
    case Mode::deploy:
    case Mode::safe:
      return PowerDecision::none;
  }
  return PowerDecision::none;
}

}  // namespace swarmsat::app
