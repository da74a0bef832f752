// Heartbeat: one short status line on the console UART (every minute by
// default), so a bench operator or the simulator sees the node is alive.
#pragma once
#include <cstdint>

#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/core/scheduler.hpp"

namespace swarmsat::tasks {

class HeartbeatTask final : public core::Task {
 public:
  HeartbeatTask(app::Console& console, const char* node_name, const uint32_t& boot_count,
                const app::ModeControl& modes, const app::Telemetry& tlm)
      : console_(console), node_(node_name), boot_count_(boot_count), modes_(modes), tlm_(tlm) {}
  const char* name() const override { return "heartbeat"; }
  void run(const core::RunContext& ctx) override;
  uint32_t beats() const { return beats_; }

 private:
  app::Console& console_;
  const char* node_;
  const uint32_t& boot_count_;
  const app::ModeControl& modes_;
  const app::Telemetry& tlm_;
  uint32_t beats_ = 0;
};

}  // namespace swarmsat::tasks
