// The simulated board: which wire bus, chip select and pin ids stand for
// which device. Shared by the nodes' compositions (port_host/node, bsp_qemu)
// and the simulator's models (port_host/sim), as a board's schematic is
// shared by its firmware and its hardware.
#pragma once
#include <cstdint>

namespace hal::wire::board {

// Console UART and internal NVM.
inline constexpr uint8_t kConsoleUart = 0;
inline constexpr uint8_t kNvmStorage = 0;
// Its layout: the boot record's two 8 KiB erase units, then the command
// sequence store's two (the simulator's NVM is 32 KiB).
inline constexpr uint32_t kNvmSize = 32768;
inline constexpr uint32_t kNvmBootRecordBase = 0;
inline constexpr uint32_t kNvmCommandStoreBase = 16384;
inline constexpr uint8_t kBatteryAdc = 0;
// The solar / charger current (PyCubed L1PROG, AIN7), at the ADC pin: the
// node reads millivolts and scales them by 988/6040 mA per mV.
inline constexpr uint8_t kSolarAdc = 1;

// The TID dosimeter's ADC (TI ADS122C04, A0 = A1 = DGND) on I2C bus 0
// (docs/dosimeter.md).
inline constexpr uint8_t kDosimeterI2cBus = 0;
inline constexpr uint8_t kDosimeterI2cAddress = 0x40;

// The flight log's SPI NOR flash on its own bus (docs/formats/log-records.md).
inline constexpr uint8_t kLogFlashSpiBus = 1;
inline constexpr uint8_t kLogFlashCs = 0;

// UHF radio (SX1276) on SPI bus 0, chip select 0.
inline constexpr uint8_t kRadioSpiBus = 0;
inline constexpr uint8_t kUhfCs = 0;
inline constexpr uint16_t kUhfResetPin = 0x0100;
inline constexpr uint16_t kUhfDio0Pin = 0x0101;
// EN_GPS (PyCubed PB01): high powers the GPS receiver.
inline constexpr uint16_t kGpsEnablePin = 0x0102;

// S-band radio (SX1280, the PyCubed v04 second radio slot: CS PB09, RST PB14,
// BUSY PB07, DIO1 PB06) on the radios' SPI bus 0, chip select 1. NRESET is an
// output, BUSY and DIO1 are inputs the model drives.
inline constexpr uint8_t kSbandCs = 1;
inline constexpr uint16_t kSbandResetPin = 0x0103;
inline constexpr uint16_t kSbandBusyPin = 0x0104;
inline constexpr uint16_t kSbandDio1Pin = 0x0105;

// The GPS receiver (SkyTraq S1216) on UART 1, 9600 baud at power-on.
inline constexpr uint8_t kGpsUart = 1;

// Event bits the host board assigns (hal::EventMask).
inline constexpr uint32_t kEventConsoleRx = 1u << 0;
inline constexpr uint32_t kEventUhfDio0 = 1u << 1;
inline constexpr uint32_t kEventGpsRx = 1u << 2;
inline constexpr uint32_t kEventSbandDio1 = 1u << 3;  // hal::kEventShutdown is 1 << 31

}  // namespace hal::wire::board
