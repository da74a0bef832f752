// Power: every battery_sample_s (10 s), in every mode, samples the battery
// (through its divider) and the solar charger current, publishes both into
// Telemetry, feeds the low-power policy (firmware/app/power_policy.hpp) and
// carries its decisions to the mode machine: low_power with reason
// battery_low, back to nominal with battery_recovered. The one owner of the
// battery measurement. Never waits: one ADC conversion per input, each
// bounded by the HAL.
//
// Low power itself is the mode table's business (task_table.hpp): the beacon
// slows to 2 min, the heartbeat to 5 min; the dosimeter keeps its 30 s (a few
// milliamps for 150 ms, V-R3x's cadence); between tasks the scheduler sleeps
// the MCU until the next deadline in every mode (Scheduler::step() calls
// hal::Power::sleep_until: WFI/standby on the board, WAIT on the simulator
// bus). No task waits for low power to end.
#pragma once
#include <cstdint>

#include "firmware/app/board.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/app/power_policy.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/core/scheduler.hpp"

namespace swarmsat::tasks {

class PowerTask final : public core::Task {
 public:
  // Charger current from which the beacon says "solar charging": 5 steps of
  // the beacon's 2 mA, above the L1PROG pin's offset and noise at night.
  static constexpr uint32_t kChargingMinMa = 10;

  PowerTask(const app::Board& board, app::ModeControl& modes, app::Telemetry& tlm,
            const app::PowerPolicyConfig& cfg)
      : board_(board), modes_(modes), tlm_(tlm), policy_(cfg) {}
  const char* name() const override { return "power"; }
  void run(const core::RunContext& ctx) override;
  const app::PowerPolicy& policy() const { return policy_; }
  app::PowerPolicy& policy() { return policy_; }

  // Pin millivolts to battery millivolts / charger milliamps (rounded).
  static uint32_t battery_mv_of(uint32_t pin_mv, uint32_t divider_milli) {
    return static_cast<uint32_t>((uint64_t{pin_mv} * divider_milli + 500) / 1000);
  }
  static uint32_t solar_ma_of(uint32_t pin_mv, uint32_t ma_per_v_milli) {
    return static_cast<uint32_t>((uint64_t{pin_mv} * ma_per_v_milli + 500000) / 1000000);
  }

 private:
  const app::Board& board_;
  app::ModeControl& modes_;
  app::Telemetry& tlm_;
  app::PowerPolicy policy_;
  app::MedianFilter solar_filter_;
};

}  // namespace swarmsat::tasks
