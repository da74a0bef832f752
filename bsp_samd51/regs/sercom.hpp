// SAMD51 SERCOM: one register block with three views, SPI master, I2C master
// and USART (hardware-facts §6.4 [hdr], offsets checked against the DFP
// component header). A driver uses one view of the union only.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct SercomSpi {
  volatile uint32_t CTRLA;     // 0x00
  volatile uint32_t CTRLB;     // 0x04
  volatile uint32_t CTRLC;     // 0x08
  volatile uint8_t BAUD;       // 0x0C
  uint8_t reserved_0d[7];
  volatile uint8_t INTENCLR;   // 0x14
  uint8_t reserved_15;
  volatile uint8_t INTENSET;   // 0x16
  uint8_t reserved_17;
  volatile uint8_t INTFLAG;    // 0x18
  uint8_t reserved_19;
  volatile uint16_t STATUS;    // 0x1A
  volatile uint32_t SYNCBUSY;  // 0x1C
  uint8_t reserved_20[2];
  volatile uint16_t LENGTH;    // 0x22
  volatile uint32_t ADDR;      // 0x24
  volatile uint32_t DATA;      // 0x28
  uint8_t reserved_2c[4];
  volatile uint8_t DBGCTRL;    // 0x30
  uint8_t reserved_31[3];
};

struct SercomI2cm {
  volatile uint32_t CTRLA;     // 0x00
  volatile uint32_t CTRLB;     // 0x04
  volatile uint32_t CTRLC;     // 0x08
  volatile uint32_t BAUD;      // 0x0C BAUD 7:0, BAUDLOW 15:8, HSBAUD 23:16, HSBAUDLOW 31:24
  uint8_t reserved_10[4];
  volatile uint8_t INTENCLR;   // 0x14
  uint8_t reserved_15;
  volatile uint8_t INTENSET;   // 0x16
  uint8_t reserved_17;
  volatile uint8_t INTFLAG;    // 0x18
  uint8_t reserved_19;
  volatile uint16_t STATUS;    // 0x1A
  volatile uint32_t SYNCBUSY;  // 0x1C
  uint8_t reserved_20[4];
  volatile uint32_t ADDR;      // 0x24
  volatile uint32_t DATA;      // 0x28
  uint8_t reserved_2c[4];
  volatile uint8_t DBGCTRL;    // 0x30
  uint8_t reserved_31[3];
};

struct SercomUsart {
  volatile uint32_t CTRLA;     // 0x00
  volatile uint32_t CTRLB;     // 0x04
  volatile uint32_t CTRLC;     // 0x08
  volatile uint16_t BAUD;      // 0x0C
  volatile uint8_t RXPL;       // 0x0E
  uint8_t reserved_0f[5];
  volatile uint8_t INTENCLR;   // 0x14
  uint8_t reserved_15;
  volatile uint8_t INTENSET;   // 0x16
  uint8_t reserved_17;
  volatile uint8_t INTFLAG;    // 0x18
  uint8_t reserved_19;
  volatile uint16_t STATUS;    // 0x1A
  volatile uint32_t SYNCBUSY;  // 0x1C
  volatile uint8_t RXERRCNT;   // 0x20
  uint8_t reserved_21;
  volatile uint16_t LENGTH;    // 0x22
  uint8_t reserved_24[4];
  volatile uint32_t DATA;      // 0x28
  uint8_t reserved_2c[4];
  volatile uint8_t DBGCTRL;    // 0x30
  uint8_t reserved_31[3];
};

union Sercom {
  SercomSpi spi;
  SercomI2cm i2cm;
  SercomUsart usart;
};

