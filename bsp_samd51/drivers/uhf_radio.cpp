#include "bsp_samd51/drivers/uhf_radio.hpp"

namespace swarmsat::bsp {

hal::Status UhfRadio::init() {
  if (!pin_valid(wiring_.cs) || !pin_valid(wiring_.reset) || !pin_valid(wiring_.dio0) ||
      wiring_.dio0_extint >= Eic::kLines)
    return hal::Status::invalid_argument;
  if (pin_valid(wiring_.power_enable)) {
    PortGpio power(port_, wiring_.power_enable, delay_);
    power.write(wiring_.power_on_level);  // the level first: no glitch to the other one
    if (const hal::Status s = power.configure(hal::PinMode::output, hal::Edge::none); s != hal::Status::ok)
      return s;
    if (wiring_.power_up_us > 0) delay_(wiring_.power_up_us);
  }
  return device_.init();  // chip select high, then an output
}

}  // namespace swarmsat::bsp
