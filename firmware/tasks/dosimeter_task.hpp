// Dosimeter: every dosimeter_period_s (30 s, V-R3x's cadence), in every
// mode, one reading of the TID dosimeter through its ADS122C04
// (docs/dosimeter.md): RADFET 1 (AIN0), RADFET 2 (AIN1), both biased at
// 10 µA by the chip's IDACs during their conversions and unbiased between
// readings, then the chip's temperature sensor; 20 SPS single shots, about
// 150 ms per reading. The task never blocks: it starts a conversion,
// returns, and is woken by its timeout when the result is due
// (Ads122c04::collect() bounds the wait for DRDY). Codes become volts
// (external 2.5 V reference) and °C, volts and °C become doses
// (dosimetry.hpp). The latest reading feeds the beacon's 'R' summary; every
// reading goes to the DosimeterSink, if one is set (the flight log).
//
// Faults: a transfer that fails or a conversion that times out ends the
// reading (the channels read so far are kept; the others are marked
// invalid), counts a failed reading (the beacon's err_radiation nibble), and
// makes the next reading reset the chip first. A code at either end of the
// range (an open or shorted sensor) marks that channel invalid. The console
// hears of a failure once, and once of the recovery.
//
// Fault isolation (docs/i2c-fault-isolation.md): when the ADC is built on an
// I2cDeviceGuard and set_guard() names it, each reading is one opportunity
// of the guard. While the guard backs the device off or has isolated it, a
// reading fails at once, without bus traffic: it is published with no valid
// channel and counted in failed_readings and skipped_readings, on the same
// 30 s grid. The guard's counters are copied into stats().i2c after every
// run, and the console hears once when the device is isolated.
#pragma once
#include <cstdint>

#include "firmware/app/console.hpp"
#include "firmware/comms/beacon.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/ads122c04/ads122c04.hpp"
#include "firmware/drivers/i2c_guard/i2c_device_guard.hpp"
#include "firmware/tasks/dosimetry.hpp"

namespace swarmsat::tasks {

inline constexpr uint8_t kRadfetCount = 2;

struct DosimeterReading {
  uint64_t t_us = 0;      // when the reading started
  uint32_t sequence = 0;  // 1 for the first reading since boot
  bool radfet_valid[kRadfetCount] = {};
  int32_t radfet_code[kRadfetCount] = {};
  double radfet_v[kRadfetCount] = {};
  double dose_gy[kRadfetCount] = {};  // temperature-compensated when the temperature is valid
  bool temperature_valid = false;
  int32_t temperature_code = 0;
  double temperature_c = 0;
  bool any_valid() const { return radfet_valid[0] || radfet_valid[1] || temperature_valid; }
};

// Receives every reading (valid or not), in the dosimeter task's run.
class DosimeterSink {
 public:
  virtual void on_dosimeter_reading(const DosimeterReading& r) = 0;

 protected:
  ~DosimeterSink() = default;
};

struct DosimeterConfig {
  double reference_v = 2.5;  // the external reference on REFP/REFN
  RadfetResponse radfet[kRadfetCount] = {kDefaultRadfet[0], kDefaultRadfet[1]};
};

struct DosimeterStats {
  uint32_t readings = 0;          // readings completed (any channel valid or not)
  uint32_t failed_readings = 0;   // readings ended by a bus error or a timeout, or skipped
  uint32_t skipped_readings = 0;  // failed at once: the guard held the device back
  uint32_t out_of_range = 0;      // channel codes at an end of the range
  uint32_t last_status = 0;       // hal::Status of the latest failure on the bus
  drivers::I2cGuardStats i2c{};   // the ADC's I2C guard (zero without one)
};

// The 'R' summary for a reading: volts as read, °C; an invalid dosimeter is
// sent as 0 V (raw 0xFFFFD4, impossible for a biased sensor), an invalid
// temperature as raw 0 (-26.99 °C).
comms::RadiationSummary radiation_summary_of(const DosimeterReading& r);

class DosimeterTask final : public core::Task {
 public:
  static constexpr uint8_t kChannels = 3;  // RADFET 1, RADFET 2, temperature

  DosimeterTask(drivers::Ads122c04& adc, core::Scheduler& sched, app::Console& console,
                const char* node_name, const DosimeterConfig& cfg = {})
      : adc_(adc), sched_(sched), console_(console), node_(node_name), cfg_(cfg) {}
  const char* name() const override { return "dosimeter"; }
  void run(const core::RunContext& ctx) override;
  void bind(core::TaskId id) { id_ = id; }
  void set_sink(DosimeterSink* sink) { sink_ = sink; }
  // The guard the ADC was built on (it must be the bus the ADC talks to);
  // nullptr: no fault isolation, every reading goes to the bus.
  void set_guard(drivers::I2cDeviceGuard* guard) { guard_ = guard; }
  const drivers::I2cDeviceGuard* guard() const { return guard_; }

  // The latest reading, nullptr before the first.
  const DosimeterReading* latest() const { return latest_.sequence ? &latest_ : nullptr; }
  // Whether the beacon should carry the 'R' summary: a reading with a valid channel.
  bool has_valid_reading() const { return latest_.sequence && latest_.any_valid(); }
  const DosimeterStats& stats() const { return stats_; }
  const drivers::Ads122c04& adc() const { return adc_; }

  // The ADS122C04 setting of channel 0..2 (docs/dosimeter.md, wiring).
  static drivers::Ads122c04Setup setup_for(uint8_t channel);

 private:
  enum class State : uint8_t { idle, converting };
  void step(const core::RunContext& ctx);
  void skip(uint64_t now_us);
  void sync_guard(uint64_t now_us);
  void start_channels(uint64_t now_us);
  void store(int32_t code);
  void fail(Status s, uint64_t now_us);
  void finish(uint64_t now_us);
  void publish();

  drivers::Ads122c04& adc_;
  core::Scheduler& sched_;
  app::Console& console_;
  const char* node_;
  DosimeterConfig cfg_;
  DosimeterSink* sink_ = nullptr;
  drivers::I2cDeviceGuard* guard_ = nullptr;
  uint32_t isolations_heard_ = 0;  // the guard's isolations the console has been told of
  core::TaskId id_ = 0;
  State state_ = State::idle;
  uint8_t channel_ = 0;
  bool chip_ready_ = false;  // reset done since the last failure
  bool failing_ = false;     // the console has heard of a failure not yet recovered
  bool reading_failed_ = false;
  DosimeterReading pending_{};
  DosimeterReading latest_{};
  DosimeterStats stats_;
};

}  // namespace swarmsat::tasks
