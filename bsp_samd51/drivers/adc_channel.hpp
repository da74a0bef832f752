// SAMD51 ADC: one converter (SamdAdc: reference, 12-bit result averaged in
// hardware, long sampling time, single conversions with a bounded wait) and
// its inputs (SamdAdcChannel: hal::AdcChannel for one AINn pin, millivolts
// at the pin). PyCubed's battery sits on PA06 = ADC0 AIN6 behind a
// 316k/110k divider; the divider is the caller's (Board::battery_divider_milli).
#pragma once
#include <cstdint>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/regs/adc.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "hal/adc.hpp"

namespace swarmsat::bsp {

struct AdcConfig {
  uint8_t refsel = regs::adc::kRefselIntvcc1;  // VDDANA, 3.3 V on PyCubed
  uint32_t reference_mv = 3300;
  // 2^n samples averaged to a 12-bit result; n <= 4 keeps 12 bits exact.
  uint8_t average_log2 = 4;
  // Sampling time (SAMPLEN + 1) ADC clocks: the battery divider is an 82 kOhm
  // source, so sample long (64 clocks at 3 MHz = 21 us).
  uint8_t samplen = regs::adc::kSamplenMax;
  uint32_t max_adc_hz = 3000000;  // CLK_ADC ceiling the prescaler stays under
};

// Smallest PRESCALER n (f_gclk / 2^(n+1)) that keeps CLK_ADC <= max_hz.
constexpr uint8_t adc_prescaler_for(uint32_t gclk_hz, uint32_t max_hz) {
  uint8_t n = 0;
  while (n < regs::adc::kCtrlaPrescalerMax && (gclk_hz >> (n + 1)) > max_hz) ++n;
  return n;
}

// A 12-bit code to millivolts at the pin: code / 4096 of the reference.
constexpr uint32_t adc_code_to_mv(uint32_t code, uint32_t reference_mv) {
  return (code * reference_mv + 2048u) / 4096u;
}

// CALIB for ADC `index` (0 or 1) from word 0 of NVM software calibration row
// SW0 (regs::kNvmSw0Address), which the board reads.
uint16_t adc_calib_from_sw0(uint32_t sw0_word0, uint8_t index);

class SamdAdc {
 public:
  // gclk_hz: the frequency of the GCLK channel feeding this ADC.
  SamdAdc(regs::Adc& regs, uint32_t gclk_hz, AdcConfig config, PollHook hook = {})
      : regs_(regs), gclk_hz_(gclk_hz), config_(config), hook_(hook) {}
  SamdAdc(const SamdAdc&) = delete;
  SamdAdc& operator=(const SamdAdc&) = delete;

  // Reset, calibration, prescaler, reference, resolution, averaging, enable,
  // and one conversion thrown away (the first after a reference change is off).
  hal::Status init(uint16_t calib);

  // One (averaged) conversion of AIN `muxpos` against GND; 12-bit code.
  hal::Status convert(uint8_t muxpos, uint16_t& code);

  uint32_t reference_mv() const { return config_.reference_mv; }
  uint32_t conversion_polls() const { return conversion_polls_; }  // bound of one wait
  uint32_t timeouts() const { return timeouts_; }

 private:
  bool sync(uint32_t bits);

  regs::Adc& regs_;
  uint32_t gclk_hz_;
  AdcConfig config_;
  PollHook hook_;
  bool ready_ = false;
  uint8_t muxpos_ = 0xFF;
  uint32_t conversion_polls_ = 0;
  uint32_t timeouts_ = 0;
};

class SamdAdcChannel final : public hal::AdcChannel {
 public:
  SamdAdcChannel(SamdAdc& adc, uint8_t muxpos) : adc_(adc), muxpos_(muxpos) {}

  // The pin to the analog function (mux B, digital input buffer off).
  hal::Status init(regs::Port& port, PinId pin);

  hal::Status read_mv(uint32_t& millivolts) override;

 private:
  SamdAdc& adc_;
  uint8_t muxpos_;
};

}  // namespace swarmsat::bsp
