// The QSPI peripheral as a plain SPI master (CTRLB.MODE = SPI), single-bit,
// 8-bit characters, MSB first: a hal::SpiDevice for the one device on its
// pins (PyCubed: the W25Q80DV flight-log flash), so the firmware's SpiNor
// driver runs on it unchanged. No serial-memory mode, no AHB window, no DMA.
//
// Chip select is the peripheral's own QSPI_CS pin in CSMODE = LASTXFER: it
// falls with the first character and stays low however long the CPU takes
// between characters, until CTRLA.LASTXFER is written before the last one
// (SAM D5x datasheet, "Peripheral Deselection without DMA"); CSRISE then
// says it is high again. Each character is polled: DRE, write TXDATA, RXC,
// read RXDATA, with WDRBT so nothing is shifted before the previous answer
// was read (no overrun). Every wait is bounded (four character times plus
// 10 us of bus latency, counted in polls as the SERCOM driver does); a wait
// that runs out ends the frame (LASTXFER), returns timeout, and the next
// call resets and reconfigures the peripheral before it clocks anything.
//
// DATA2 and DATA3 are not given to the peripheral: in single-bit SPI mode it
// does not drive them, and on a W25Q they are /WP and /HOLD (or /RESET)
// while the status register's QE bit is 0, so floating they could
// write-protect or pause the chip. They are PORT outputs held high instead.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "bsp_samd51/regs/qspi.hpp"
#include "hal/spi.hpp"

namespace swarmsat::bsp {

struct QspiPins {
  PinId mosi;             // QSPI_DATA0
  PinId miso;             // QSPI_DATA1
  PinId sck;              // QSPI_SCK
  PinId cs;               // QSPI_CS
  PortFunction function;  // H on the SAMD51 for all four
  PinId wp = kNoPin;      // QSPI_DATA2 line: held high as a PORT output
  PinId hold = kNoPin;    // QSPI_DATA3 line: held high as a PORT output
};

// SCK = f(CLK_QSPI_AHB) / (BAUD + 1), rounded so SCK never exceeds sck_hz.
// False for 0 Hz or below ref / 256.
constexpr bool qspi_baud_for(uint32_t ref_hz, uint32_t sck_hz, uint8_t& baud) {
  if (sck_hz == 0 || ref_hz == 0) return false;
  uint64_t div = (uint64_t{ref_hz} + sck_hz - 1) / sck_hz;  // BAUD + 1
  if (div == 0) div = 1;
  if (div > 256) return false;
  baud = static_cast<uint8_t>(div - 1);
  return true;
}
constexpr uint32_t qspi_sck_hz(uint32_t ref_hz, uint8_t baud) {
  return ref_hz / (static_cast<uint32_t>(baud) + 1u);
}

// CTRLB.DLYCS for a minimum chip-select high time of `ns` at ref_hz, rounded
// up, at most 255 cycles.
constexpr uint32_t qspi_dlycs_for(uint32_t ref_hz, uint32_t ns) {
  const uint64_t cycles = (uint64_t{ref_hz} * ns + 999999999ull) / 1000000000ull;
  return cycles > 255 ? 255u : static_cast<uint32_t>(cycles);
}

struct QspiCounters {
  uint32_t transfers = 0;
  uint32_t timeouts = 0;  // a DRE/RXC/CSRISE wait ran out
  uint32_t overruns = 0;  // INTFLAG.ERROR at the end of a frame
  uint32_t resets = 0;    // software resets after init (recoveries)
};

class QspiSpi final : public hal::SpiDevice {
 public:
  // The W25Q's shortest chip-select high time between commands is 50 ns
  // (program/erase, datasheet value from memory); 100 ns covers it twice.
  static constexpr uint32_t kCsIdleNs = 100;

  // ahb_hz: the CLK_QSPI_AHB frequency (the CPU's, GCLK0 / CPUDIV). `delay`
  // paces poll(); `hook` runs on every iteration of a register wait.
  QspiSpi(regs::Qspi& regs, regs::Port& port, const QspiPins& pins, uint32_t ahb_hz, DelayUs delay,
          PollHook hook = {})
      : regs_(regs), port_(port), pins_(pins), ahb_hz_(ahb_hz), delay_(delay), hook_(hook) {}
  QspiSpi(const QspiSpi&) = delete;
  QspiSpi& operator=(const QspiSpi&) = delete;

  // WP/HOLD and CS high as PORT outputs first (the chip sees no select while
  // the peripheral comes up), then software reset, SPI mode, LASTXFER chip
  // select, 8-bit, DLYCS, mode and BAUD, enable; then DATA0/DATA1/SCK/CS to
  // the peripheral. The board has enabled the APBC and AHB clocks before.
  // invalid_argument for a pin the chip does not have or a clock the divider
  // cannot reach, timeout if the reset or the enable never completes.
  hal::Status init(const SpiConfig& config);

  hal::Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) override;
  hal::Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask, uint8_t value,
                   uint32_t interval_us, uint32_t timeout_us) override;

  bool ready() const { return ready_; }
  uint32_t clock_hz() const { return sck_hz_; }
  const QspiCounters& counters() const { return counters_; }

  static uint32_t ctrlb_for(uint32_t ahb_hz);
  static uint32_t baud_reg_for(SpiMode mode, uint8_t baud);

 private:
  hal::Status configure();  // reset, CTRLB, BAUD, enable (pins untouched)
  bool wait_flag(uint32_t flag);
  hal::Status abort_frame();

  regs::Qspi& regs_;
  regs::Port& port_;
  QspiPins pins_;
  uint32_t ahb_hz_;
  DelayUs delay_;
  PollHook hook_;
  SpiConfig config_{};
  uint8_t baud_ = 0;
  uint32_t sck_hz_ = 0;
  uint32_t byte_polls_ = 0;
  bool initialized_ = false;  // init() got as far as the pins: configure() may be retried
  bool ready_ = false;        // configured and enabled
  QspiCounters counters_{};
};

}  // namespace swarmsat::bsp
