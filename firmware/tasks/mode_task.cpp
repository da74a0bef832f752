#include "firmware/tasks/mode_task.hpp"

namespace swarmsat::tasks {

void ModeTask::run(const core::RunContext& ctx) {
  const uint64_t in_mode_us = ctx.now_us - modes_.mode_entered_us();
  switch (modes_.mode()) {
    case app::Mode::deploy:
      if (in_mode_us >= uint64_t{cfg_.deploy_wait_s} * 1000000)
        (void)modes_.request_mode(app::Mode::nominal, app::ModeReason::deploy_timer);
      break;
    case app::Mode::safe:
      // A failed self-test keeps the satellite in safe mode until commanded.
      if (modes_.mode_reason() != app::ModeReason::selftest_failed &&
          in_mode_us >= uint64_t{cfg_.safe_dwell_s} * 1000000)
        (void)modes_.request_mode(app::Mode::nominal, app::ModeReason::safe_dwell_elapsed);
      break;
    default:
      break;
  }
}

}  // namespace swarmsat::tasks
