// Navigation (issue 6 item 5): GPS fixes into the orbit EKF at the GPS
// rate. Runs every second while the GPS is powered (nominal and downlink
// modes): asks the receiver once for binary output (0xA8 carries ECEF
// position and velocity; NMEA has no velocity), drains the receiver's bytes
// through the driver (bounded per run), and feeds every committed 3D fix
// with GPS time to the filter (firmware/nav/orbit_ekf.hpp): the first one
// initialises it, the next ones propagate it to the fix's time and update
// it. Without fixes (an outage) it coasts, 2 s behind the receiver's time by
// the spacecraft clock, at most 30 s of propagation per run. Every `report_period_s` it prints the estimate on the console
// ("NAV ..."), in ECEF at the estimate's GPS time, which the simulator
// compares with its truth, and hands it to its sink (the flight log's
// nav_state record, with the covariance diagonal). Never blocks: the configuration command's ACK is
// awaited across runs (the driver's bounded deadline).
//
// Chaser (issue 7, relative navigation; docs/navigation.md): with
// set_chaser(after_s, EN_GPS), once the filter has been initialised for
// after_s seconds the task switches the receiver off (EN_GPS low) and takes
// no more fixes; it keeps the GPS-time mapping of the last fix and the
// spacecraft clock, keeps coasting the filter (which the S-band task updates
// with ranges to teammates through chaser_filter()) and keeps reporting it,
// its NAV lines marked src=range. Its process noise drops then (the S-band
// task takes the common mode of the missed field out with its teammates'
// shared states; docs/navigation.md, "Chaser").
#pragma once
#include <cstdint>

#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/core/scheduler.hpp"
#include "firmware/drivers/gps/gps_driver.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/tasks/beacon_task.hpp"
#include "firmware/tasks/nav_sink.hpp"
#include "hal/gpio.hpp"
#include "hal/uart.hpp"

namespace swarmsat::tasks {

struct NavStats {
  uint32_t fixes_used = 0;       // 3D fixes with GPS time given to the filter
  uint32_t fixes_skipped = 0;    // committed records without a 3D fix, ECEF or GPS time
  uint32_t filter_resets = 0;    // re-initialised (time jumping back, or after a gap over 40 min)
  uint32_t fixes_stale = 0;      // not newer than the coasting filter
  uint32_t fixes_deferred = 0;   // too far ahead for one run: the filter caught up first
  uint32_t coast_runs = 0;       // runs that propagated without a fix
  uint32_t config_attempts = 0;  // binary output requested
  uint32_t config_failures = 0;  // NACK or no ACK
  uint32_t reports = 0;
  uint64_t chaser_start_us = 0;  // spacecraft time the chaser phase began (0: not yet)
};

class NavTask final : public core::Task, public NavStatusSource, private drivers::GpsListener {
 public:
  NavTask(hal::Uart& gps_uart, const app::ModeControl& modes, app::Console& console, const char* node,
          uint32_t report_period_s = 60)
      : modes_(modes), console_(console), node_(node), report_period_s_(report_period_s),
        gps_(gps_uart, nullptr, {}, this) {}
  const char* name() const override { return "nav"; }
  void run(const core::RunContext& ctx) override;

  const nav::OrbitEkf<float>& filter() const { return ekf_; }
  // Chaser mode: after_s seconds after the filter's first initialisation
  // (0: never) the receiver is switched off through gps_power (EN_GPS; may be
  // null where the App does not switch it) for the rest of this boot.
  void set_chaser(uint32_t after_s, hal::GpioPin* gps_power) {
    chaser_after_s_ = after_s;
    gps_power_ = gps_power;
  }
  bool chasing() const { return chasing_; }
  // The filter's configuration (the fixes' noise), before its first fix.
  void set_filter_config(const nav::EkfConfig& c) {
    if (!ekf_.initialised()) ekf_ = nav::OrbitEkf<float>(c);
  }
  // The filter to update with ranges while chasing; nullptr before (a GPS
  // filter is never coupled to ranges).
  nav::OrbitEkf<float>* chaser_filter() { return chasing_ ? &ekf_ : nullptr; }
  // GPS seconds of the latest valid fix (0 before the first).
  double last_fix_gps_s() const { return latest_fix_s_; }
  // The latest valid fix, inertial, at its GPS time (false before the first).
  bool latest_fix(double& t_s, nav::Vec3& r, nav::Vec3& v) const {
    if (latest_fix_us_ == 0) return false;
    t_s = latest_fix_s_;
    r = latest_fix_r_;
    v = latest_fix_v_;
    return true;
  }
  // GPS seconds at spacecraft time now_us, from the latest valid fix and the
  // spacecraft clock since; false before the first fix.
  bool gps_time_s(uint64_t now_us, double& t_s) const {
    if (latest_fix_us_ == 0 || now_us < latest_fix_us_) return false;
    t_s = latest_fix_s_ + static_cast<double>(now_us - latest_fix_us_) / 1e6;
    return true;
  }
  const drivers::GpsDriver& gps() const { return gps_; }
  const NavStats& stats() const { return stats_; }
  void set_sink(NavSink* sink) { sink_ = sink; }
  // The 'N' beacon summary (docs/formats/beacon.md).
  bool nav_summary(uint64_t now_us, comms::NavSummary& out) const override;

 private:
  void on_fix(const drivers::GpsFix& fix) override;
  void on_reply(uint8_t, bool) override {}
  void report(uint64_t now_us);
  void coast(uint64_t now_us);
  void start_chasing(uint64_t now_us);
  void configure_receiver(uint64_t now_us);

  const app::ModeControl& modes_;
  app::Console& console_;
  const char* node_;
  uint32_t report_period_s_;
  drivers::GpsDriver gps_;
  nav::OrbitEkf<float> ekf_;
  nav::ForceEnv env_{};
  double env_time_s_ = -1e9;  // GPS seconds of env_
  bool binary_requested_ = false;
  bool gps_was_on_ = false;
  uint64_t mode_seen_us_ = ~uint64_t{0};
  uint64_t next_report_us_ = 0;
  NavStats stats_;
  NavSink* sink_ = nullptr;
  uint32_t fixes_at_report_ = 0;
  uint64_t last_fix_us_ = 0;    // spacecraft time of the last fix used
  double latest_fix_s_ = 0;     // GPS seconds of the latest valid fix, used or not
  uint64_t latest_fix_us_ = 0;  // and the spacecraft time it arrived
  nav::Vec3 latest_fix_r_, latest_fix_v_;  // its inertial position and velocity
  uint64_t now_us_ = 0;       // of the current run (fixes arrive inside poll())
  uint32_t rejected_at_report_ = 0;
  uint32_t chaser_after_s_ = 0;
  hal::GpioPin* gps_power_ = nullptr;
  uint64_t first_init_us_ = 0;  // spacecraft time the filter was first initialised
  bool ever_initialised_ = false;
  bool chasing_ = false;
};

}  // namespace swarmsat::tasks
