#include "firmware/tasks/health_task.hpp"

namespace swarmsat::tasks {

void HealthTask::run(const core::RunContext& ctx) {
  board_.watchdog.kick();
  ++tlm_.watchdog_kicks;

  uint32_t worst = 0;
  for (core::TaskId id = 0; id < sched_.size(); ++id)
    if (sched_.stats(id).worst_us > worst) worst = sched_.stats(id).worst_us;
  tlm_.worst_run_us = worst;
  tlm_.total_overruns = sched_.total_overruns();
  tlm_.cpu_permille =
      ctx.now_us ? static_cast<uint32_t>(sched_.total_busy_us() * 1000 / ctx.now_us) : 0;
}

}  // namespace swarmsat::tasks
