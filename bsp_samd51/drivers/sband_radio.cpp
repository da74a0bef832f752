#include "bsp_samd51/drivers/sband_radio.hpp"

#include <cstddef>

namespace swarmsat::bsp {

hal::Status SbandRadio::init() {
  const SbandRadioWiring& w = wiring_;
  if (!pin_valid(w.cs) || !pin_valid(w.reset) || !pin_valid(w.busy) || !pin_valid(w.dio1) ||
      w.dio1_extint >= Eic::kLines)
    return hal::Status::invalid_argument;
  const PinId pins[] = {w.cs, w.reset, w.busy, w.dio1};
  for (size_t i = 0; i < 4; ++i) {
    for (size_t j = i + 1; j < 4; ++j) {
      if (pins[i] == pins[j]) return hal::Status::invalid_argument;
    }
  }
  const hal::Status s = switch_on(port_, w.power_enable, w.power_on_level, w.power_up_us, delay_);
  if (s != hal::Status::ok) return s;
  return device_.init();  // chip select high, then an output
}

}  // namespace swarmsat::bsp
