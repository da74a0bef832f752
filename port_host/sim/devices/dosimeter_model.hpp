// The TID dosimeter at the bus level (docs/dosimeter.md): a TI ADS122C04
// 24-bit I2C ADC whose AIN0 and AIN1 carry two RADFET-style p-MOS sensors,
// read at the current its IDACs force into them, and whose internal sensor
// reads the board temperature. The real firmware driver
// (firmware/drivers/ads122c04) runs against it unchanged.
//
// The chip (data sheet SBAS751B): commands RESET, START/SYNC, POWERDOWN,
// RDATA, RREG, WREG, several per write frame; the four configuration
// registers (DRDY in register 2 is read only, set when a conversion ends,
// cleared by RDATA, a new START or a reset); single-shot and continuous
// conversions with the data sheet's conversion times (Table 12) in
// simulated time; WREG restarts a conversion in progress; the input
// multiplexer (differential, single ended, the reference and supply
// monitors), gain, internal 2.048 V / external / supply reference; the
// 14-bit temperature sensor; two's-complement codes clipped at full scale.
// Results are computed lazily, at the end time of the conversion, whenever
// the chip is next addressed, so the model has no events of its own.
//
// The sensors: a RADFET read at current I shows V = Vth + Vov * sqrt(I / I0),
// where Vth = v0 - Vov + a * D^b + tc * (T - t_ref) and Vov is the overdrive
// at the read current I0 (10 µA): at I0 the reading is the firmware's assumed
// response v0 + a * D^b + tc * (T - t_ref). Unbiased (no IDAC on its pin) a
// sensor reads 0 V; the IDAC's compliance (AVDD - 0.4 V) caps the pin.
// Input noise is Gaussian and seeded. The dose D accumulates the
// environment's dose rate on a fixed grid of integration_step_s (midpoint
// rule), so its value at a time does not depend on when the chip was read.
//
// set_environment() takes the dose rate and the board temperature as
// functions of simulated time; dose_rate_gy_per_s(lat, lon, alt) below is a
// simple documented model of the rate along an orbit to build the first from.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>

#include "port_host/sim/devices/device_model.hpp"

namespace swarmsat::sim {

// --- the radiation environment -----------------------------------------------
//
// Dose rate in silicon behind a CubeSat's light shielding, Gy/s, as three
// terms (docs/dosimeter.md, "Environment"):
//   background  galactic cosmic rays, 0.1 mGy/day at the geomagnetic equator
//               rising as 1 + 3 sin^2(geomagnetic latitude) toward the poles
//               (lower cut-off rigidity);
//   SAA         trapped protons of the South Atlantic Anomaly: a Gaussian bump
//               centred at 30°S 45°W, sigma 10° in latitude and 25° in
//               longitude, 1 µGy/s at its peak at 525 km;
//   horns       outer-belt electrons where the belt's field lines (L ≈ 4..6)
//               reach low altitude: a Gaussian in |geomagnetic latitude|
//               centred at 62°, sigma 5°, 0.07 µGy/s at its peak at 525 km.
// The trapped terms scale with altitude as exp((alt - 525 km) / 100 km)
// (altitude clamped to 200..2000 km). Geomagnetic latitude is that of a
// centred dipole with its north pole at 80.7°N 72.7°W (IGRF-13, 2020).
// Averaged over a day of a 525 km sun-synchronous orbit: about 3.3 mGy/day
// (0.25 background, 2.1 SAA, 0.9 horns), "a few mGy per day".
struct DoseRateTerms {
  double background = 0;
  double saa = 0;
  double horns = 0;
  double total() const { return background + saa + horns; }
};
DoseRateTerms dose_rate_terms(double lat_deg, double lon_deg, double alt_km);
double dose_rate_gy_per_s(double lat_deg, double lon_deg, double alt_km);
double geomagnetic_latitude_deg(double lat_deg, double lon_deg);

// The default environment of a model nobody wired: 3 mGy/day, 20 °C.
inline constexpr double kDefaultDoseRateGyPerS = 3.0e-3 / 86400.0;
inline constexpr double kDefaultTemperatureC = 20.0;

// --- the chip and its sensors ------------------------------------------------

struct RadfetModelParams {
  double v0_v = 1.800;          // reading at I0, zero dose, t_ref
  double a_v = 5.0e-3;          // V per Gy^b
  double b = 1.0;
  double tc_v_per_c = -2.5e-3;  // at I0
  double t_ref_c = 25.0;
  double read_current_a = 10e-6;  // I0
  double overdrive_v = 0.30;      // Vov at I0 (saturation: grows as sqrt(I))
};

struct DosimeterModelParams {
  RadfetModelParams radfet[2] = {{1.800}, {1.850}};
  double reference_v = 2.5;  // on REFP/REFN
  double avdd_v = 3.3;
  double noise_v_rms = 1.0e-6;      // input referred, per conversion (20 SPS, PGA bypassed)
  double temperature_noise_c = 0.0; // added to the die temperature before quantisation
  double integration_step_s = 10.0;
  double initial_dose_gy = 0.0;     // dose at t = 0 (a sensor flown before)
};

class DosimeterModel final : public I2cModel {
 public:
  static constexpr uint8_t kAddress = 0x40;  // A0 = A1 = DGND

