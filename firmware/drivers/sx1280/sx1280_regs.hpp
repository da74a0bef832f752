// Semtech SX1280 command opcodes, registers, IRQ bits and parameter
// encodings used by the driver (hardware-facts.md §1.2-§1.5; the sources
// and confidence tags are there; docs/sx1280.md says which were chosen).
#pragma once
#include <cstdint>

namespace swarmsat::drivers::sx1280_reg {

// --- opcodes ------------------------------------------------------------------
inline constexpr uint8_t kGetStatus = 0xC0;
inline constexpr uint8_t kWriteRegister = 0x18;
inline constexpr uint8_t kReadRegister = 0x19;
inline constexpr uint8_t kWriteBuffer = 0x1A;
inline constexpr uint8_t kReadBuffer = 0x1B;
inline constexpr uint8_t kSetSleep = 0x84;
inline constexpr uint8_t kSetStandby = 0x80;
inline constexpr uint8_t kSetTx = 0x83;
inline constexpr uint8_t kSetRx = 0x82;
inline constexpr uint8_t kSetPacketType = 0x8A;
inline constexpr uint8_t kGetPacketType = 0x03;
inline constexpr uint8_t kSetRfFrequency = 0x86;
inline constexpr uint8_t kSetTxParams = 0x8E;
inline constexpr uint8_t kSetBufferBaseAddress = 0x8F;
inline constexpr uint8_t kSetModulationParams = 0x8B;
inline constexpr uint8_t kSetPacketParams = 0x8C;
inline constexpr uint8_t kGetRxBufferStatus = 0x17;
inline constexpr uint8_t kGetPacketStatus = 0x1D;
inline constexpr uint8_t kSetDioIrqParams = 0x8D;
inline constexpr uint8_t kGetIrqStatus = 0x15;
inline constexpr uint8_t kClrIrqStatus = 0x97;
inline constexpr uint8_t kSetRegulatorMode = 0x96;
inline constexpr uint8_t kSetRangingRole = 0xA3;

// --- parameters ---------------------------------------------------------------
inline constexpr uint8_t kStandbyRc = 0x00;
inline constexpr uint8_t kStandbyXosc = 0x01;
inline constexpr uint8_t kSleepKeepDataRam = 0x01;  // configuration retained
inline constexpr uint8_t kPacketTypeLora = 0x01;
inline constexpr uint8_t kPacketTypeRanging = 0x02;
inline constexpr uint8_t kRegulatorDcDc = 0x01;
inline constexpr uint8_t kRoleSlave = 0x00;
inline constexpr uint8_t kRoleMaster = 0x01;
inline constexpr uint8_t kHeaderExplicit = 0x00;
inline constexpr uint8_t kCrcOn = 0x20;
inline constexpr uint8_t kIqStandard = 0x40;
inline constexpr uint8_t kIqInverted = 0x00;
inline constexpr uint8_t kPeriodBase15us625 = 0x00;  // SetTx/SetRx timeout steps
inline constexpr uint8_t kPeriodBase1ms = 0x02;
inline constexpr uint8_t kPeriodBase4ms = 0x03;
inline constexpr uint16_t kRxContinuous = 0xFFFF;
inline constexpr uint32_t kCrystalHz = 52000000;  // RfFreq = f * 2^18 / 52 MHz

// --- status byte -------------------------------------------------------------
inline constexpr uint8_t kStatusModeShift = 5;
inline constexpr uint8_t kStatusCmdShift = 2;
inline constexpr uint8_t kModeStdbyRc = 2;
inline constexpr uint8_t kModeTx = 6;
inline constexpr uint8_t kCmdProcessingError = 4;
inline constexpr uint8_t kCmdExecFailure = 5;

// --- IRQ ----------------------------------------------------------------------
inline constexpr uint16_t kIrqTxDone = 0x0001;
inline constexpr uint16_t kIrqRxDone = 0x0002;
inline constexpr uint16_t kIrqHeaderValid = 0x0010;
inline constexpr uint16_t kIrqHeaderError = 0x0020;
inline constexpr uint16_t kIrqCrcError = 0x0040;
inline constexpr uint16_t kIrqSlaveResponseDone = 0x0080;
inline constexpr uint16_t kIrqSlaveRequestDiscard = 0x0100;
inline constexpr uint16_t kIrqMasterResultValid = 0x0200;
inline constexpr uint16_t kIrqMasterTimeout = 0x0400;
inline constexpr uint16_t kIrqSlaveRequestValid = 0x0800;
inline constexpr uint16_t kIrqRxTxTimeout = 0x4000;
inline constexpr uint16_t kIrqAll = 0xFFFF;

// --- registers ----------------------------------------------------------------
inline constexpr uint16_t kRegVersionString = 0x01F0;       // ASCII, starts "SX1280"
inline constexpr uint16_t kRegRangingRequestAddr = 0x0912;  // master, MSB first, 4 bytes
inline constexpr uint16_t kRegRangingDeviceAddr = 0x0916;   // slave, MSB first, 4 bytes
inline constexpr uint16_t kRegRangingResultMux = 0x0924;    // bits 5:4, 00 = raw
inline constexpr uint8_t kResultMuxMask = 0xCF;
inline constexpr uint16_t kRegSfTweak = 0x0925;               // datasheet §14.4.1 (RL, MH)
inline constexpr uint16_t kRegRangingCalibration = 0x092C;    // MSB; LSB at 0x092D
inline constexpr uint16_t kRegRangingIdCheckLength = 0x0931;  // bits 7:6
inline constexpr uint16_t kRegFreqErrorCorrection = 0x093C;   // bit 0 (RL)
inline constexpr uint16_t kRegFei = 0x0954;                   // 20-bit, 0x0954..0x0956
inline constexpr uint16_t kRegRangingResult = 0x0961;         // 24-bit, MSB first
inline constexpr uint16_t kRegRangingRssi = 0x0964;           // -v/2 dBm
inline constexpr uint16_t kRegRangingFreeze = 0x097F;         // bit 1
inline constexpr uint8_t kRangingFreezeBit = 0x02;

// 0x0925 value for a spreading factor (SF5/6, SF7/8, SF9..12).
constexpr uint8_t sf_tweak(uint8_t sf) { return sf <= 6 ? 0x1E : sf <= 8 ? 0x37 : 0x32; }

}  // namespace swarmsat::drivers::sx1280_reg
