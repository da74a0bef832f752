// Health: kicks the watchdog, samples the battery and gathers the scheduler's
// counters into Telemetry, once a second in every mode.
#pragma once
#include "firmware/app/board.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/core/scheduler.hpp"

namespace swarmsat::tasks {

class HealthTask final : public core::Task {
 public:
  HealthTask(const app::Board& board, const core::Scheduler& sched, app::Telemetry& tlm,
             uint32_t battery_period_s)
      : board_(board), sched_(sched), tlm_(tlm), battery_period_s_(battery_period_s) {}
  const char* name() const override { return "health"; }
  void run(const core::RunContext& ctx) override;

 private:
  const app::Board& board_;
  const core::Scheduler& sched_;
  app::Telemetry& tlm_;
  uint32_t battery_period_s_;
  uint64_t next_battery_us_ = 0;
};

}  // namespace swarmsat::tasks
