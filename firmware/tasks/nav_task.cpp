#include "firmware/tasks/nav_task.hpp"

#include <cmath>

#include "firmware/core/line_writer.hpp"
#include "firmware/nav/solar_system.hpp"
#include "firmware/nav/time_frames.hpp"

namespace swarmsat::tasks {
namespace {

bool gps_powered_in(app::Mode m) { return m == app::Mode::nominal || m == app::Mode::downlink; }

// A gap after which the filter starts again from the next fix rather than
// coast: twice the longest outage the tests fly (20 min) is plenty.
constexpr double kMaxCoastS = 2400.0;
// Without fixes the filter coasts, this far behind the receiver's time so
// that a fix arriving late (latency, a slow UART) is still ahead of it.
constexpr double kCoastLagS = 2.0;
// At most this much propagation per run (one RK4 step a second of it):
// catching up after a gap is spread over runs instead of stalling one.
constexpr double kMaxPropagationPerRunS = 30.0;
// A fix this far behind the filter means the receiver's time jumped back.
constexpr double kMaxStaleS = 60.0;
// The chaser's process noise. The GPS filter's (EkfConfig q_pos 1e-4 m^2/s,
// q_vel 1e-6 (m/s)^2/s) stands for the field beyond J2 the on-board model
// misses (1.5e-4 m/s^2); while chasing, the S-band task moves the filter by
// what a teammate's shared states show that field did (its common mode), so
// what is left is the field's difference over a few km and the teammates'
// own filter noise: far smaller. With the GPS filter's noise the ranges
// (along track) would drag the radial and cross-track through the
// covariance's correlations (docs/navigation.md, "Chaser"): in
// vr3x_chaser_short the cross-track error was 24-46 m RMS with it, 14 m with
// 1e-6 / 1e-9 and 7.5 m with these.
constexpr double kChaserQPos = 1e-7;    // m^2/s
constexpr double kChaserQVel = 1e-10;  // (m/s)^2/s

}  // namespace

void NavTask::on_fix(const drivers::GpsFix& fix) {
  if (!fix.fix_valid || !fix.has_ecef || !fix.has_gps_time || fix.mode < drivers::GpsFixMode::fix_3d) {
    ++stats_.fixes_skipped;
    return;
  }
  const double tow_s = static_cast<double>(fix.tow_cs) / 100.0;
  const double t = static_cast<double>(fix.gps_week) * 604800.0 + tow_s;  // GPS seconds
  const double jd = nav::julian_date_of_gps(fix.gps_week, tow_s);
  const double theta = nav::gmst_rad(jd);
  const nav::Vec3 re{fix.ecef_cm[0] / 100.0, fix.ecef_cm[1] / 100.0, fix.ecef_cm[2] / 100.0};
  const nav::Vec3 ve{fix.ecef_vel_cm_s[0] / 100.0, fix.ecef_vel_cm_s[1] / 100.0, fix.ecef_vel_cm_s[2] / 100.0};
  nav::Vec3 ri, vi;
  nav::ecef_to_eci(theta, re, ve, ri, vi);
  if (t - env_time_s_ > 60.0 || t < env_time_s_) {  // the Sun and Moon, once a minute
    env_ = {nav::sun_position(jd), nav::moon_position(jd)};
    env_time_s_ = t;
  }
  latest_fix_s_ = t;
  latest_fix_us_ = now_us_;
  latest_fix_r_ = ri;
  latest_fix_v_ = vi;
  if (ekf_.initialised()) {
    const double ahead = t - ekf_.time_s();
    if (ahead > kMaxCoastS || ahead < -kMaxStaleS) {
      ++stats_.filter_resets;
      ekf_ = nav::OrbitEkf<float>(ekf_.config());
    } else if (ahead <= 0) {
      ++stats_.fixes_stale;  // older than where the filter has coasted to
      return;
    } else if (ahead > kMaxPropagationPerRunS) {
      ++stats_.fixes_deferred;  // run() catches up first
      return;
    }
  }
  ++stats_.fixes_used;
  last_fix_us_ = now_us_;
  if (!ekf_.initialised()) {
    ekf_.initialise(t, ri, vi, true);
    if (!ever_initialised_) first_init_us_ = now_us_;
    ever_initialised_ = true;
    return;
  }
  ekf_.predict_to(t, env_);
  (void)ekf_.update(ri, &vi);
}

// No fix this second (an outage, or catching up after a gap): propagate
// towards the receiver's time as the spacecraft clock tells it, a bounded
// stretch per run, so the estimate (and its growing covariance) is current.
//
// Forward only: predict_to never goes back, and the target trails the
// receiver's time by kCoastLagS, so the S-band task's range updates (at the
// exchange's GPS time, about now) are always ahead of where this leaves the
// filter. While chasing there is no next fix to start it again: it coasts
// whatever the gap (after a mode without this task, in bounded stretches).
void NavTask::coast(uint64_t now_us) {
  if (!ekf_.initialised() || latest_fix_us_ > now_us) return;
  const double target = latest_fix_s_ + static_cast<double>(now_us - latest_fix_us_) / 1e6 - kCoastLagS;
  if (target - ekf_.time_s() < 1.0) return;  // fixes (or ranges) are flowing: they move the filter
  if (!chasing_ && target - ekf_.time_s() > kMaxCoastS) return;  // the next fix starts it again
  const double limit = ekf_.time_s() + kMaxPropagationPerRunS;
  const double to = std::floor(target < limit ? target : limit);
  if (to - env_time_s_ > 60.0 || to < env_time_s_) {  // the Sun and Moon, once a minute, fixes or not
    const double week = std::floor(to / 604800.0);
    const double jd = nav::julian_date_of_gps(static_cast<uint32_t>(week), to - week * 604800.0);
    env_ = {nav::sun_position(jd), nav::moon_position(jd)};
    env_time_s_ = to;
  }
  ekf_.predict_to(to, env_);
  ++stats_.coast_runs;
}

void NavTask::report(uint64_t now_us) {
  if (!ekf_.initialised()) return;
  // ECEF at the estimate's own time (the last fix's GPS second).
  const double t = ekf_.time_s();
  const uint32_t week = static_cast<uint32_t>(t / 604800.0);
  const double jd = nav::julian_date_of_gps(week, t - week * 604800.0);
  nav::Vec3 re, ve;
  nav::eci_to_ecef(nav::gmst_rad(jd), ekf_.position(), ekf_.velocity(), re, ve);
  const double sp = static_cast<double>(ekf_.covariance(0, 0) + ekf_.covariance(1, 1) + ekf_.covariance(2, 2));
  const double sv = static_cast<double>(ekf_.covariance(3, 3) + ekf_.covariance(4, 4) + ekf_.covariance(5, 5));
  LineWriter<240> w;
  w.str("NAV").kv("node", node_).kv("gps_ms", static_cast<uint64_t>(t * 1000.0));
  w.str(" x_cm=").i64(static_cast<int64_t>(re.x * 100.0)).str(" y_cm=").i64(static_cast<int64_t>(re.y * 100.0));
  w.str(" z_cm=").i64(static_cast<int64_t>(re.z * 100.0));
  w.str(" vx_mm=").i64(static_cast<int64_t>(ve.x * 1000.0)).str(" vy_mm=").i64(static_cast<int64_t>(ve.y * 1000.0));
  w.str(" vz_mm=").i64(static_cast<int64_t>(ve.z * 1000.0));
  w.kv("sigma_cm", static_cast<uint64_t>(sp > 0 ? std::sqrt(sp) * 100.0 : 0.0));
  w.kv("vsigma_mm", static_cast<uint64_t>(sv > 0 ? std::sqrt(sv) * 1000.0 : 0.0));
  w.kv("fixes", stats_.fixes_used).kv("rejected", ekf_.stats().rejected).kv("t_ms", now_us / 1000);
  if (chasing_) w.kv("src", "range");  // no GPS since the chaser phase began: ranges keep it
  console_.line(w);
  ++stats_.reports;
  if (sink_ == nullptr) return;
  flight_log::NavStateRecord rec;
  rec.gps_ms = static_cast<uint64_t>(t * 1000.0);
  const nav::Vec3 rv[2] = {re * 100.0, ve * 1000.0};
  for (int i = 0; i < 3; ++i) {
    rec.pos_cm[i] = static_cast<int32_t>(rv[0][i]);
    rec.vel_mm_s[i] = static_cast<int32_t>(rv[1][i]);
  }
  rec.drag_b = static_cast<float>(ekf_.params().drag_b);
  rec.srp_c = static_cast<float>(ekf_.params().srp_c);
  for (int i = 0; i < 8; ++i) rec.variance[i] = ekf_.covariance(i, i);
  auto sat16 = [](uint32_t v) { return static_cast<uint16_t>(v > 0xFFFF ? 0xFFFF : v); };
  rec.fixes = sat16(stats_.fixes_used - fixes_at_report_);
  rec.rejected = sat16(ekf_.stats().rejected - rejected_at_report_);
  fixes_at_report_ = stats_.fixes_used;
  rejected_at_report_ = ekf_.stats().rejected;
  sink_->on_nav_state(rec, now_us);
}

bool NavTask::nav_summary(uint64_t now_us, comms::NavSummary& out) const {
  if (!ekf_.initialised()) return false;
  const double age_s = now_us > last_fix_us_ ? static_cast<double>(now_us - last_fix_us_) / 1e6 : 0.0;
  out.status = age_s > 10.0 ? 3 : stats_.fixes_used < 300 ? 1 : 2;
  out.fixes = stats_.fixes_used;
  const double vp = static_cast<double>(ekf_.covariance(0, 0) + ekf_.covariance(1, 1) + ekf_.covariance(2, 2));
  const double vv = static_cast<double>(ekf_.covariance(3, 3) + ekf_.covariance(4, 4) + ekf_.covariance(5, 5));
  out.pos_sigma_dm = static_cast<uint32_t>(std::sqrt(vp > 0 ? vp : 0) * 10.0 + 0.5);
  out.vel_sigma_mm_s = static_cast<uint32_t>(std::sqrt(vv > 0 ? vv : 0) * 1000.0 + 0.5);
  out.age_s = static_cast<uint32_t>(age_s);
  out.rejected = ekf_.stats().rejected;
  return true;
}

void NavTask::run(const core::RunContext& ctx) {
  // A mode change may have switched the receiver off and on (the task does
  // not run in the modes without GPS): it forgets its configuration then.
  if (modes_.mode_entered_us() != mode_seen_us_) {
    mode_seen_us_ = modes_.mode_entered_us();
    gps_was_on_ = false;
    binary_requested_ = false;
  }
  if (!gps_powered_in(modes_.mode())) return;
  if (!gps_was_on_) {
    gps_was_on_ = true;
    next_report_us_ = ctx.now_us + uint64_t{report_period_s_} * 1000000;
  }
  now_us_ = ctx.now_us;
  if (!chasing_) (void)gps_.poll(ctx.now_us);  // the chaser takes no fixes (its receiver is off)
  coast(ctx.now_us);
  if (!chasing_ && chaser_after_s_ > 0 && ever_initialised_ && ekf_.initialised() &&
      ctx.now_us - first_init_us_ >= uint64_t{chaser_after_s_} * 1000000)
    start_chasing(ctx.now_us);
  if (!chasing_) configure_receiver(ctx.now_us);
  if (ctx.now_us >= next_report_us_) {
    report(ctx.now_us);
    next_report_us_ += uint64_t{report_period_s_} * 1000000;
  }
}

// The chaser phase: the receiver off for the rest of this boot (a 1U cannot
// power it all the time), the filter kept by the clock and by ranges.
void NavTask::start_chasing(uint64_t now_us) {
  chasing_ = true;
  stats_.chaser_start_us = now_us;
  ekf_.set_process_noise(kChaserQPos, kChaserQVel);
  if (gps_power_ != nullptr) gps_power_->write(false);
  LineWriter<120> w;
  w.str("CHASER").kv("node", node_).kv("event", "start").kv("gps", "off");
  w.kv("fixes", stats_.fixes_used).kv("t_ms", now_us / 1000);
  console_.line(w);
}

void NavTask::configure_receiver(uint64_t now_us) {
  // Binary output once per power-on; again after a NACK or a lost ACK.
  const drivers::GpsCommandState cs = gps_.command_state();
  if (cs == drivers::GpsCommandState::nacked || cs == drivers::GpsCommandState::timed_out) {
    if (binary_requested_) ++stats_.config_failures;
    binary_requested_ = false;
  }
  if (!binary_requested_ && cs != drivers::GpsCommandState::pending) {
    if (gps_.set_message_type(drivers::skytraq::MessageType::binary, drivers::skytraq::Attribute::ram,
                              now_us) == Status::ok) {
      binary_requested_ = true;
      ++stats_.config_attempts;
    }
  }
}

}  // namespace swarmsat::tasks
