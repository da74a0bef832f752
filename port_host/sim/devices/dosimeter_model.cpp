#include "port_host/sim/devices/dosimeter_model.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDayS = 86400.0;
constexpr double deg(double rad) { return rad * 180.0 / kPi; }
constexpr double rad(double deg) { return deg * kPi / 180.0; }

// Environment constants (docs/dosimeter.md, "Environment").
constexpr double kBackgroundGyPerS = 0.10e-3 / kDayS;
constexpr double kSaaPeakGyPerS = 1.0e-6;
constexpr double kSaaLatDeg = -30.0, kSaaLonDeg = -45.0;
constexpr double kSaaSigmaLatDeg = 10.0, kSaaSigmaLonDeg = 25.0;
constexpr double kHornPeakGyPerS = 0.07e-6;
constexpr double kHornLatDeg = 62.0, kHornSigmaDeg = 5.0;
constexpr double kRefAltKm = 525.0, kScaleHeightKm = 100.0;
constexpr double kDipolePoleLatDeg = 80.7, kDipolePoleLonDeg = -72.7;

// The ADS122C04's register fields and timing, as the chip defines them
// (the firmware driver has its own copy: the simulator never includes
// firmware/).
constexpr uint8_t kDrdy = 0x80;
constexpr uint8_t kTs = 0x01;
constexpr uint8_t kCm = 0x08;
constexpr uint8_t kTurbo = 0x10;
constexpr uint32_t kSingleShotClocks[2][7] = {
    {51213, 22805, 11557, 5941, 3141, 1749, 1061},
    {51217, 22809, 11561, 5945, 3145, 1753, 1065},
};
constexpr double kClockHz = 1.024e6;
constexpr double kInternalRefV = 2.048;
constexpr double kIdacComplianceV = 0.4;  // below AVDD
constexpr double kIdacA[8] = {0, 10e-6, 50e-6, 100e-6, 250e-6, 500e-6, 1000e-6, 1500e-6};

}  // namespace

double geomagnetic_latitude_deg(double lat_deg, double lon_deg) {
  const double la = rad(lat_deg), lo = rad(lon_deg);
  const double pla = rad(kDipolePoleLatDeg), plo = rad(kDipolePoleLonDeg);
  const double s = std::sin(la) * std::sin(pla) + std::cos(la) * std::cos(pla) * std::cos(lo - plo);
  return deg(std::asin(std::clamp(s, -1.0, 1.0)));
}

DoseRateTerms dose_rate_terms(double lat_deg, double lon_deg, double alt_km) {
  DoseRateTerms t;
  const double m = geomagnetic_latitude_deg(lat_deg, lon_deg);
  const double sm = std::sin(rad(m));
  t.background = kBackgroundGyPerS * (1.0 + 3.0 * sm * sm);
  const double alt = std::clamp(alt_km, 200.0, 2000.0);
  const double scale = std::exp((alt - kRefAltKm) / kScaleHeightKm);
  double dlon = std::fmod(lon_deg - kSaaLonDeg + 540.0, 360.0);
  if (dlon < 0) dlon += 360.0;
  dlon -= 180.0;
  const double dlat = lat_deg - kSaaLatDeg;
  t.saa = kSaaPeakGyPerS * scale *
          std::exp(-(dlat * dlat / (2 * kSaaSigmaLatDeg * kSaaSigmaLatDeg) +
                     dlon * dlon / (2 * kSaaSigmaLonDeg * kSaaSigmaLonDeg)));
  const double dh = std::fabs(m) - kHornLatDeg;
  t.horns = kHornPeakGyPerS * scale * std::exp(-dh * dh / (2 * kHornSigmaDeg * kHornSigmaDeg));
  return t;
}

double dose_rate_gy_per_s(double lat_deg, double lon_deg, double alt_km) {
  return dose_rate_terms(lat_deg, lon_deg, alt_km).total();
}

DosimeterModel::DosimeterModel(uint64_t seed, const DosimeterModelParams& p)
    : p_(p), rng_(seed), dose_(p.initial_dose_gy) {
  const double step = p_.integration_step_s > 0 ? p_.integration_step_s : 10.0;
  step_us_ = static_cast<uint64_t>(step * 1e6 + 0.5);
  if (step_us_ == 0) step_us_ = 1;
  power_on_reset();
}

