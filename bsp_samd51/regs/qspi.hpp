// SAMD51 QSPI (hardware-facts §6: base 0x42003400, IRQ 134, APBC bit 13,
// AHB window 0x04000000; offsets and bits checked against the SAM E54 DFP
// component header, the same peripheral). Only the plain SPI-master mode
// (CTRLB.MODE = SPI) is used here: TXDATA/RXDATA move one character each,
// INTFLAG reports RXC/DRE/TXC/CSRISE, and with CSMODE = LASTXFER the chip
// select stays low until CTRLA.LASTXFER is written before the last
// character. The instruction registers (serial-memory mode) and the
// scrambler are laid out for the offsets but not used.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Qspi {
  volatile uint32_t CTRLA;     // 0x00 SWRST, ENABLE, LASTXFER
  volatile uint32_t CTRLB;     // 0x04 MODE, LOOPEN, WDRBT, SMEMREG, CSMODE, DATALEN, DLYBCT, DLYCS
  volatile uint32_t BAUD;      // 0x08 CPOL, CPHA, BAUD, DLYBS
  volatile uint32_t RXDATA;    // 0x0C (read-only)
  volatile uint32_t TXDATA;    // 0x10 (write-only)
  volatile uint32_t INTENCLR;  // 0x14
  volatile uint32_t INTENSET;  // 0x18
  volatile uint32_t INTFLAG;   // 0x1C write 1 to clear
  volatile uint32_t STATUS;    // 0x20 ENABLE, CSSTATUS (read-only)
  uint8_t reserved_24[0x0C];
  volatile uint32_t INSTRADDR;   // 0x30
  volatile uint32_t INSTRCTRL;   // 0x34
  volatile uint32_t INSTRFRAME;  // 0x38
  uint8_t reserved_3c[0x04];
  volatile uint32_t SCRAMBCTRL;  // 0x40
  volatile uint32_t SCRAMBKEY;   // 0x44 (write-only)
};
static_assert(offsetof(Qspi, CTRLB) == 0x04);
static_assert(offsetof(Qspi, BAUD) == 0x08);
static_assert(offsetof(Qspi, RXDATA) == 0x0C);
static_assert(offsetof(Qspi, TXDATA) == 0x10);
static_assert(offsetof(Qspi, INTENCLR) == 0x14);
static_assert(offsetof(Qspi, INTENSET) == 0x18);
static_assert(offsetof(Qspi, INTFLAG) == 0x1C);
static_assert(offsetof(Qspi, STATUS) == 0x20);
static_assert(offsetof(Qspi, INSTRADDR) == 0x30);
static_assert(offsetof(Qspi, INSTRCTRL) == 0x34);
static_assert(offsetof(Qspi, INSTRFRAME) == 0x38);
static_assert(offsetof(Qspi, SCRAMBCTRL) == 0x40);
static_assert(offsetof(Qspi, SCRAMBKEY) == 0x44);

struct QspiInstance {
  uintptr_t base;
  uint16_t irq;
  uint8_t apbc_bit;      // MCLK.APBCMASK
  uint8_t ahb_bit;       // MCLK.AHBMASK
  uintptr_t ahb_window;  // serial-memory mode only
};
inline constexpr QspiInstance kQspi{0x42003400, 134, 13, 13, 0x04000000};

namespace qspi {
// CTRLA
inline constexpr uint32_t kCtrlaSwrst = 1u << 0;
inline constexpr uint32_t kCtrlaEnable = 1u << 1;
inline constexpr uint32_t kCtrlaLastxfer = 1u << 24;
// CTRLB
inline constexpr uint32_t kCtrlbModeMemory = 1u << 0;  // 0 = SPI mode
inline constexpr uint32_t kCtrlbLoopen = 1u << 1;
inline constexpr uint32_t kCtrlbWdrbt = 1u << 2;  // wait for RXDATA to be read before the next transfer
inline constexpr uint32_t kCtrlbSmemreg = 1u << 3;
inline constexpr uint32_t kCtrlbCsmodeShift = 4;
inline constexpr uint32_t kCtrlbCsmodeMask = 0x3u << kCtrlbCsmodeShift;
inline constexpr uint32_t kCsmodeNoreload = 0;
inline constexpr uint32_t kCsmodeLastxfer = 1;
inline constexpr uint32_t kCsmodeSystematically = 2;
inline constexpr uint32_t kCtrlbDatalenShift = 8;  // 0 = 8 bits .. 8 = 16 bits
inline constexpr uint32_t kCtrlbDatalenMask = 0xFu << kCtrlbDatalenShift;
inline constexpr uint32_t kCtrlbDlybctShift = 16;  // delay between consecutive transfers
inline constexpr uint32_t kCtrlbDlycsShift = 24;   // minimum inactive CS time, in CLK_QSPI_AHB cycles
constexpr uint32_t ctrlb_csmode(uint32_t m) { return (m << kCtrlbCsmodeShift) & kCtrlbCsmodeMask; }
constexpr uint32_t ctrlb_dlycs(uint32_t cycles) { return (cycles & 0xFFu) << kCtrlbDlycsShift; }
// BAUD: SCK = f(CLK_QSPI_AHB) / (BAUD + 1)
inline constexpr uint32_t kBaudCpol = 1u << 0;
inline constexpr uint32_t kBaudCpha = 1u << 1;
inline constexpr uint32_t kBaudBaudShift = 8;
inline constexpr uint32_t kBaudBaudMask = 0xFFu << kBaudBaudShift;
inline constexpr uint32_t kBaudDlybsShift = 16;  // 0: half an SCK period from CS low to the first edge
constexpr uint32_t baud_baud(uint32_t b) { return (b << kBaudBaudShift) & kBaudBaudMask; }
// INTFLAG / INTENSET / INTENCLR
inline constexpr uint32_t kIntRxc = 1u << 0;
inline constexpr uint32_t kIntDre = 1u << 1;
inline constexpr uint32_t kIntTxc = 1u << 2;
inline constexpr uint32_t kIntError = 1u << 3;  // overrun
inline constexpr uint32_t kIntCsrise = 1u << 8;
inline constexpr uint32_t kIntInstrend = 1u << 10;
inline constexpr uint32_t kIntAll = kIntRxc | kIntDre | kIntTxc | kIntError | kIntCsrise | kIntInstrend;
// STATUS (reset 0x200: disabled, CS high)
inline constexpr uint32_t kStatusEnable = 1u << 1;
inline constexpr uint32_t kStatusCsstatus = 1u << 9;
}  // namespace qspi

}  // namespace swarmsat::bsp::regs
