#include "bsp_samd51/drivers/adc_channel.hpp"

#include <algorithm>

namespace swarmsat::bsp {
namespace {

namespace adc = regs::adc;

// Averaging beyond 16 samples turns the result into a shifted 16-bit sum.
constexpr uint8_t kMaxAverageLog2 = 4;
// Conversion of one sample: sampling, 12 bit cycles, and a little margin for
// the start synchronisation.
constexpr uint32_t kBitCycles = 12;
constexpr uint32_t kStartCycles = 4;

}  // namespace

uint16_t adc_calib_from_sw0(uint32_t sw0_word0, uint8_t index) {
  const uint32_t offset = index == 0 ? 0 : adc::kSw0Adc1Offset;
  const uint32_t biascomp = (sw0_word0 >> (adc::kSw0Adc0BiascompShift + offset)) & 0x7u;
  const uint32_t biasrefbuf = (sw0_word0 >> (adc::kSw0Adc0BiasrefbufShift + offset)) & 0x7u;
  const uint32_t biasr2r = (sw0_word0 >> (adc::kSw0Adc0Biasr2rShift + offset)) & 0x7u;
  return static_cast<uint16_t>((biascomp << adc::kCalibBiascompShift) |
                               (biasr2r << adc::kCalibBiasr2rShift) |
                               (biasrefbuf << adc::kCalibBiasrefbufShift));
}

bool SamdAdc::sync(uint32_t bits) {
  return wait_until([&] { return (regs_.SYNCBUSY & bits) == 0; }, kIoSyncPolls, hook_);
}

hal::Status SamdAdc::init(uint16_t calib) {
  ready_ = false;
  if (gclk_hz_ == 0 || config_.max_adc_hz == 0 || config_.samplen > adc::kSamplenMax)
    return hal::Status::invalid_argument;
  regs_.CTRLA = adc::kCtrlaSwrst;
  if (!sync(adc::kSyncbusySwrst)) return hal::Status::timeout;
  regs_.CALIB = calib;  // before enable: the bias settings are sampled then

  const uint8_t prescaler = adc_prescaler_for(gclk_hz_, config_.max_adc_hz);
  const auto ctrla = static_cast<uint16_t>(prescaler << adc::kCtrlaPrescalerShift);
  regs_.CTRLA = ctrla;  // PRESCALER is enable-protected
  regs_.REFCTRL = config_.refsel;
  if (!sync(adc::kSyncbusyRefctrl)) return hal::Status::timeout;

  const uint8_t avg = std::min(config_.average_log2, kMaxAverageLog2);
  const uint16_t ressel = avg > 0 ? adc::kResolution16Bit : adc::kResolution12Bit;
  regs_.CTRLB = static_cast<uint16_t>(ressel << adc::kCtrlbResselShift);  // single, right-adjusted
  if (!sync(adc::kSyncbusyCtrlb)) return hal::Status::timeout;
  // SAMPLENUM 2^avg samples, ADJRES = avg divides the sum back to 12 bits.
  regs_.AVGCTRL = static_cast<uint8_t>(avg | (avg << adc::kAvgctrlAdjresShift));
  if (!sync(adc::kSyncbusyAvgctrl)) return hal::Status::timeout;
  regs_.SAMPCTRL = config_.samplen;
  if (!sync(adc::kSyncbusySampctrl)) return hal::Status::timeout;

  regs_.CTRLA = static_cast<uint16_t>(ctrla | adc::kCtrlaEnable);
  if (!sync(adc::kSyncbusyEnable)) return hal::Status::timeout;

  const uint32_t adc_hz = gclk_hz_ >> (prescaler + 1);
  const uint64_t cycles =
      (1ull << avg) * (config_.samplen + 1u + kBitCycles) + kStartCycles;
  const auto conversion_us = static_cast<uint32_t>((cycles * 1000000ull + adc_hz - 1) / adc_hz);
  conversion_polls_ = polls_for_us(2 * conversion_us + 20);
  muxpos_ = 0xFF;
  ready_ = true;
  return hal::Status::ok;
}

hal::Status SamdAdc::convert(uint8_t muxpos, uint16_t& code) {
  if (!ready_) return hal::Status::io_error;
  if (muxpos > adc::kMuxposMax) return hal::Status::invalid_argument;
  const bool new_input = muxpos != muxpos_;
  if (new_input) {
    regs_.INPUTCTRL = static_cast<uint16_t>(muxpos | (adc::kMuxnegGnd << adc::kInputctrlMuxnegShift));
    if (!sync(adc::kSyncbusyInputctrl)) return hal::Status::timeout;
    muxpos_ = muxpos;
  }
  // After enable or an input change the first result is discarded.
  const int runs = new_input ? 2 : 1;
  for (int r = 0; r < runs; ++r) {
    regs_.SWTRIG = adc::kSwtrigStart;
    if (!sync(adc::kSyncbusySwtrig)) return hal::Status::timeout;
    if (!wait_until([&] { return (regs_.INTFLAG & adc::kIntResrdy) != 0; }, conversion_polls_,
                    hook_)) {
      ++timeouts_;
      muxpos_ = 0xFF;  // redo the discard next time
      return hal::Status::timeout;
    }
    code = regs_.RESULT;  // reading RESULT clears RESRDY
  }
  return hal::Status::ok;
}

hal::Status SamdAdcChannel::init(regs::Port& port, PinId pin) {
  return port_set_function(port, pin, kFunctionAnalog, false) ? hal::Status::ok
                                                              : hal::Status::invalid_argument;
}

hal::Status SamdAdcChannel::read_mv(uint32_t& millivolts) {
  uint16_t code = 0;
  if (const hal::Status s = adc_.convert(muxpos_, code); s != hal::Status::ok) return s;
  millivolts = adc_code_to_mv(code, adc_.reference_mv());
  return hal::Status::ok;
}

}  // namespace swarmsat::bsp