void DosimeterModel::set_environment(std::function<double(uint64_t)> dose_rate,
                                     std::function<double(uint64_t)> temperature) {
  rate_ = std::move(dose_rate);
  temp_ = std::move(temperature);
}

void DosimeterModel::power_on_reset() {
  for (uint8_t& r : reg_) r = 0;
  drdy_ = false;
  converting_ = false;
  powered_down_ = false;
  data_ = 0;
}

double DosimeterModel::temperature_c(uint64_t t_us) const {
  return temp_ ? temp_(t_us) : kDefaultTemperatureC;
}

double DosimeterModel::dose_gy(uint64_t t_us) {
  auto rate = [this](uint64_t t) {
    const double r = rate_ ? rate_(t) : kDefaultDoseRateGyPerS;
    return r > 0 ? r : 0.0;
  };
  const double step_s = static_cast<double>(step_us_) * 1e-6;
  while ((grid_k_ + 1) * step_us_ <= t_us) {
    dose_ += rate(grid_k_ * step_us_ + step_us_ / 2) * step_s;
    ++grid_k_;
  }
  const uint64_t base = grid_k_ * step_us_;
  if (t_us <= base) return dose_;  // before the grid point (a time already passed)
  const uint64_t part = t_us - base;
  return dose_ + rate(base + part / 2) * static_cast<double>(part) * 1e-6;
}

double DosimeterModel::radfet_volts(int sensor, uint64_t t_us) {
  const RadfetModelParams& r = p_.radfet[sensor & 1];
  const double d = dose_gy(t_us);
  const double shift = d > 0 ? r.a_v * std::pow(d, r.b) : 0.0;
  return r.v0_v + shift + r.tc_v_per_c * (temperature_c(t_us) - r.t_ref_c);
}

double DosimeterModel::pin_current_a(int pin) const {
  const double i = kIdacA[reg_[2] & 7];
  double sum = 0;
  if (((reg_[3] >> 5) & 7) == pin + 1) sum += i;  // I1MUX: 1..4 = AIN0..AIN3
  if (((reg_[3] >> 2) & 7) == pin + 1) sum += i;  // I2MUX
  return sum;
}

double DosimeterModel::pin_volts(int pin, uint64_t at_us) {
  if (pin > 1) return 0.0;  // AIN2, AIN3: not connected (tied to AVSS)
  const double i = pin_current_a(pin);
  if (i <= 0) return 0.0;  // an unbiased sensor
  const RadfetModelParams& r = p_.radfet[pin];
  const double vth = radfet_volts(pin, at_us) - r.overdrive_v;
  const double v = vth + r.overdrive_v * std::sqrt(i / r.read_current_a);
  return std::min(v, p_.avdd_v - kIdacComplianceV);
}

double DosimeterModel::conversion_time_us() const {
  const uint32_t dr = (reg_[1] >> 5) & 7u;
  const uint32_t turbo = (reg_[1] & kTurbo) ? 1 : 0;
  return kSingleShotClocks[turbo][dr < 7 ? dr : 6] * 1e6 / kClockHz;
}

int32_t DosimeterModel::convert(uint64_t at_us) {
  ++conversions_;
  if (reg_[1] & kTs) {
    double t = temperature_c(at_us);
    if (p_.temperature_noise_c > 0) t += p_.temperature_noise_c * gauss_(rng_);
    const long q = std::lround(t / 0.03125);
    const long c14 = std::clamp<long>(q, -8192, 8191);
    return static_cast<int32_t>(c14 * 1024);  // the 14 bits at the top of 24
  }
  const uint8_t mux = (reg_[0] >> 4) & 0x0F;
  static constexpr int8_t kP[8] = {0, 0, 0, 1, 1, 1, 2, 3};
  static constexpr int8_t kN[8] = {1, 2, 3, 0, 2, 3, 3, 2};
  double v = 0;
  bool monitor = false;
  if (mux < 8) {
    v = pin_volts(kP[mux], at_us) - pin_volts(kN[mux], at_us);
  } else if (mux < 12) {
    v = pin_volts(mux - 8, at_us);  // against AVSS
  } else if (mux == 12) {
    v = p_.reference_v / 4;
    monitor = true;
  } else if (mux == 13) {
    v = p_.avdd_v / 4;
    monitor = true;
  }
  const uint32_t gain = monitor ? 1u : 1u << ((reg_[0] >> 1) & 7u);
  const uint8_t vref_sel = (reg_[1] >> 1) & 3u;
  const double vref = vref_sel == 0 ? kInternalRefV : vref_sel == 1 ? p_.reference_v : p_.avdd_v;
  if (p_.noise_v_rms > 0) v += p_.noise_v_rms * gauss_(rng_);
  const double x = std::round(v * gain / vref * 8388608.0);
  return static_cast<int32_t>(std::clamp(x, -8388608.0, 8388607.0));
}

