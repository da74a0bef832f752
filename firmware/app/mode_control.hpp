#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"
#include "firmware/core/result.hpp"

namespace swarmsat::app {

// What tasks may ask of the mode machine.
class ModeControl {
 public:
  virtual Mode mode() const = 0;
  virtual ModeReason mode_reason() const = 0;
  virtual uint64_t mode_entered_us() const = 0;
  // Refused with invalid_argument when the table forbids the transition.
  virtual Status request_mode(Mode to, ModeReason why) = 0;

 protected:
  ~ModeControl() = default;
};

}  // namespace swarmsat::app
