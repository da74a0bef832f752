// What the flight software needs from a board: the hal/ objects that a BSP,
// the QEMU image or the host node composes, handed to the App by reference.
#pragma once
#include <cstdint>

#include "firmware/comms/command_frame.hpp"
#include "hal/adc.hpp"
#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "hal/i2c.hpp"
#include "hal/power.hpp"
#include "hal/reset_info.hpp"
#include "hal/spi.hpp"
#include "hal/storage.hpp"
#include "hal/uart.hpp"
#include "hal/watchdog.hpp"

namespace swarmsat::app {

// The UHF radio's wiring (SX1276): its SPI device, NRESET and DIO0 lines.
struct UhfRadioPins {
  hal::SpiDevice& spi;
  hal::GpioPin& reset;
  hal::GpioPin& dio0;
};

// The S-band radio's wiring (SX1280, firmware/drivers/sx1280): its SPI
// device, NRESET (output), BUSY and DIO1 (inputs).
struct SbandRadioPins {
  hal::SpiDevice& spi;
  hal::GpioPin& reset;
  hal::GpioPin& busy;
  hal::GpioPin& dio1;
};

// One device on an I2C bus: the bus and the device's 7-bit address.
struct I2cDevice {
  hal::I2cBus& bus;
  uint8_t address;
};

// PyCubed's L1PROG (charger current) scaling: I[mA] = V * 988 / 6040 * 1000,
// i.e. 163.576 mA per pin volt (hardware-facts §7).
inline constexpr uint32_t kPyCubedSolarMaPerPinVMilli = 163576;

struct Board {
  hal::Clock& clock;
  hal::Power& power;
  hal::Uart& console;
  hal::Storage& nvm;              // internal non-volatile memory for the boot record
  uint32_t boot_record_base;      // two erase units from here hold the boot record
  hal::Watchdog& watchdog;
  hal::ResetInfo& reset;
  hal::AdcChannel& battery_adc;   // the battery through its divider
  uint32_t battery_divider_milli; // battery volts per pin volt, x1000 (PyCubed: 426/110)
  const UhfRadioPins* uhf = nullptr;  // absent: no beacon, no commands
  // Two erase units from command_store_base hold the last accepted command
  // sequence (separate from the boot record's). Absent: every authentic
  // command is refused with storage_error (no replay protection, no commands).
  hal::Storage* command_store = nullptr;
  uint32_t command_store_base = 0;
  // The solar / charger current (PyCubed: L1PROG on AIN7). Absent: the power
  // task reports no charging and the beacon's solar fields stay 0.
  hal::AdcChannel* solar_adc = nullptr;
  uint32_t solar_ma_per_pin_v_milli = kPyCubedSolarMaPerPinVMilli;  // mA per pin volt, x1000
  // The TID dosimeter's ADC (an ADS122C04, docs/dosimeter.md). Absent: no
  // dosimeter task and no 'R' summary in the beacon.
  const I2cDevice* dosimeter = nullptr;
  // The flight log's SPI NOR flash (docs/formats/log-records.md). Absent:
  // nothing is logged.
  hal::SpiDevice* log_flash = nullptr;
  // EN_GPS: the GPS receiver's power switch (high = on). Absent: no GPS.
  hal::GpioPin* gps_enable = nullptr;
  // The GPS receiver's UART (SkyTraq S1216, firmware/drivers/gps). Absent: no fixes.
  hal::Uart* gps_uart = nullptr;
  // The S-band radio (SX1280) for the S-band task (docs/sband.md). Absent:
  // no crosslink and no ranging. The host and QEMU simulation boards compose
  // it (the simulator's "sx1280" device answers there), and so does the
  // flight board (radio 2 on the shared SERCOM2 bus, bsp_samd51/README.md).
  const SbandRadioPins* sband = nullptr;
};

struct AppConfig {
  const char* name = "sat";
  uint32_t deploy_wait_s = 1800;       // post-separation quiet time
  uint32_t safe_dwell_s = 3600;        // safe mode after a reset leaves itself after this
  uint32_t heartbeat_period_s = 60;
  uint32_t health_period_ms = 1000;
  uint32_t battery_sample_s = 10;      // the power task's period
  // Low-power policy (firmware/app/power_policy.hpp): enter below
  // low_power_enter_mv held for low_power_enter_s, leave above
  // low_power_exit_mv held for low_power_exit_s. Defaults for a 2S Li-ion pack.
  uint32_t low_power_enter_mv = 7200;
  uint32_t low_power_enter_s = 60;
  uint32_t low_power_exit_mv = 7600;
  uint32_t low_power_exit_s = 300;
  uint32_t dosimeter_period_s = 30;    // V-R3x read its dosimeter every 30 s
  uint32_t log_period_s = 60;          // a power sample into the flight log
  uint32_t watchdog_timeout_ms = 8000;
  bool inject_selftest_fault = false;  // test hook: proves a failing POST is noticed
  uint8_t satellite_id = 0x3A;         // beacon source id (V-R3x: 0x3A..0x3C)
  uint32_t beacon_period_s = 30;
  // The beacon's slot in its period (beacons at offset + k * period): a swarm
  // gives each satellite its own, so beacons and windows do not overlap.
  uint32_t beacon_offset_s = 0;
  uint32_t command_window_s = 10;      // listening after each beacon
  // The key ground commands are authenticated with; empty: the build's key
  // (app::command_key(), from SWARMSAT_COMMAND_KEY_FILE).
  comms::KeyRef command_key{};
  // The swarm for the S-band task (crosslinks, ranging): its members in
  // handover order, this satellite among them, and the preferred ranging
  // leader (0: the lowest id).
  uint8_t swarm[8] = {0x3A, 0x3B, 0x3C};
  uint8_t swarm_size = 3;
  uint8_t sband_leader = 0;
  // The S-band ranging's 1-sigma raw noise (cm): the calibration's weight and,
  // for a chaser, the range update's variance (tasks::SbandConfig::calibration).
  uint32_t range_sigma_cm = 300;
  // The state-sharing tolerance (cm): a teammate's prediction of this
  // satellite may be this far off before it broadcasts again (nav::TeamConfig).
  // A chaser ranges against its teammates' predicted states: its error is
  // bounded below by theirs.
  uint32_t share_tolerance_cm = 1000;
  // Chaser (relative navigation, docs/navigation.md): this many seconds after
  // its filter was first initialised from GPS, the nav task switches the
  // receiver off for the rest of the boot and the S-band task's ranges keep
  // the filter (0: never, a GPS satellite).
  uint32_t chaser_after_s = 0;
  // The GPS fixes' 1-sigma position noise per axis the orbit EKF assumes
  // (nav::EkfConfig sigma_pos_m), cm; the velocity's is a tenth of it per
  // second (sigma_vel_mps), as in the thesis' 10 m / 1 m/s default and the
  // V-R3x paper's 10 cm / 1 cm/s. A filter told 10 m of fixes that are 10 cm
  // weighs them as 10 m ones: 1.7 m of error where 0.1 m is in reach.
  uint32_t gps_sigma_cm = 1000;
  // State sharing from raw fixes instead of the filter (the thesis' baseline).
  bool sband_share_fixes = false;
  // The bulk link test (docs/sband.md): every sband_bulk_period_s a transfer
  // of sband_bulk_bytes to sband_bulk_peer (0: none; 255: each teammate in turn).
  uint8_t sband_bulk_peer = 0;
  uint32_t sband_bulk_bytes = 32768;
  uint32_t sband_bulk_period_s = 1800;
};

}  // namespace swarmsat::app