void DosimeterModel::start_conversion(uint64_t now_us) {
  powered_down_ = false;
  converting_ = true;
  drdy_ = false;
  conv_start_us_ = now_us;
}

void DosimeterModel::update(uint64_t now_us) {
  if (!converting_ || stuck_) return;
  const double t = conversion_time_us();
  const uint64_t len = static_cast<uint64_t>(std::ceil(t));
  if (now_us < conv_start_us_ + len) return;
  if (reg_[1] & kCm) {
    // Continuous: the latest conversion that has ended; the next one runs.
    const uint64_t n = (now_us - conv_start_us_) / len;
    const uint64_t end = conv_start_us_ + n * len;
    data_ = convert(end);
    conv_start_us_ = end;
  } else {
    data_ = convert(conv_start_us_ + len);
    converting_ = false;
  }
  drdy_ = true;
}

hal::Status DosimeterModel::transfer(uint64_t now_us, const uint8_t* w, size_t wlen, uint8_t* r,
                                     size_t rlen) {
  ++transactions_;
  if (absent_) return hal::Status::nack;
  update(now_us);
  enum class Read : uint8_t { none, data, reg } what = Read::none;
  uint8_t read_reg = 0;
  for (size_t i = 0; i < wlen; ++i) {
    const uint8_t c = w[i];
    if ((c & 0xFE) == 0x06) {  // RESET
      power_on_reset();
    } else if ((c & 0xFE) == 0x08) {  // START/SYNC
      start_conversion(now_us);
    } else if ((c & 0xFE) == 0x02) {  // POWERDOWN
      converting_ = false;
      powered_down_ = true;
    } else if ((c & 0xF0) == 0x10) {  // RDATA
      what = Read::data;
    } else if ((c & 0xF0) == 0x20) {  // RREG 0010 rrxx
      what = Read::reg;
      read_reg = (c >> 2) & 3u;
    } else if ((c & 0xF0) == 0x40) {  // WREG 0100 rrxx dddd dddd
      if (i + 1 >= wlen) {
        ++protocol_errors_;
        break;
      }
      const uint8_t rr = (c >> 2) & 3u;
      uint8_t v = w[++i];
      if (rr == 2) v = static_cast<uint8_t>(v & ~kDrdy);  // DRDY is read only
      if (rr == 3) v = static_cast<uint8_t>(v & 0xFC);
      reg_[rr] = v;
      if (converting_) conv_start_us_ = now_us;  // the filter resets, the conversion restarts
    } else {
      ++protocol_errors_;  // 0x00, 0x04, 0x0A.., 0x30.., 0x50..: not commands
    }
  }
  for (size_t i = 0; i < rlen; ++i) {
    switch (what) {
      case Read::data: {
        const uint32_t u = static_cast<uint32_t>(data_) & 0xFFFFFFu;
        r[i] = i < 3 ? static_cast<uint8_t>(u >> (16 - 8 * i)) : 0;
        break;
      }
      case Read::reg:
        r[i] = read_reg == 2 ? static_cast<uint8_t>(reg_[2] | (drdy_ ? kDrdy : 0)) : reg_[read_reg];
        break;
      case Read::none:
        r[i] = 0;
        break;
    }
  }
  if (rlen && what == Read::none) ++protocol_errors_;  // a read with no command before it
  if (what == Read::data && rlen) drdy_ = false;          // reading the result clears DRDY
  return hal::Status::ok;
}

}  // namespace swarmsat::sim
