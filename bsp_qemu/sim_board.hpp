// The board the App flies on when the image joins a simulator run: every
// hal/ device is the wire implementation over one hal::wire::Link, exactly as
// the host node composes it, so a QEMU satellite and its host twin differ
// only in compiler and float rounding (DESIGN.md §5).
#pragma once
#include <cstdint>

#include "firmware/app/board.hpp"
#include "firmware/app/config_parse.hpp"
#include "hal/wire/board_map.hpp"
#include "hal/wire/link.hpp"
#include "hal/wire/wire_hal.hpp"

namespace swarmsat::bsp_qemu {

class SimBoard {
 public:
  // Wire assignments: hal/wire/board_map.hpp, shared with the simulator.
  static constexpr uint8_t kConsolePort = hal::wire::board::kConsoleUart;
  static constexpr uint32_t kConsoleBaud = 115200;
  static constexpr hal::EventMask kConsoleRxEvent = hal::wire::board::kEventConsoleRx;
  static constexpr uint8_t kNvmDevice = hal::wire::board::kNvmStorage;
  static constexpr uint32_t kBootRecordBase = 0;
  static constexpr uint8_t kBatteryAdcChannel = hal::wire::board::kBatteryAdc;
  // PyCubed's battery divider, 426k over 110k: 3.873 battery volts per pin volt.
  static constexpr uint32_t kBatteryDividerMilli = 3873;
  static constexpr uint8_t kSolarAdcChannel = hal::wire::board::kSolarAdc;

  // Call after a successful HELLO: the constructors post configuration
  // frames, and the reset cause and configuration come from the HELLO_ACK.
  SimBoard(hal::wire::Link& link, const hal::wire::HelloAck& ack);
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;

  const app::Board& board() const { return board_; }
  const app::AppConfig& config() const { return config_; }
  const app::ConfigParseResult& config_parse() const { return parsed_; }

 private:
  hal::wire::WireClock clock_;
  hal::wire::WirePower power_;
  hal::wire::WireUart console_;
  hal::wire::WireStorage nvm_;
  hal::wire::WireWatchdog watchdog_;
  hal::wire::WireResetInfo reset_;
  hal::wire::WireAdcChannel battery_;
  hal::wire::WireAdcChannel solar_;
  hal::wire::WireI2cBus dosimeter_bus_;
  app::I2cDevice dosimeter_;
  hal::wire::WireSpiDevice uhf_spi_;
  hal::wire::WireGpioPin uhf_reset_;
  hal::wire::WireGpioPin uhf_dio0_;
  app::UhfRadioPins uhf_;
  hal::wire::WireSpiDevice log_spi_;
  hal::wire::WireGpioPin gps_enable_;
  hal::wire::WireUart gps_uart_;  // the GPS receiver (the host board's twin)
  hal::wire::WireSpiDevice sband_spi_;  // the S-band radio, likewise
  hal::wire::WireGpioPin sband_reset_;
  hal::wire::WireGpioPin sband_busy_;
  hal::wire::WireGpioPin sband_dio1_;
  app::SbandRadioPins sband_;
  app::Board board_;
  char name_[32] = {};  // AppConfig::name points here
  app::AppConfig config_;
  app::ConfigParseResult parsed_;
};

}  // namespace swarmsat::bsp_qemu