// The registers every mode has sit at the same offsets in all three views.
template <typename View>
constexpr bool has_common_sercom_layout() {
  return offsetof(View, CTRLA) == 0x00 && offsetof(View, CTRLB) == 0x04 &&
         offsetof(View, CTRLC) == 0x08 && offsetof(View, BAUD) == 0x0C &&
         offsetof(View, INTENCLR) == 0x14 && offsetof(View, INTENSET) == 0x16 &&
         offsetof(View, INTFLAG) == 0x18 && offsetof(View, STATUS) == 0x1A &&
         offsetof(View, SYNCBUSY) == 0x1C && offsetof(View, DATA) == 0x28 &&
         offsetof(View, DBGCTRL) == 0x30 && sizeof(View) == 0x34;
}
static_assert(has_common_sercom_layout<SercomSpi>());
static_assert(has_common_sercom_layout<SercomI2cm>());
static_assert(has_common_sercom_layout<SercomUsart>());
static_assert(offsetof(SercomSpi, LENGTH) == 0x22);
static_assert(offsetof(SercomSpi, ADDR) == 0x24);
static_assert(offsetof(SercomI2cm, ADDR) == 0x24);
static_assert(offsetof(SercomUsart, RXPL) == 0x0E);
static_assert(offsetof(SercomUsart, RXERRCNT) == 0x20);
static_assert(offsetof(SercomUsart, LENGTH) == 0x22);
static_assert(sizeof(Sercom) == 0x34);

// Bits shared by the three modes.
namespace sercom {
inline constexpr uint32_t kCtrlaSwrst = 1u << 0;
inline constexpr uint32_t kCtrlaEnable = 1u << 1;
inline constexpr uint32_t kCtrlaModeShift = 2;  // MODE 4:2
inline constexpr uint32_t kCtrlaModeMask = 0x7u << kCtrlaModeShift;
inline constexpr uint32_t kCtrlaRunstdby = 1u << 7;
inline constexpr uint32_t kModeUsartInternalClock = 1;
inline constexpr uint32_t kModeSpiMaster = 3;
inline constexpr uint32_t kModeI2cMaster = 5;
inline constexpr uint32_t kSyncbusySwrst = 1u << 0;
inline constexpr uint32_t kSyncbusyEnable = 1u << 1;
constexpr uint32_t ctrla_mode(uint32_t mode) { return (mode << kCtrlaModeShift) & kCtrlaModeMask; }
}  // namespace sercom

namespace spi {
inline constexpr uint32_t kCtrlaDopoShift = 16;  // DOPO 17:16
inline constexpr uint32_t kCtrlaDipoShift = 20;  // DIPO 21:20
inline constexpr uint32_t kCtrlaCpha = 1u << 28;
inline constexpr uint32_t kCtrlaCpol = 1u << 29;
inline constexpr uint32_t kCtrlaDordLsbFirst = 1u << 30;
inline constexpr uint32_t kCtrlbRxen = 1u << 17;  // CHSIZE 2:0 = 0: 8-bit characters
inline constexpr uint32_t kSyncbusyCtrlb = 1u << 2;
inline constexpr uint8_t kIntDre = 1u << 0;
inline constexpr uint8_t kIntTxc = 1u << 1;
inline constexpr uint8_t kIntRxc = 1u << 2;
inline constexpr uint16_t kStatusBufovf = 1u << 2;
}  // namespace spi

namespace i2cm {
inline constexpr uint32_t kCtrlaSdaholdShift = 20;  // SDAHOLD 21:20
inline constexpr uint32_t kSdahold450ns = 2;        // 300-600 ns
inline constexpr uint32_t kCtrlaSpeedShift = 24;    // SPEED 25:24, 0 = standard and fast mode
inline constexpr uint32_t kCtrlaSclsm = 1u << 27;
inline constexpr uint32_t kCtrlaLowtouten = 1u << 30;
inline constexpr uint32_t kCtrlbSmen = 1u << 8;
inline constexpr uint32_t kCtrlbQcen = 1u << 9;
inline constexpr uint32_t kCtrlbCmdShift = 16;  // CMD 17:16
inline constexpr uint32_t kCtrlbCmdMask = 0x3u << kCtrlbCmdShift;
inline constexpr uint32_t kCmdRepeatedStart = 1;
inline constexpr uint32_t kCmdByteRead = 2;  // acknowledge action, then read the next byte
inline constexpr uint32_t kCmdStop = 3;      // acknowledge action, then STOP
inline constexpr uint32_t kCtrlbAckactNack = 1u << 18;
inline constexpr uint32_t kBaudLowShift = 8;
inline constexpr uint8_t kIntMb = 1u << 0;  // master on bus: write done, or error
inline constexpr uint8_t kIntSb = 1u << 1;  // slave on bus: a read byte arrived
inline constexpr uint8_t kIntError = 1u << 7;
inline constexpr uint16_t kStatusBuserr = 1u << 0;
inline constexpr uint16_t kStatusArblost = 1u << 1;
inline constexpr uint16_t kStatusRxnack = 1u << 2;
inline constexpr uint16_t kStatusBusstateShift = 4;  // BUSSTATE 5:4
inline constexpr uint16_t kStatusBusstateMask = 0x3u << kStatusBusstateShift;
inline constexpr uint16_t kBusUnknown = 0;
inline constexpr uint16_t kBusIdle = 1;
inline constexpr uint16_t kBusOwner = 2;
inline constexpr uint16_t kBusBusy = 3;
inline constexpr uint16_t kStatusLowtout = 1u << 6;
inline constexpr uint16_t kStatusClkhold = 1u << 7;
inline constexpr uint32_t kSyncbusySysop = 1u << 2;  // ADDR, DATA, CTRLB.CMD, STATUS.BUSSTATE writes
inline constexpr uint32_t kAddrMask = 0x7FF;
constexpr uint16_t busstate(uint16_t status) {
  return static_cast<uint16_t>((status & kStatusBusstateMask) >> kStatusBusstateShift);
}
}  // namespace i2cm

