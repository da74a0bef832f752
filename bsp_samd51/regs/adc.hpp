// SAMD51 ADC0/ADC1 (hardware-facts §6.6 [hdr]; REFSEL values and CALIB
// fields checked against the DFP component header). The factory bias
// calibration lives in NVM software calibration row SW0 and must be copied
// into CALIB before the ADC is enabled.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::bsp::regs {

struct Adc {
  volatile uint16_t CTRLA;      // 0x00
  volatile uint8_t EVCTRL;      // 0x02
  volatile uint8_t DBGCTRL;     // 0x03
  volatile uint16_t INPUTCTRL;  // 0x04
  volatile uint16_t CTRLB;      // 0x06
  volatile uint8_t REFCTRL;     // 0x08
  uint8_t reserved_09;
  volatile uint8_t AVGCTRL;     // 0x0A
  volatile uint8_t SAMPCTRL;    // 0x0B
  volatile uint16_t WINLT;      // 0x0C
  volatile uint16_t WINUT;      // 0x0E
  volatile uint16_t GAINCORR;   // 0x10
  volatile uint16_t OFFSETCORR; // 0x12
  volatile uint8_t SWTRIG;      // 0x14
  uint8_t reserved_15[0x17];
  volatile uint8_t INTENCLR;    // 0x2C
  volatile uint8_t INTENSET;    // 0x2D
  volatile uint8_t INTFLAG;     // 0x2E
  volatile uint8_t STATUS;      // 0x2F
  volatile uint32_t SYNCBUSY;   // 0x30
  volatile uint32_t DSEQDATA;   // 0x34
  volatile uint32_t DSEQCTRL;   // 0x38
  volatile uint32_t DSEQSTAT;   // 0x3C
  volatile uint16_t RESULT;     // 0x40
  uint8_t reserved_42[2];
  volatile uint16_t RESS;       // 0x44
  uint8_t reserved_46[2];
  volatile uint16_t CALIB;      // 0x48
};
static_assert(offsetof(Adc, CTRLA) == 0x00);
static_assert(offsetof(Adc, EVCTRL) == 0x02);
static_assert(offsetof(Adc, DBGCTRL) == 0x03);
static_assert(offsetof(Adc, INPUTCTRL) == 0x04);
static_assert(offsetof(Adc, CTRLB) == 0x06);
static_assert(offsetof(Adc, REFCTRL) == 0x08);
static_assert(offsetof(Adc, AVGCTRL) == 0x0A);
static_assert(offsetof(Adc, SAMPCTRL) == 0x0B);
static_assert(offsetof(Adc, WINLT) == 0x0C);
static_assert(offsetof(Adc, WINUT) == 0x0E);
static_assert(offsetof(Adc, GAINCORR) == 0x10);
static_assert(offsetof(Adc, OFFSETCORR) == 0x12);
static_assert(offsetof(Adc, SWTRIG) == 0x14);
static_assert(offsetof(Adc, INTENCLR) == 0x2C);
static_assert(offsetof(Adc, INTENSET) == 0x2D);
static_assert(offsetof(Adc, INTFLAG) == 0x2E);
static_assert(offsetof(Adc, STATUS) == 0x2F);
static_assert(offsetof(Adc, SYNCBUSY) == 0x30);
static_assert(offsetof(Adc, DSEQDATA) == 0x34);
static_assert(offsetof(Adc, DSEQCTRL) == 0x38);
static_assert(offsetof(Adc, DSEQSTAT) == 0x3C);
static_assert(offsetof(Adc, RESULT) == 0x40);
static_assert(offsetof(Adc, RESS) == 0x44);
static_assert(offsetof(Adc, CALIB) == 0x48);

namespace adc {
inline constexpr uint16_t kCtrlaSwrst = 1u << 0;
inline constexpr uint16_t kCtrlaEnable = 1u << 1;
inline constexpr uint16_t kCtrlaPrescalerShift = 8;  // PRESCALER 10:8, f = f_gclk / 2^(n+1)
inline constexpr uint16_t kCtrlaPrescalerMax = 7;    // /256
inline constexpr uint16_t kInputctrlMuxnegShift = 8; // MUXNEG 12:8
inline constexpr uint16_t kMuxnegGnd = 0x18;
inline constexpr uint16_t kMuxposMax = 0x1F;
inline constexpr uint16_t kCtrlbResselShift = 3;     // RESSEL 4:3
inline constexpr uint16_t kResolution12Bit = 0;
inline constexpr uint16_t kResolution16Bit = 1;      // required for accumulation/averaging
inline constexpr uint8_t kRefselIntref = 0x0;        // internal bandgap
inline constexpr uint8_t kRefselIntvcc0 = 0x2;       // VDDANA / 2
inline constexpr uint8_t kRefselIntvcc1 = 0x3;       // VDDANA
inline constexpr uint8_t kRefselArefa = 0x4;
inline constexpr uint8_t kAvgctrlAdjresShift = 4;    // SAMPLENUM 3:0, ADJRES 6:4
inline constexpr uint8_t kSamplenumMax = 0xA;        // 1024 samples
inline constexpr uint8_t kSamplenMax = 0x3F;         // SAMPCTRL.SAMPLEN 5:0: (n+1) CLK_ADC cycles
inline constexpr uint8_t kSwtrigFlush = 1u << 0;
inline constexpr uint8_t kSwtrigStart = 1u << 1;
inline constexpr uint8_t kIntResrdy = 1u << 0;
inline constexpr uint8_t kIntOverrun = 1u << 1;
inline constexpr uint32_t kSyncbusySwrst = 1u << 0;
inline constexpr uint32_t kSyncbusyEnable = 1u << 1;
inline constexpr uint32_t kSyncbusyInputctrl = 1u << 2;
inline constexpr uint32_t kSyncbusyCtrlb = 1u << 3;
inline constexpr uint32_t kSyncbusyRefctrl = 1u << 4;
inline constexpr uint32_t kSyncbusyAvgctrl = 1u << 5;
inline constexpr uint32_t kSyncbusySampctrl = 1u << 6;
inline constexpr uint32_t kSyncbusySwtrig = 1u << 11;
// CALIB fields and where NVM SW0 (0x00800080, first word) keeps them.
inline constexpr uint16_t kCalibBiascompShift = 0;    // 2:0
inline constexpr uint16_t kCalibBiasr2rShift = 4;     // 6:4
inline constexpr uint16_t kCalibBiasrefbufShift = 8;  // 10:8
inline constexpr uint32_t kSw0Adc0BiascompShift = 2;
inline constexpr uint32_t kSw0Adc0BiasrefbufShift = 5;
inline constexpr uint32_t kSw0Adc0Biasr2rShift = 8;
inline constexpr uint32_t kSw0Adc1Offset = 14;  // ADC1 fields sit 14 bits above ADC0's
}  // namespace adc

struct AdcInstance {
  uintptr_t base;
  uint8_t index;
  uint8_t gclk_channel;  // GCLK PCHCTRL index
  uint8_t irq_first;     // ADCx_0 (overrun/window), ADCx_1 = RESRDY
  uint8_t apbd_bit;      // MCLK.APBDMASK (off at reset)
};
inline constexpr AdcInstance kAdc0{0x43001C00, 0, 40, 118, 7};
inline constexpr AdcInstance kAdc1{0x43002000, 1, 41, 120, 8};
inline constexpr uintptr_t kNvmSw0Address = 0x00800080;  // software calibration row, word 0

}  // namespace swarmsat::bsp::regs
