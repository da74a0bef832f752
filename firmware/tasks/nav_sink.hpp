// Where the nav task's estimates go (the flight log), kept apart from the
// task so the log does not depend on the GPS driver.
#pragma once
#include <cstdint>

#include "firmware/log/log_record.hpp"

namespace swarmsat::tasks {

class NavSink {
 public:
  virtual void on_nav_state(const flight_log::NavStateRecord& r, uint64_t now_us) = 0;

 protected:
  ~NavSink() = default;
};

}  // namespace swarmsat::tasks