namespace usart {
inline constexpr uint32_t kCtrlaSamprShift = 13;  // SAMPR 15:13, 0 = 16x arithmetic
inline constexpr uint32_t kCtrlaTxpoShift = 16;   // TXPO 17:16
inline constexpr uint32_t kCtrlaRxpoShift = 20;   // RXPO 21:20
inline constexpr uint32_t kCtrlaFormShift = 24;   // FORM 27:24, 0 = no parity
inline constexpr uint32_t kCtrlaCmodeSync = 1u << 28;
inline constexpr uint32_t kCtrlaDordLsbFirst = 1u << 30;  // UART frames are LSB first
inline constexpr uint32_t kCtrlbSbmode2 = 1u << 6;        // 0: one stop bit
inline constexpr uint32_t kCtrlbTxen = 1u << 16;
inline constexpr uint32_t kCtrlbRxen = 1u << 17;
inline constexpr uint32_t kSyncbusyCtrlb = 1u << 2;
inline constexpr uint8_t kIntDre = 1u << 0;
inline constexpr uint8_t kIntTxc = 1u << 1;
inline constexpr uint8_t kIntRxc = 1u << 2;
inline constexpr uint8_t kIntRxs = 1u << 3;
inline constexpr uint8_t kIntError = 1u << 7;
inline constexpr uint16_t kStatusPerr = 1u << 0;
inline constexpr uint16_t kStatusFerr = 1u << 1;
inline constexpr uint16_t kStatusBufovf = 1u << 2;
}  // namespace usart

enum class ApbBus : uint8_t { a, b, c, d };  // which MCLK.APBxMASK gates the instance

struct SercomInstance {
  uintptr_t base;
  uint8_t index;
  uint8_t gclk_core;  // GCLK PCHCTRL index of GCLK_SERCOMx_CORE
  uint8_t irq_first;  // SERCOMx_0 (DRE/MB); _1 TXC/SB, _2 RXC, _3 the rest incl. ERROR
  ApbBus apb;
  uint8_t apb_bit;
};
// hardware-facts §6.1 (bases), §6.2 (IRQs), §6.5 (GCLK channels, APB bits).
// SERCOM6/7 exist only on the N/P packages.
inline constexpr SercomInstance kSercom0{0x40003000, 0, 7, 46, ApbBus::a, 12};
inline constexpr SercomInstance kSercom1{0x40003400, 1, 8, 50, ApbBus::a, 13};
inline constexpr SercomInstance kSercom2{0x41012000, 2, 23, 54, ApbBus::b, 9};
inline constexpr SercomInstance kSercom3{0x41014000, 3, 24, 58, ApbBus::b, 10};
inline constexpr SercomInstance kSercom4{0x43000000, 4, 34, 62, ApbBus::d, 0};
inline constexpr SercomInstance kSercom5{0x43000400, 5, 35, 66, ApbBus::d, 1};
inline constexpr uint8_t kGclkSercomSlow = 3;  // shared GCLK_SERCOMx_SLOW (I2C timeouts only)

}  // namespace swarmsat::bsp::regs
