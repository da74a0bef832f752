// What the satellite's devices draw (issue 5, item 1): per-device states to
// currents at the 3.3 V rail, summed by a LoadSet and converted to battery
// power through the DC-DC converter:
//   P_rail = V_rail · Σ I_device          (V_rail = 3.3 V)
//   P_bat  = P_rail / η_dcdc               (η_dcdc = 0.85 [assumption])
//   I_bat  = P_bat / V_bat
//
// Currents are hardware-facts.md §8 (confidence tags as there: [ds] = from a
// datasheet, [ds?] = quoted from memory or a secondary source, unverified;
// [module] = RF module tables; [assumption] = chosen here). Where §8 gives a
// range the middle is used.
#pragma once
#include <array>
#include <vector>

namespace swarmsat::sim::power {

enum class McuState { off, active, idle, standby, backup };
enum class RadioState { off, sleep, standby, rx, tx };  // off = unpowered (EN_RF low / not fitted)
enum class GpsState { off, acquisition, tracking };     // off = EN_GPS low
enum class ImuState { off, power_down, normal };

struct TxPoint {
  double dbm = 0;  // output power at the chip
  double ma = 0;   // supply current
};

struct LoadSpec {
  double rail_v = 3.3;
  double dcdc_efficiency = 0.85;  // [assumption]: a small buck from 2S to 3.3 V at tens of mA
  // Everything always on: regulator quiescent current, the ADM1176 power
  // monitor, dividers, pull-ups, the external watchdog [assumption].
  double baseline_ma = 2.0;

  // SAMD51 (hardware-facts §6.8 "not verified", §8), all [ds?]:
  double mcu_active_ma = 12.0;    // 120 MHz: ~8 (buck) .. ~15 (LDO) mA
  double mcu_idle_ma = 6.0;       // ~½ of active
  double mcu_standby_ma = 0.015;  // 5-25 µA
  double mcu_backup_ma = 0.001;   // ~1 µA

  // SX1276 (hardware-facts §3.5, §8):
  double sx1276_sleep_ma = 0.0002;  // 0.2 µA [ds]
  double sx1276_standby_ma = 1.6;   // [ds?]
  double sx1276_rx_ma = 11.5;       // LoRa 125 kHz: chip 9.9-10.8, modules 12.6-13.6 mA [ds]+[module]
  // TX supply current by output power, linear in dBm between the points,
  // clamped outside: +7 dBm RFO 20 mA [ds?]; +14 dBm RFO ~33, +17 / +20 dBm
  // PA_BOOST ~90 / ~120 mA [module].
  std::vector<TxPoint> sx1276_tx = {{7, 20}, {14, 33}, {17, 90}, {20, 120}};
  // An external PA after the SX1276 (V-R3x: ~1 W from +20 dBm, i.e. +10 dB;
  // the Simulator copies nodes[].uhf.external_pa_db here). While the radio
  // transmits, the PA draws P_out / (η_pa · V_rail), P_out = P_chip + gain;
  // at 30 dBm and η_pa 0.45 that is 0.67 A, within the RFM98PW's ~0.5-0.7 A
  // at 30 dBm (hardware-facts §3.5) [ds?]. 0 dB: no PA. The chip's own TX
  // current is counted as well (a slight overcount for a module whose PA
  // is driven from the low-power output).
  double uhf_external_pa_db = 0.0;
  double uhf_pa_efficiency = 0.45;  // [assumption]

  // SX1280 (hardware-facts §1.8, §8), DC-DC regulator, all [ds?]:
  double sx1280_sleep_ma = 0.001;   // with retention ~1 µA
  double sx1280_standby_ma = 0.7;   // STDBY_RC (STDBY_XOSC ~1 mA)
  double sx1280_rx_ma = 7.0;
  std::vector<TxPoint> sx1280_tx = {{0, 10}, {10, 18}, {12.5, 24}};
  // An external PA after the SX1280 (V-R3x: 0.5 W = +27 dBm from +13 dBm;
  // the Simulator copies nodes[].sband.external_pa_db here), drawn as the
  // UHF one's, within the SX1280's load, while it transmits [assumption].
  double sband_external_pa_db = 0.0;
  double sband_pa_efficiency = 0.45;  // [assumption]

  // SkyTraq S1216 GPS (hardware-facts §4.3, §8), [ds?]:
  double gps_acquisition_ma = 30.0;
  double gps_tracking_ma = 25.0;

  // IMU (LSM9DS1 XG+M, hardware-facts §5, §8), [ds?]:
  double imu_normal_ma = 5.0;  // gyro+accel ~4.6 mA + mag ~0.6 mA
  double imu_power_down_ma = 0.006;  // "a few µA"
};

// Current at `dbm` from a TX table (linear interpolation, clamped).
double tx_current_ma(const std::vector<TxPoint>& table, double dbm);

class LoadSet {
 public:
  enum Device { kMcu, kSx1276, kUhfPa, kSx1280, kGps, kImu, kBaseline, kExtra, kDeviceCount };
  static const char* device_name(Device d);

  explicit LoadSet(const LoadSpec& spec = {});

  // The state after power-on: MCU active, SX1276 in standby (its state
  // after power-on reset), SX1280 off (not fitted by default), GPS off
  // (EN_GPS low), IMU powered down until configured, baseline on.
  void power_on_defaults();
  // Everything off, baseline included (the satellite has no power).
  void power_off();
  bool powered() const { return powered_; }

  void set_mcu(McuState s) { mcu_ = s; }
  // tx_dbm is the chip's output power, used in RadioState::tx.
  void set_sx1276(RadioState s, double tx_dbm = 20.0) { sx1276_ = s; sx1276_dbm_ = tx_dbm; }
  void set_sx1280(RadioState s, double tx_dbm = 12.5) { sx1280_ = s; sx1280_dbm_ = tx_dbm; }
  void set_gps(GpsState s) { gps_ = s; }
  void set_imu(ImuState s) { imu_ = s; }
  // Any other load on the rail (a payload, a heater), mA.
  void set_extra_ma(double ma) { extra_ma_ = ma < 0 ? 0 : ma; }

  McuState mcu() const { return mcu_; }
  RadioState sx1276() const { return sx1276_; }
  RadioState sx1280() const { return sx1280_; }
  GpsState gps() const { return gps_; }
  ImuState imu() const { return imu_; }

  // One device's current at the rail, mA.
  double device_ma(Device d) const;
  // Σ of the above, mA at the rail.
  double rail_current_ma() const;
  double rail_power_w() const { return spec_.rail_v * rail_current_ma() * 1e-3; }
  // P_rail / η_dcdc: what the loads take from the battery node, W.
  double battery_power_w() const { return rail_power_w() / spec_.dcdc_efficiency; }
  // That power as a current at a battery voltage, A.
  double battery_current_a(double v_bat) const { return v_bat > 0 ? battery_power_w() / v_bat : 0.0; }

  const LoadSpec& spec() const { return spec_; }

 private:
  LoadSpec spec_;
  bool powered_ = true;
  McuState mcu_ = McuState::active;
  RadioState sx1276_ = RadioState::standby;
  double sx1276_dbm_ = 20.0;
  RadioState sx1280_ = RadioState::off;
  double sx1280_dbm_ = 12.5;
  GpsState gps_ = GpsState::off;
  ImuState imu_ = ImuState::power_down;
  double extra_ma_ = 0.0;
};

}  // namespace swarmsat::sim::power
