#include "bsp_samd51/drivers/log_flash.hpp"

namespace swarmsat::bsp {

hal::Status LogFlash::start() {
  found_ = false;
  id_ = drivers::SpiNorId{};
  size_ = 0;
  if (const hal::Status s = spi_.init(wiring_.spi); s != hal::Status::ok) return s;
  // The App's FlightLog owns the driver it logs with; this one only probes
  // (its 260 B buffer lives on the boot stack for the call).
  drivers::SpiNor probe(spi_);
  if (const hal::Status s = probe.init(); s != hal::Status::ok) return s;
  id_ = probe.id();
  size_ = probe.geometry().size;
  found_ = true;
  return hal::Status::ok;
}

}  // namespace swarmsat::bsp
