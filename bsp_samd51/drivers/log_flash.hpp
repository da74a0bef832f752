// The flight log's NOR flash as the PyCubed board composes it: the QSPI
// peripheral in SPI mode (QspiSpi) on the flash's pins, probed once at boot
// with the firmware's own SPI NOR driver. app::Board::log_flash gets the SPI
// device only when the probe found a flash; the App then builds its
// FlightLog (SpiNor + LogStore) on it, as the host node does over the wire.
//
// The probe is SpiNor::init(): release from deep power-down, wait (bounded)
// for an operation still running from before an MCU-only reset, then the
// JEDEC ID. A bus with nothing on it reads 0xFF and is no_device; an ID
// other than the expected one is accepted when SpiNor accepts it (a W25Q
// of another size keeps the log, sized from its capacity byte) and shows in
// id() and expected_id_seen().
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/qspi_spi.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "bsp_samd51/regs/qspi.hpp"
#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "hal/spi.hpp"
#include "hal/status.hpp"

namespace swarmsat::bsp {

struct LogFlashWiring {
  QspiPins pins;
  SpiConfig spi;         // mode and the clock the flash is run at
  uint32_t expected_id;  // 0xMMTTCC of the part the board carries
};

class LogFlash {
 public:
  LogFlash(regs::Qspi& regs, regs::Port& port, const LogFlashWiring& wiring, uint32_t ahb_hz, DelayUs delay,
           PollHook hook = {})
      : wiring_(wiring), spi_(regs, port, wiring.pins, ahb_hz, delay, hook) {}
  LogFlash(const LogFlash&) = delete;
  LogFlash& operator=(const LogFlash&) = delete;

  // Brings the QSPI up and probes the flash. ok: device() is the SPI device
  // of a flash that answered; otherwise the QSPI's or the probe's status
  // (no_device, timeout, not_supported, ...) and device() is null.
  hal::Status start();

  hal::SpiDevice* device() { return found_ ? &spi_ : nullptr; }
  QspiSpi& qspi() { return spi_; }
  drivers::SpiNorId id() const { return id_; }
  uint32_t size() const { return size_; }  // bytes, from the JEDEC capacity
  bool expected_id_seen() const { return found_ && id_.packed() == wiring_.expected_id; }

 private:
  LogFlashWiring wiring_;
  QspiSpi spi_;
  drivers::SpiNorId id_{};
  uint32_t size_ = 0;
  bool found_ = false;
};

}  // namespace swarmsat::bsp
