// The PyCubed mainboard (ATSAMD51J19A) as the App sees it: every hal/ object
// the flight software needs, composed into a swarmsat::app::Board.
//
//   clock        Timebase: TC0+TC1, 32 bit at 1 MHz, 64-bit us
//   power        RtcSleep: RTC compare wake-up, IDLE or STANDBY
//   nvm          NvmStorage: the last two 8 KiB flash blocks (boot record, 0x7C000)
//   watchdog     WdtWatchdog: internal WDT + external WDI on PA23
//   reset        ResetCauseReader: RSTC.RCAUSE + the fault record
//   battery_adc  SamdAdcChannel: ADC0 AIN6 (PA06)
//   console      DiscardUart: PyCubed has no debug UART (see README)
//   uhf          UhfRadio: radio 1 (SX1276) on SERCOM2 at 8 MHz, CS PB30,
//                NRESET PB00, DIO0 PB05 = EXTINT5 (wake-up bit kEventUhfDio0)
//   sband        SbandRadio: radio 2 (SX1280) on the same bus and clock, CS
//                PB09, NRESET PB14, BUSY PB07 (input, bounded level waits),
//                DIO1 PB06 = EXTINT6 (wake-up bit kEventSbandDio1)
//   solar_adc    SamdAdcChannel: ADC0 AIN7 (PA07, L1PROG charger current)
//   dosimeter    SercomI2c: SERCOM4 (PB12 SDA, PB13 SCL) at 100 kHz, the
//                ADS122C04 at 0x40 (an assumption, docs/dosimeter.md)
//   command_store NvmStorage: the two 8 KiB blocks below the boot record's
//                (command sequence store, 0x78000, linker/samd51j19a.ld)
//   log_flash    QspiSpi: the W25Q80DV on the QSPI in SPI mode, if the probe
//                found it
//   gps_enable   GpsPowerSwitch: EN_GPS (PB01, high = on), low from boot;
//                while high the core sleeps in IDLE, never STANDBY
//   gps_uart     GpsUart (a SercomUsart): SERCOM5 (PB02 TX, PB03 RX, mux D)
//                at 9600 8N1 from GCLK1, RX interrupt driven into a 1 KiB
//                ring (overruns counted), TX into a 256 B ring; wake-up bit
//                kEventGpsRx (the host board's); SERCOM5_0/2/3 routed here
//
// Constructing it brings the clocks up first (120 MHz), then starts each
// driver; what failed is in status(), nothing stops the boot.
#pragma once
#include <cstdint>

#include "bsp_samd51/discard_uart.hpp"
#include "bsp_samd51/drivers/adc_channel.hpp"
#include "bsp_samd51/drivers/clock_init.hpp"
#include "bsp_samd51/drivers/eic.hpp"
#include "bsp_samd51/drivers/gps_receiver.hpp"
#include "bsp_samd51/drivers/log_flash.hpp"
#include "bsp_samd51/drivers/nvm_storage.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/drivers/reset_cause.hpp"
#include "bsp_samd51/drivers/rtc_sleep.hpp"
#include "bsp_samd51/drivers/sband_radio.hpp"
#include "bsp_samd51/drivers/sercom_i2c.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "bsp_samd51/drivers/timebase.hpp"
#include "bsp_samd51/drivers/uhf_radio.hpp"
#include "bsp_samd51/drivers/wdt.hpp"
#include "firmware/app/board.hpp"