  explicit DosimeterModel(uint64_t seed = 1, const DosimeterModelParams& p = {});

  hal::Status transfer(uint64_t now_us, const uint8_t* wdata, size_t wlen, uint8_t* rdata,
                       size_t rlen) override;

  // The dose rate (Gy/s, negative values count as 0) and the board
  // temperature (°C) at a simulated time. Either may be empty: the default.
  void set_environment(std::function<double(uint64_t t_us)> dose_rate_gy_per_s,
                       std::function<double(uint64_t t_us)> temperature_c);

  // Truth: the accumulated dose, a sensor's noiseless reading at its read
  // current, the temperature. dose_gy() advances the integration grid.
  double dose_gy(uint64_t t_us);
  double radfet_volts(int sensor, uint64_t t_us);
  double temperature_c(uint64_t t_us) const;

  // Faults: absent NACKs every transaction; stuck never ends a conversion.
  void set_absent(bool absent) { absent_ = absent; }
  void set_stuck(bool stuck) { stuck_ = stuck; }

  // What a test may look at.
  uint8_t reg(int i) const { return reg_[i & 3]; }
  bool converting() const { return converting_; }
  uint32_t conversions() const { return conversions_; }
  uint32_t transactions() const { return transactions_; }
  uint32_t protocol_errors() const { return protocol_errors_; }
  // Conversion time of the current settings, µs (single shot, Table 12).
  double conversion_time_us() const;
  const DosimeterModelParams& params() const { return p_; }

 private:
  void power_on_reset();
  void update(uint64_t now_us);
  void start_conversion(uint64_t now_us);
  int32_t convert(uint64_t at_us);
  double pin_volts(int pin, uint64_t at_us);
  double pin_current_a(int pin) const;

  DosimeterModelParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::function<double(uint64_t)> rate_;
  std::function<double(uint64_t)> temp_;
  // Dose on the integration grid: dose_ at grid_k_ * step.
  double dose_ = 0;
  uint64_t grid_k_ = 0;
  uint64_t step_us_ = 10000000;

  uint8_t reg_[4] = {};
  bool drdy_ = false;
  bool converting_ = false;
  bool powered_down_ = false;
  uint64_t conv_start_us_ = 0;
  int32_t data_ = 0;
  bool absent_ = false;
  bool stuck_ = false;
  uint32_t conversions_ = 0;
  uint32_t transactions_ = 0;
  uint32_t protocol_errors_ = 0;
};

}  // namespace swarmsat::sim
