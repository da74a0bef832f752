// The PyCubed v05 mainboard as constexpr data (hardware-facts §7.1, from the
// PyCubed/CircuitPython board files; mux letters and pads from CircuitPython's
// SAMD51 pin table). v04 differences are noted where they exist. Items marked
// UNVERIFIED are not confirmed by a schematic read or a board test.
#pragma once
#include <cstddef>
#include <cstdint>

#include "bsp_samd51/drivers/gps_receiver.hpp"
#include "bsp_samd51/drivers/log_flash.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/drivers/qspi_spi.hpp"
#include "bsp_samd51/drivers/sband_radio.hpp"
#include "bsp_samd51/drivers/sercom_i2c.hpp"
#include "bsp_samd51/drivers/sercom_spi.hpp"
#include "bsp_samd51/drivers/sercom_usart.hpp"
#include "bsp_samd51/drivers/uhf_radio.hpp"
#include "bsp_samd51/regs/adc.hpp"
#include "bsp_samd51/regs/qspi.hpp"
#include "bsp_samd51/regs/sercom.hpp"

namespace swarmsat::bsp::pycubed {

// --- SPI bus: both radios and the SD card share SERCOM2 (same on v02/v04/v05).
// PA12 MOSI = PAD0, PA13 SCK = PAD1, PA14 MISO = PAD2, mux C: DOPO 0, DIPO 2.
// There is no separate flash SPI bus: the W25Q80DV data flash sits on the
// QSPI peripheral (PA08-PA11, PB10, PB11), not on a SERCOM.
inline constexpr regs::SercomInstance kSpiSercom = regs::kSercom2;
inline constexpr SpiPins kSpiPins{pa(12), pa(13), pa(14), PortFunction::c, 0, 2};
inline constexpr PinId kSdCs = pa(27);  // PyCubed brings the SD card up first, at 4 MHz

// --- Radio 1 (RFM9x / SX1276 UHF): same pins on v04 and v05.
inline constexpr PinId kRadio1Cs = pb(30);
inline constexpr PinId kRadio1Reset = pb(0);
inline constexpr PinId kRadio1Dio0 = pb(5);  // EXTINT5
inline constexpr uint8_t kRadio1Dio0Extint = 5;
inline constexpr PinId kRadio1Dio4 = pb(4);  // EXTINT4 (v02: not wired)
inline constexpr uint8_t kRadio1Dio4Extint = 4;
// SPI of radio 1: mode 0, MSB first, at most 10 MHz (SX127x, hardware-facts
// §3.1). 8 MHz leaves margin for the open-loop DFLL behind GCLK1: from 48 MHz
// it is BAUD 2, exactly 8 MHz.
inline constexpr SpiConfig kRadio1Spi{SpiMode::mode0, 8000000};

// --- Radio 2: CS PB09, RST PB14 on v04 and v05. The pins PB06/PB07 are named
// for an SX1280-style radio on v04 (RF2_IO1 = DIO1, RF2_BSY = BUSY) and for an
// RFM9x on v05 (RF2_IO0, RF2_IO4). V-R3x flew an SX1280 in a slot of this
// kind; that it is this slot is UNVERIFIED (hardware-facts §7.2, circumstantial).
inline constexpr PinId kRadio2Cs = pb(9);
inline constexpr PinId kRadio2Reset = pb(14);
inline constexpr PinId kRadio2Dio1 = pb(6);  // EXTINT6; v05 name RF2_IO0
inline constexpr uint8_t kRadio2Dio1Extint = 6;
inline constexpr PinId kRadio2Busy = pb(7);  // EXTINT7; v05 name RF2_IO4 (no BUSY on an RFM9x)
inline constexpr uint8_t kRadio2BusyExtint = 7;
inline constexpr PinId kEnableRf = pa(4);  // v05 EN_RF, drive high; v04: free ADC input AIN4
// The level that powers the radios. PyCubed's v05 software drives EN_RF high
// "if U7" and notes low "if U21" (two load-switch footprints): high is the
// default of its code. UNVERIFIED for a given board.
inline constexpr bool kEnableRfOn = true;
// After EN_RF: the SX1276 power-on reset takes about 10 ms before it answers
// (datasheet value quoted from memory, UNVERIFIED), so the board waits that
// long before the radio driver's own reset pulse.
inline constexpr uint32_t kRfPowerUpUs = 10000;

// Every chip select on the shared SPI bus: all are driven high before the
// bus's first transfer, so an unused device never sees traffic as its own.
inline constexpr PinId kSpiChipSelects[] = {kRadio1Cs, kRadio2Cs, kSdCs};
inline constexpr size_t kSpiChipSelectCount = sizeof(kSpiChipSelects) / sizeof(kSpiChipSelects[0]);

// Radio 1 as the flight board composes it (board.cpp): the SX1276 on the
// shared bus, powered through EN_RF, DIO0 on EXTINT5.
inline constexpr UhfRadioWiring kRadio1Wiring{kRadio1Cs,   kRadio1Reset, kRadio1Dio0, kRadio1Dio0Extint,
                                              kRadio1Spi,  kEnableRf,    kEnableRfOn, kRfPowerUpUs};

// SPI of radio 2: mode 0, MSB first; the SX1280 allows 18 MHz (hardware-facts
// §1.1). The same 8 MHz as radio 1 (BAUD 2 from 48 MHz): both radios then use
// one bus configuration, so switching between them never disables the SERCOM
// to change BAUD, and a DFLL up to 25 % fast stays far below either limit.
inline constexpr SpiConfig kRadio2Spi = kRadio1Spi;

// Radio 2 as the flight board composes it (board.cpp): the S-band SX1280 on
// the shared bus, DIO1 on EXTINT6, BUSY a plain input (no EIC line: the
// driver waits for its level, bounded). Its supply is taken to be the same
// EN_RF switch as radio 1's (UNVERIFIED: which rails EN_RF switches); radio 1
// has already waited kRfPowerUpUs after it at boot, and the SX1280 driver's
// own reset waits (bounded) for BUSY to fall, so no second wait here.
inline constexpr SbandRadioWiring kRadio2Wiring{kRadio2Cs,         kRadio2Reset, kRadio2Busy, kRadio2Dio1,
                                                kRadio2Dio1Extint, kRadio2Spi,   kEnableRf,   kEnableRfOn, 0};

// --- Flight-log flash: a W25Q80DV (1 MiB, 4 KiB sectors, 256 B pages, JEDEC
// EF 40 14) on the QSPI pins (v04/v05; CircuitPython keeps its filesystem
// there): PA08 DATA0 (MOSI), PA09 DATA1 (MISO), PA10 DATA2 (/WP), PA11 DATA3
// (/HOLD), PB10 SCK, PB11 CS, all QSPI on mux H. The board runs the QSPI in
// single-bit SPI mode with its own CS; /WP and /HOLD are held high as PORT
// outputs (qspi_spi.hpp). Whether the board has pull-ups on them, and whether
// CircuitPython left the QE bit set, is UNVERIFIED; neither matters here.
inline constexpr regs::QspiInstance kLogFlashQspi = regs::kQspi;
inline constexpr QspiPins kLogFlashPins{pa(8), pa(9), pb(10), pb(11), PortFunction::h, pa(10), pa(11)};
// SPI mode 0. 20 MHz: BAUD 5 from the 120 MHz CPU clock (16 MHz, BAUD 2, if
// the CPU stays at 48 MHz); the part reads with 03h up to 50 MHz, so even a
// divider one off (SCK = f / BAUD) would stay far below it.
inline constexpr SpiConfig kLogFlashSpi{SpiMode::mode0, 20000000};
inline constexpr uint32_t kLogFlashJedecId = 0xEF4014;  // Winbond, W25Q..DV, 2^20 bytes
inline constexpr LogFlashWiring kLogFlashWiring{kLogFlashPins, kLogFlashSpi, kLogFlashJedecId};

// --- I2C: SERCOM4, PB12 SDA = PAD0, PB13 SCL = PAD1, mux C (v02/v04/v05).
// Devices: BMX160 0x68, BQ25883 charger 0x6B, ADM1176 power monitor 0x4A.
// Pull-up values and so the SCL rise time are UNVERIFIED (100 ns assumed).
inline constexpr regs::SercomInstance kI2cSercom = regs::kSercom4;
inline constexpr I2cPins kI2cPins{pb(12), pb(13), PortFunction::c};
inline constexpr uint32_t kI2cRiseNs = 100;
// The flight board runs the bus at 100 kHz (standard mode: the slowest common
// rate of every device on it, and the most tolerant of unknown pull-ups).
inline constexpr I2cSpeed kI2cSpeed = I2cSpeed::standard_100k;
// The TID dosimeter's ADC on this bus: an ADS122C04 with A0 = A1 = DGND at
// 0x40. The chip and its strapping are an ASSUMPTION (docs/dosimeter.md);
// the value repeats hal/wire/board_map.hpp's kDosimeterI2cAddress.
inline constexpr uint8_t kDosimeterI2cAddress = 0x40;
// v05 only: a second I2C (SDA2 PA17, SCL2 PA16) or UART2 (TX2 PA17, RX2 PA16)
// on SERCOM3, mux D. UNVERIFIED which of the two the board intends.
inline constexpr regs::SercomInstance kI2c2Sercom = regs::kSercom3;
inline constexpr I2cPins kI2c2Pins{pa(17), pa(16), PortFunction::d};

// --- GPS UART (SkyTraq S1216 at 9600 baud): SERCOM5, PB02 TX = PAD0
// (TXPO 0), PB03 RX = PAD1 (RXPO 1), mux D (v02/v04/v05).
inline constexpr regs::SercomInstance kGpsSercom = regs::kSercom5;
inline constexpr UsartPins kGpsPins{pb(2), pb(3), PortFunction::d, 0, 1};
inline constexpr uint32_t kGpsBaud = 9600;  // the S1216's default (hardware-facts §4)
inline constexpr PinId kGpsEnable = pb(1);  // high = GPS powered
// The GPS UART as the flight board composes it (board.cpp): SERCOM5's
// vectors SERCOM5_0 (DRE), _2 (RXC), _3 (ERROR) are routed to it.
inline constexpr GpsUartWiring kGpsWiring{kGpsSercom, kGpsPins, kGpsBaud};

// --- Analog inputs (ADC0).
// Battery: 316k over 110k, V_bat = V_pin * 426 / 110 with the 3.3 V VDDANA
// reference (PyCubed software); Board::battery_divider_milli = 3873.
inline constexpr regs::AdcInstance kBatteryAdc = regs::kAdc0;
inline constexpr PinId kBattery = pa(6);
inline constexpr uint8_t kBatteryAin = 6;
inline constexpr uint32_t kBatteryDividerTopOhm = 316000;
inline constexpr uint32_t kBatteryDividerBottomOhm = 110000;
// Battery volts per pin volt, x1000, rounded: 426/110 = 3.8727 -> 3873.
inline constexpr uint32_t kBatteryDividerMilli =
    ((kBatteryDividerTopOhm + kBatteryDividerBottomOhm) * 1000u + kBatteryDividerBottomOhm / 2) /
    kBatteryDividerBottomOhm;
static_assert(kBatteryDividerMilli == 3873);
inline constexpr PinId kChargeCurrent = pa(7);  // L1PROG: I[mA] = V * 988 / 6040 * 1000
inline constexpr uint8_t kChargeCurrentAin = 7;
// The flight board's solar / charger channel (Board::solar_adc): L1PROG on
// the same converter as the battery.
inline constexpr regs::AdcInstance kSolarAdc = kBatteryAdc;
inline constexpr PinId kSpareAnalog = pa(5);  // AIN5, free (dosimeter candidate, UNVERIFIED)
inline constexpr uint8_t kSpareAnalogAin = 5;
inline constexpr PinId kChargerStatus = pb(8);  // CHRG, input

// --- Burn wires (deployment). v04 and v05: relay A high, wait 0.5 s, then
// PWM on BURN1/BURN2 for the burn time. v02 had five burn lines and a
// different relay pin (RELAY_A PA17). The PWM duty the heaters need is
// UNVERIFIED; a plain on/off drive of BURN1 is the conservative use.
inline constexpr PinId kBurnRelayA = pb(15);
inline constexpr PinId kBurn1 = pb(31);
inline constexpr PinId kBurn2 = pa(15);

// --- External watchdog WDI: PA23 on v02/v04/v05. It must keep toggling;
// CircuitPython drives a 2 Hz PWM. The watchdog's timeout and window are
// UNVERIFIED (no datasheet value found): toggle at least every 500 ms.
inline constexpr PinId kWatchdogWdi = pa(23);

// --- Status light: PA21 is a NeoPixel (one GRB WS2812-type pixel) on v04 and
// v05, not a plain LED: it needs the 800 kHz one-wire protocol. v02 had a
// plain LED on PA21; v04 also names a status LED on PA16 (UNVERIFIED on v05,
// where PA16 is SCL2/RX2).
inline constexpr PinId kNeoPixel = pa(21);

// --- Other v05 lines.
inline constexpr PinId kVbusReset = pa(18);  // open drain

}  // namespace swarmsat::bsp::pycubed
