#include "bsp_samd51/board.hpp"

#include "firmware/core/invariant.hpp"

extern "C" {
extern uint8_t __nvm_boot_record_start[];
extern uint8_t __nvm_boot_record_end[];
}

namespace swarmsat::bsp {
namespace {

// PLACEHOLDER backing store for the boot record until the NVMCTRL driver
// writes the flash blocks at __nvm_boot_record_start. In .noinit so a
// software, fault or watchdog reset keeps it, as flash would.
[[gnu::section(".noinit"), gnu::aligned(4)]] uint8_t g_boot_record_ram[kBootRecordBytes];

}  // namespace

PyCubedBoard::PyCubedBoard()
    : reset_(),
      clock_(kCoreHz),
      power_(clock_),
      console_(kEventConsoleRx),
      // After power loss the RAM is junk: start from "erased flash".
      nvm_(g_boot_record_ram, kBootRecordBytes, reset_.ram_lost()),
      watchdog_(kWdiGroup, kWdiPin),
      battery_() {
  // The placeholder must mirror the flash the linker script reserves.
  SWARMSAT_INVARIANT(static_cast<uint32_t>(__nvm_boot_record_end - __nvm_boot_record_start) ==
                     kBootRecordBytes);
}

app::Board PyCubedBoard::board() {
  return app::Board{
      .clock = clock_,
      .power = power_,
      .console = console_,
      .nvm = nvm_,
      .boot_record_base = 0,
      .watchdog = watchdog_,
      .reset = reset_,
      .battery_adc = battery_,
      .battery_divider_milli = kBatteryDividerMilli,
  };
}

}  // namespace swarmsat::bsp
