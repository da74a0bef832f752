#include "bsp_samd51/drivers/uhf_radio.hpp"

namespace swarmsat::bsp {

hal::Status UhfRadio::init() {
  if (!pin_valid(wiring_.cs) || !pin_valid(wiring_.reset) || !pin_valid(wiring_.dio0) ||
      wiring_.dio0_extint >= Eic::kLines)
    return hal::Status::invalid_argument;
  const hal::Status s = switch_on(port_, wiring_.power_enable, wiring_.power_on_level, wiring_.power_up_us, delay_);
  if (s != hal::Status::ok) return s;
  return device_.init();  // chip select high, then an output
}

}  // namespace swarmsat::bsp