namespace swarmsat::bsp {

// Battery divider 316k/110k: V_bat = V_pin * 426/110 = 3.8727.
inline constexpr uint32_t kBatteryDividerMilli = 3873;
// Wake-up bits (hal::EventMask); bit 31 is kEventShutdown. The same bits as
// the host board's (hal/wire/board_map.hpp), so the two compose alike.
inline constexpr hal::EventMask kEventConsoleRx = 1u << 0;
inline constexpr hal::EventMask kEventUhfDio0 = 1u << 1;  // radio 1 DIO0 rising (EIC line 5)
inline constexpr hal::EventMask kEventGpsRx = 1u << 2;    // GPS bytes waiting (SERCOM5 RXC)
inline constexpr hal::EventMask kEventSbandDio1 = 1u << 3;  // radio 2 DIO1 rising (EIC line 6)
static_assert((kEventConsoleRx & kEventUhfDio0) == 0 && ((kEventConsoleRx | kEventUhfDio0) & kEventGpsRx) == 0);
static_assert(((kEventConsoleRx | kEventUhfDio0 | kEventGpsRx) & kEventSbandDio1) == 0);
static_assert(((kEventConsoleRx | kEventUhfDio0 | kEventGpsRx | kEventSbandDio1) & hal::kEventShutdown) == 0);

// What the bring-up did, for the boot report and telemetry.
struct BoardStatus {
  ClockResult clocks{};
  hal::Status timebase = hal::Status::not_supported;
  hal::Status sleep = hal::Status::not_supported;
  hal::Status eic = hal::Status::not_supported;
  hal::Status adc = hal::Status::not_supported;
  hal::Status solar = hal::Status::not_supported;      // AIN7 pin (needs adc)
  hal::Status i2c = hal::Status::not_supported;        // SERCOM4 I2C master
  hal::Status radio_bus = hal::Status::not_supported;  // SERCOM2 SPI, chip selects parked
  hal::Status uhf = hal::Status::not_supported;        // power, CS (the chip is the App's)
  hal::Status sband = hal::Status::not_supported;      // radio 2: power, CS (the chip is the App's)
  hal::Status command_store = hal::Status::not_supported;  // its region is two erase blocks
  hal::Status log_flash = hal::Status::not_supported;  // QSPI up and the NOR flash answered its probe
  hal::Status gps_enable = hal::Status::not_supported;  // EN_GPS driven low (GPS off until a mode wants it)
  hal::Status gps_uart = hal::Status::not_supported;    // SERCOM5 clocked, USART enabled, its NVIC lines on
  SupplyInfo supply{};
};

class PyCubedBoard {
 public:
  PyCubedBoard();
  PyCubedBoard(const PyCubedBoard&) = delete;
  PyCubedBoard& operator=(const PyCubedBoard&) = delete;

  app::Board board();
  hal::ResetInfo& reset_info() { return reset_; }
  const BoardStatus& status() const { return status_; }

  // Interrupt handler bodies; board.cpp routes the vectors here.
  void on_tc0() { timebase_.on_overflow(); }
  void on_rtc() { sleep_.on_rtc_interrupt(); }
  void on_eic() { eic_.on_interrupt(); }
  void on_gps_dre() { gps_uart_.on_dre_interrupt(); }
  void on_gps_rx() { gps_uart_.on_rx_interrupt(); }
  // The board's pending wake-up events (kept in sleep_): for any handler.
  void raise(hal::EventMask events) { sleep_.raise(events); }

 private:
  void start_drivers();
  void start_radio_bus();
  void start_i2c_bus();
  void start_log_flash();
  void start_gps_enable();
  void start_gps_uart();

  ResetCauseReader reset_;  // first: RCAUSE and the fault record before anything runs
  ClockResult clocks_;      // second: the clocks every later member depends on
  BoardStatus status_{};
  Timebase timebase_;
  RtcSleep sleep_;
  Eic eic_;
  DiscardUart console_;
  NvmStorage nvm_;
  NvmStorage command_nvm_;
  WdtWatchdog watchdog_;
  SamdAdc adc0_;
  SamdAdcChannel battery_;
  SamdAdcChannel solar_;
  SercomI2c i2c_;
  app::I2cDevice dosimeter_;
  SercomSpiBus radio_spi_;
  UhfRadio uhf_;
  app::UhfRadioPins uhf_pins_;
  SbandRadio sband_;
  app::SbandRadioPins sband_pins_;
  LogFlash log_flash_;
  GpsPowerSwitch gps_enable_;
  GpsUart gps_uart_;
};

// For interrupt handlers in other files (EIC lines, UART receivers): raises
// wake-up events on the running board; does nothing before it exists.
void raise_board_events(hal::EventMask events);

}  // namespace swarmsat::bsp
