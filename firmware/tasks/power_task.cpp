#include "firmware/tasks/power_task.hpp"

namespace swarmsat::tasks {

void PowerTask::run(const core::RunContext& ctx) {
  uint32_t pin_mv = 0;
  if (board_.battery_adc.read_mv(pin_mv) == Status::ok) {
    tlm_.battery_mv = battery_mv_of(pin_mv, board_.battery_divider_milli);
    policy_.sample(ctx.now_us, tlm_.battery_mv);
  } else {
    ++tlm_.battery_read_errors;
    policy_.sample_failed(ctx.now_us);
  }

  if (board_.solar_adc) {
    if (board_.solar_adc->read_mv(pin_mv) == Status::ok) {
      tlm_.solar_ma = solar_ma_of(pin_mv, board_.solar_ma_per_pin_v_milli);
      solar_filter_.push(tlm_.solar_ma);
    } else {
      ++tlm_.solar_read_errors;
      tlm_.solar_ma = 0;  // unknown: never reported as charging
      solar_filter_.drop_oldest();
    }
    tlm_.solar_charging = tlm_.solar_ma >= kChargingMinMa;
    tlm_.solar_filtered_ma = solar_filter_.value();
  }

  tlm_.battery_filtered_mv = policy_.filtered_mv();
  tlm_.battery_low = policy_.battery_low();

  switch (policy_.decide(modes_.mode(), modes_.mode_reason())) {
    case app::PowerDecision::enter_low_power:
      if (modes_.request_mode(app::Mode::low_power, app::ModeReason::battery_low) == Status::ok)
        ++tlm_.low_power_entries_battery;
      break;
    case app::PowerDecision::leave_low_power:
      if (modes_.request_mode(app::Mode::nominal, app::ModeReason::battery_recovered) == Status::ok)
        ++tlm_.low_power_exits_recovered;
      break;
    case app::PowerDecision::none:
      break;
  }
}

}  // namespace swarmsat::tasks
