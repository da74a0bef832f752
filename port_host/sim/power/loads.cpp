#include "port_host/sim/power/loads.hpp"

#include <cmath>

namespace swarmsat::sim::power {

double tx_current_ma(const std::vector<TxPoint>& t, double dbm) {
  if (t.empty()) return 0.0;
  if (dbm <= t.front().dbm) return t.front().ma;
  for (size_t i = 1; i < t.size(); ++i) {
    if (dbm <= t[i].dbm) {
      const TxPoint& a = t[i - 1];
      const TxPoint& b = t[i];
      return a.ma + (b.ma - a.ma) * (dbm - a.dbm) / (b.dbm - a.dbm);
    }
  }
  return t.back().ma;
}

namespace {

// An external PA's supply current: P_out / (η · V_rail), mW / V = mA.
double pa_ma(double p_out_dbm, double efficiency, double rail_v) {
  return std::pow(10.0, p_out_dbm / 10.0) / (efficiency * rail_v);
}

}  // namespace

const char* LoadSet::device_name(Device d) {
  switch (d) {
    case kMcu: return "mcu";
    case kSx1276: return "sx1276";
    case kUhfPa: return "uhf_pa";
    case kSx1280: return "sx1280";
    case kGps: return "gps";
    case kImu: return "imu";
    case kBaseline: return "baseline";
    case kExtra: return "extra";
    default: return "?";
  }
}

LoadSet::LoadSet(const LoadSpec& spec) : spec_(spec) { power_on_defaults(); }

void LoadSet::power_on_defaults() {
  powered_ = true;
  mcu_ = McuState::active;
  sx1276_ = RadioState::standby;
  sx1276_dbm_ = 20.0;
  sx1280_ = RadioState::off;
  sx1280_dbm_ = 12.5;
  gps_ = GpsState::off;
  imu_ = ImuState::power_down;
  extra_ma_ = 0.0;
}

void LoadSet::power_off() {
  powered_ = false;
  mcu_ = McuState::off;
  sx1276_ = RadioState::off;
  sx1280_ = RadioState::off;
  gps_ = GpsState::off;
  imu_ = ImuState::off;
  extra_ma_ = 0.0;
}

namespace {

double radio_ma(RadioState s, double sleep, double standby, double rx, double tx) {
  switch (s) {
    case RadioState::off: return 0.0;
    case RadioState::sleep: return sleep;
    case RadioState::standby: return standby;
    case RadioState::rx: return rx;
    case RadioState::tx: return tx;
  }
  return 0.0;
}

}  // namespace

double LoadSet::device_ma(Device d) const {
  const LoadSpec& s = spec_;
  switch (d) {
    case kMcu:
      switch (mcu_) {
        case McuState::off: return 0.0;
        case McuState::active: return s.mcu_active_ma;
        case McuState::idle: return s.mcu_idle_ma;
        case McuState::standby: return s.mcu_standby_ma;
        case McuState::backup: return s.mcu_backup_ma;
      }
      return 0.0;
    case kSx1276:
      return radio_ma(sx1276_, s.sx1276_sleep_ma, s.sx1276_standby_ma, s.sx1276_rx_ma,
                      sx1276_ == RadioState::tx ? tx_current_ma(s.sx1276_tx, sx1276_dbm_) : 0.0);
    case kUhfPa: {
      if (sx1276_ != RadioState::tx || s.uhf_external_pa_db <= 0 || s.uhf_pa_efficiency <= 0) return 0.0;
      return pa_ma(sx1276_dbm_ + s.uhf_external_pa_db, s.uhf_pa_efficiency, s.rail_v);
    }
    case kSx1280: {
      const double chip = radio_ma(sx1280_, s.sx1280_sleep_ma, s.sx1280_standby_ma, s.sx1280_rx_ma,
                                   sx1280_ == RadioState::tx ? tx_current_ma(s.sx1280_tx, sx1280_dbm_) : 0.0);
      if (sx1280_ != RadioState::tx || s.sband_external_pa_db <= 0 || s.sband_pa_efficiency <= 0) return chip;
      return chip + pa_ma(sx1280_dbm_ + s.sband_external_pa_db, s.sband_pa_efficiency, s.rail_v);
    }
    case kGps:
      switch (gps_) {
        case GpsState::off: return 0.0;
        case GpsState::acquisition: return s.gps_acquisition_ma;
        case GpsState::tracking: return s.gps_tracking_ma;
      }
      return 0.0;
    case kImu:
      switch (imu_) {
        case ImuState::off: return 0.0;
        case ImuState::power_down: return s.imu_power_down_ma;
        case ImuState::normal: return s.imu_normal_ma;
      }
      return 0.0;
    case kBaseline: return powered_ ? s.baseline_ma : 0.0;
    case kExtra: return extra_ma_;
    default: return 0.0;
  }
}

double LoadSet::rail_current_ma() const {
  double sum = 0;
  for (int d = 0; d < kDeviceCount; ++d) sum += device_ma(static_cast<Device>(d));
  return sum;
}

}  // namespace swarmsat::sim::power
