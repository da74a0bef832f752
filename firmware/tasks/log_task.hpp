// Log: every log period (60 s) a power sample into the flight log, so the
// ground can replay the battery and the mode over a whole day (issue 5).
#pragma once
#include "firmware/app/flight_log.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/core/scheduler.hpp"

namespace swarmsat::tasks {

class LogTask final : public core::Task {
 public:
  LogTask(app::FlightLog& log, const app::Telemetry& tlm, const app::ModeControl& modes)
      : log_(log), tlm_(tlm), modes_(modes) {}
  const char* name() const override { return "log"; }
  void run(const core::RunContext& ctx) override {
    if (log_.ready()) log_.log_power(ctx.now_us, tlm_, modes_.mode(), tlm_.solar_charging);
  }

 private:
  app::FlightLog& log_;
  const app::Telemetry& tlm_;
  const app::ModeControl& modes_;
};

}  // namespace swarmsat::tasks
