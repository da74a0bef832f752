// The PyCubed mainboard (ATSAMD51J19A) as the App sees it: every hal/ object
// the flight software needs, composed into a swarmsat::app::Board. For the
// Foundation issue most parts are minimal or placeholders (README.md); the
// bsp_samd51 issue swaps in the SERCOM, NVMCTRL, ADC, RTC and WDT drivers
// here without touching firmware/.
#pragma once
#include <cstdint>

#include "bsp_samd51/discard_uart.hpp"
#include "bsp_samd51/ext_watchdog.hpp"
#include "bsp_samd51/placeholder_adc.hpp"
#include "bsp_samd51/ram_storage.hpp"
#include "bsp_samd51/rstc_reset_info.hpp"
#include "bsp_samd51/systick_clock.hpp"
#include "bsp_samd51/wfi_power.hpp"
#include "firmware/app/board.hpp"

namespace swarmsat::bsp {

// The DFLL48M drives the CPU after reset (hardware-facts §6.5); nothing here
// changes the clock tree yet.
inline constexpr uint32_t kCoreHz = 48000000;
// PyCubed WDT_WDI is PA23 on v02, v04 and v05 (hardware-facts §7.1).
inline constexpr uint32_t kWdiGroup = 0;
inline constexpr uint32_t kWdiPin = 23;
// Battery divider 316k/110k: V_bat = V_pin * 426/110 = 3.8727.
inline constexpr uint32_t kBatteryDividerMilli = 3873;
// Wake-up bits (hal::EventMask); bit 31 is kEventShutdown.
inline constexpr hal::EventMask kEventConsoleRx = 1u << 0;
// Two 8 KiB NVM blocks for the boot record (linker/samd51j19a.ld).
inline constexpr uint32_t kBootRecordBytes = 2 * RamStorage::kEraseSize;

class PyCubedBoard {
 public:
  PyCubedBoard();
  PyCubedBoard(const PyCubedBoard&) = delete;
  PyCubedBoard& operator=(const PyCubedBoard&) = delete;

  app::Board board();
  RstcResetInfo& reset_info() { return reset_; }

 private:
  RstcResetInfo reset_;  // first member: reads RCAUSE and the fault record before anything runs
  SysTickClock clock_;
  WfiPower power_;
  DiscardUart console_;
  RamStorage nvm_;
  ExternalWatchdog watchdog_;
  PlaceholderAdc battery_;
};

}  // namespace swarmsat::bsp
