#include "firmware/tasks/health_task.hpp"

namespace swarmsat::tasks {

void HealthTask::run(const core::RunContext& ctx) {
  board_.watchdog.kick();
  ++tlm_.watchdog_kicks;

  // The battery changes over minutes; sampling it every few seconds keeps the
  // ADC (and, in simulation, the bus) quiet. The power task filters it later.
  if (ctx.now_us >= next_battery_us_) {
    next_battery_us_ = ctx.now_us + uint64_t{battery_period_s_} * 1000000;
    uint32_t pin_mv = 0;
    if (board_.battery_adc.read_mv(pin_mv) == Status::ok) {
      tlm_.battery_mv =
          static_cast<uint32_t>((uint64_t{pin_mv} * board_.battery_divider_milli + 500) / 1000);
    } else {
      ++tlm_.battery_read_errors;
    }
  }

  uint32_t worst = 0;
  for (core::TaskId id = 0; id < sched_.size(); ++id)
    if (sched_.stats(id).worst_us > worst) worst = sched_.stats(id).worst_us;
  tlm_.worst_run_us = worst;
  tlm_.total_overruns = sched_.total_overruns();
  tlm_.cpu_permille =
      ctx.now_us ? static_cast<uint32_t>(sched_.total_busy_us() * 1000 / ctx.now_us) : 0;
}

}  // namespace swarmsat::tasks
