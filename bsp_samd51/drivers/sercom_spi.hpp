// SERCOM SPI master. One SercomSpiBus per SERCOM; each device on it is a
// SercomSpiDevice (hal::SpiDevice) with its own chip select and its own mode
// and clock, applied to the bus when that device's transaction starts (mode
// and BAUD are enable-protected, so a change costs a disable/enable).
// Transfers are 8-bit, MSB first, full duplex, polled byte by byte with
// bounded DRE/RXC/TXC waits; the chip select is a plain PORT pin.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/sercom.hpp"
#include "hal/spi.hpp"

namespace swarmsat::bsp {

// Pads: DOPO picks MOSI/SCK pads, DIPO the MISO pad (hardware-facts §6.4).
struct SpiPins {
  PinId mosi;
  PinId sck;
  PinId miso;
  PortFunction function;
  uint8_t dopo;
  uint8_t dipo;
};

enum class SpiMode : uint8_t { mode0 = 0, mode1, mode2, mode3 };  // CPOL = bit 1, CPHA = bit 0

struct SpiConfig {
  SpiMode mode = SpiMode::mode0;
  uint32_t clock_hz = 1000000;  // the fastest the device allows; the bus rounds down
};
constexpr bool operator==(const SpiConfig& a, const SpiConfig& b) {
  return a.mode == b.mode && a.clock_hz == b.clock_hz;
}

// BAUD = f_ref / (2 f_sck) - 1, rounded so the clock never exceeds f_sck.
// False when f_sck is 0 or below f_ref / 512 (BAUD would pass 255).
constexpr bool spi_baud_for(uint32_t ref_hz, uint32_t sck_hz, uint8_t& baud) {
  if (sck_hz == 0 || ref_hz == 0) return false;
  const uint64_t two_f = 2ull * sck_hz;
  uint64_t div = (ref_hz + two_f - 1) / two_f;  // BAUD + 1
  if (div == 0) div = 1;
  if (div > 256) return false;
  baud = static_cast<uint8_t>(div - 1);
  return true;
}
constexpr uint32_t spi_sck_hz(uint32_t ref_hz, uint8_t baud) {
  return ref_hz / (2u * (static_cast<uint32_t>(baud) + 1u));
}

// hal::SpiDevice::poll on a board: repeats dev.transfer(tx, rx, len) until
// (rx[index] & mask) == value, pausing interval_us (0 counts as 1) between
// tries through `delay`. Bounded by timeout_us counting both the pauses and
// each transfer's own clock time at clock_hz, so every turn spends at least
// 1 us of the budget and the loop ends. invalid_argument for a null rx or an
// index outside the transaction; a transfer's error ends it at once.
hal::Status spi_poll_bounded(hal::SpiDevice& dev, uint32_t clock_hz, const DelayUs& delay, const uint8_t* tx,
                             uint8_t* rx, size_t len, size_t index, uint8_t mask, uint8_t value,
                             uint32_t interval_us, uint32_t timeout_us);

class SercomSpiBus {
 public:
  // ref_hz: the GCLK_SERCOMx_CORE frequency the board feeds this SERCOM.
  SercomSpiBus(regs::Sercom& regs, regs::Port& port, SpiPins pins, uint32_t ref_hz, PollHook hook = {})
      : regs_(regs.spi), port_(port), pins_(pins), ref_hz_(ref_hz), hook_(hook) {}
  SercomSpiBus(const SercomSpiBus&) = delete;
  SercomSpiBus& operator=(const SercomSpiBus&) = delete;

  // Software reset, pins to the SERCOM, master mode with `initial`, enable.
  // The board has enabled the APB clock and the GCLK channel before.
  hal::Status init(const SpiConfig& initial);

  // Applies a device's mode and clock if they differ from the current ones.
  hal::Status select(const SpiConfig& config);

  // Clocks len bytes (tx null: 0x00; rx null: discarded). Chip select is the caller's.
  hal::Status exchange(const uint8_t* tx, uint8_t* rx, size_t len);

  uint32_t clock_hz() const { return sck_hz_; }  // of the current configuration
  uint32_t timeouts() const { return timeouts_; }

  static uint32_t ctrla_for(const SpiPins& pins, SpiMode mode);

 private:
  hal::Status apply(const SpiConfig& config);
  bool wait_flag(uint8_t flag);

  regs::SercomSpi& regs_;
  regs::Port& port_;
  SpiPins pins_;
  uint32_t ref_hz_;
  PollHook hook_;
  bool initialized_ = false;  // reset done, pins muxed, receiver on
  bool ready_ = false;        // current_ applied and enabled
  SpiConfig current_{};
  uint32_t sck_hz_ = 0;
  uint32_t byte_polls_ = 0;  // bound of one flag wait at the current clock
  uint32_t timeouts_ = 0;
};

// A bus shared by several devices: every chip select on it high (OUT first,
// then output, so none glitches low) before the bus's first transfer, also
// those of devices nobody drives yet. invalid_argument (after parking the
// valid ones) if a pin does not exist.
hal::Status park_chip_selects(regs::Port& port, const PinId* chip_selects, size_t count);

class SercomSpiDevice final : public hal::SpiDevice {
 public:
  // `delay` paces poll(); the board gives a real microsecond delay.
  SercomSpiDevice(SercomSpiBus& bus, PortGpio& cs, SpiConfig config, DelayUs delay)
      : bus_(bus), cs_(cs), config_(config), delay_(delay) {}

  // Chip select: drive high, then make it an output (no low glitch).
  hal::Status init();

  hal::Status transfer(const uint8_t* tx, uint8_t* rx, size_t len) override;
  // Bounded by timeout_us counting both the pauses and the transfers' own
  // clock time at the bus rate; interval_us 0 counts as 1.
  hal::Status poll(const uint8_t* tx, uint8_t* rx, size_t len, size_t index, uint8_t mask,
                   uint8_t value, uint32_t interval_us, uint32_t timeout_us) override;

 private:
  SercomSpiBus& bus_;
  PortGpio& cs_;
  SpiConfig config_;
  DelayUs delay_;
};

}  // namespace swarmsat::bsp
