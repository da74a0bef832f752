// Semtech SX1276 registers and fields used in LoRa mode (SX1276/77/78/79
// datasheet §6.4; hardware-facts.md §3). Addresses are 7 bits; bit 7 of the
// SPI address byte selects a write.
#pragma once
#include <cstdint>

namespace swarmsat::drivers::sx1276_reg {

inline constexpr uint8_t kWrite = 0x80;  // SPI address byte: wnr bit

inline constexpr uint8_t kFifo = 0x00;
inline constexpr uint8_t kOpMode = 0x01;
inline constexpr uint8_t kFrfMsb = 0x06;
inline constexpr uint8_t kFrfMid = 0x07;
inline constexpr uint8_t kFrfLsb = 0x08;
inline constexpr uint8_t kPaConfig = 0x09;
inline constexpr uint8_t kPaRamp = 0x0A;
inline constexpr uint8_t kOcp = 0x0B;
inline constexpr uint8_t kLna = 0x0C;
inline constexpr uint8_t kFifoAddrPtr = 0x0D;
inline constexpr uint8_t kFifoTxBaseAddr = 0x0E;
inline constexpr uint8_t kFifoRxBaseAddr = 0x0F;
inline constexpr uint8_t kFifoRxCurrentAddr = 0x10;
inline constexpr uint8_t kIrqFlagsMask = 0x11;
inline constexpr uint8_t kIrqFlags = 0x12;
inline constexpr uint8_t kRxNbBytes = 0x13;
inline constexpr uint8_t kModemStat = 0x18;
inline constexpr uint8_t kPktSnrValue = 0x19;
inline constexpr uint8_t kPktRssiValue = 0x1A;
inline constexpr uint8_t kRssiValue = 0x1B;
inline constexpr uint8_t kModemConfig1 = 0x1D;
inline constexpr uint8_t kModemConfig2 = 0x1E;
inline constexpr uint8_t kSymbTimeoutLsb = 0x1F;
inline constexpr uint8_t kPreambleMsb = 0x20;
inline constexpr uint8_t kPreambleLsb = 0x21;
inline constexpr uint8_t kPayloadLength = 0x22;
inline constexpr uint8_t kMaxPayloadLength = 0x23;
inline constexpr uint8_t kModemConfig3 = 0x26;
inline constexpr uint8_t kFeiMsb = 0x28;  // bits 3:0 = FreqError[19:16]
inline constexpr uint8_t kFeiMid = 0x29;
inline constexpr uint8_t kFeiLsb = 0x2A;
inline constexpr uint8_t kDetectOptimize = 0x31;
inline constexpr uint8_t kHighBwOptimize1 = 0x36;  // errata 2.1 (BW 500 kHz)
inline constexpr uint8_t kDetectionThreshold = 0x37;
inline constexpr uint8_t kSyncWord = 0x39;
inline constexpr uint8_t kHighBwOptimize2 = 0x3A;  // errata 2.1 (BW 500 kHz)
inline constexpr uint8_t kDioMapping1 = 0x40;
inline constexpr uint8_t kDioMapping2 = 0x41;
inline constexpr uint8_t kVersion = 0x42;
inline constexpr uint8_t kPaDac = 0x4D;

inline constexpr uint8_t kVersionSx1276 = 0x12;

// RegOpMode
inline constexpr uint8_t kOpLongRange = 0x80;  // LoRa; may change only in sleep
inline constexpr uint8_t kOpLowFrequency = 0x08;
inline constexpr uint8_t kOpModeMask = 0x07;
inline constexpr uint8_t kModeSleep = 0;
inline constexpr uint8_t kModeStandby = 1;
inline constexpr uint8_t kModeFsTx = 2;
inline constexpr uint8_t kModeTx = 3;
inline constexpr uint8_t kModeFsRx = 4;
inline constexpr uint8_t kModeRxContinuous = 5;
inline constexpr uint8_t kModeRxSingle = 6;
inline constexpr uint8_t kModeCad = 7;

// RegIrqFlags / RegIrqFlagsMask (write 1 to clear)
inline constexpr uint8_t kIrqRxTimeout = 0x80;
inline constexpr uint8_t kIrqRxDone = 0x40;
inline constexpr uint8_t kIrqPayloadCrcError = 0x20;
inline constexpr uint8_t kIrqValidHeader = 0x10;
inline constexpr uint8_t kIrqTxDone = 0x08;
inline constexpr uint8_t kIrqCadDone = 0x04;
inline constexpr uint8_t kIrqFhssChange = 0x02;
inline constexpr uint8_t kIrqCadDetected = 0x01;
inline constexpr uint8_t kIrqAll = 0xFF;

// RegDioMapping1 bits 7:6: DIO0 source in LoRa mode
inline constexpr uint8_t kDio0Shift = 6;
inline constexpr uint8_t kDio0RxDone = 0;
inline constexpr uint8_t kDio0TxDone = 1;
inline constexpr uint8_t kDio0CadDone = 2;

// RegPaConfig
inline constexpr uint8_t kPaSelectBoost = 0x80;
inline constexpr uint8_t kPaMaxPowerShift = 4;  // Pmax = 10.8 + 0.6 * MaxPower dBm (RFO)
// RegPaDac bits 2:0
inline constexpr uint8_t kPaDacDefault = 0x84;
inline constexpr uint8_t kPaDacBoost20dBm = 0x87;
// RegOcp: bit 5 on, trim 4:0 (Imax = 45 + 5*trim mA up to 15, -30 + 10*trim mA from 16 to 27)
inline constexpr uint8_t kOcpOn = 0x20;
// RegLna: G1 (max gain) in 7:5, LnaBoostHf 150 % in 1:0
inline constexpr uint8_t kLnaMaxGainBoostHf = 0x23;

// RegModemConfig1: BW 7:4, CodingRate 3:1, ImplicitHeaderModeOn 0
inline constexpr uint8_t kMc1BwShift = 4;
inline constexpr uint8_t kMc1CrShift = 1;
inline constexpr uint8_t kMc1ImplicitHeader = 0x01;
// RegModemConfig2: SF 7:4, TxContinuousMode 3, RxPayloadCrcOn 2, SymbTimeout[9:8] 1:0
inline constexpr uint8_t kMc2SfShift = 4;
inline constexpr uint8_t kMc2RxPayloadCrcOn = 0x04;
inline constexpr uint8_t kMc2SymbTimeoutMsbMask = 0x03;
// RegModemConfig3: LowDataRateOptimize 3, AgcAutoOn 2
inline constexpr uint8_t kMc3LowDataRateOptimize = 0x08;
inline constexpr uint8_t kMc3AgcAutoOn = 0x04;

// Detection settings for SF7..SF12 (SF6 needs 0x05 / 0x0C and implicit header).
inline constexpr uint8_t kDetectOptimizeSf7to12 = 0xC3;
inline constexpr uint8_t kDetectionThresholdSf7to12 = 0x0A;

// RSSI offsets (datasheet §5.5.5): RSSI = offset + PktRssiValue [+ SNR when SNR < 0].
inline constexpr int kRssiOffsetHf = -157;
inline constexpr int kRssiOffsetLf = -164;
// Above this carrier the HF port (band 1) is in use: Semtech's reference
// driver's RF_MID_BAND_THRESH.
inline constexpr uint32_t kMidBandThresholdHz = 525000000;

inline constexpr uint32_t kCrystalHz = 32000000;

}  // namespace swarmsat::drivers::sx1276_reg
