// Health: kicks the watchdog and gathers the scheduler's counters into
// Telemetry, once a second in every mode. (The battery belongs to the power
// task.)
#pragma once
#include "firmware/app/board.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/core/scheduler.hpp"

namespace swarmsat::tasks {

class HealthTask final : public core::Task {
 public:
  HealthTask(const app::Board& board, const core::Scheduler& sched, app::Telemetry& tlm)
      : board_(board), sched_(sched), tlm_(tlm) {}
  const char* name() const override { return "health"; }
  void run(const core::RunContext& ctx) override;

 private:
  const app::Board& board_;
  const core::Scheduler& sched_;
  app::Telemetry& tlm_;
};

}  // namespace swarmsat::tasks
