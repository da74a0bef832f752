// Mode keeper: the timed transitions of the mode table. Leaves deploy when
// the post-separation wait is over, and safe mode (entered by an unexpected
// reset, not by a failed self-test) after its dwell.
#pragma once
#include "firmware/app/board.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/core/scheduler.hpp"

namespace swarmsat::tasks {

class ModeTask final : public core::Task {
 public:
  ModeTask(app::ModeControl& modes, const app::AppConfig& cfg) : modes_(modes), cfg_(cfg) {}
  const char* name() const override { return "mode"; }
  void run(const core::RunContext& ctx) override;

 private:
  app::ModeControl& modes_;
  const app::AppConfig& cfg_;
};

}  // namespace swarmsat::tasks
