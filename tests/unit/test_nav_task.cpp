// The nav task (firmware/tasks/nav_task): the receiver asked for binary
// output, 0xA8 fixes from a UART into the orbit EKF, NAV lines and
// nav_state records with the estimate in ECEF at its GPS time. The fixes
// come from the simulator's S1216 model (port_host/sim/devices) on a
// circular orbit; the task is run by hand, once a second, as the scheduler
// would.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "firmware/app/console.hpp"
#include "firmware/app/mode_control.hpp"
#include "firmware/log/log_record.hpp"
#include "firmware/nav/constants.hpp"
#include "firmware/nav/force_model.hpp"
#include "firmware/nav/solar_system.hpp"
#include "firmware/nav/time_frames.hpp"
#include "firmware/tasks/nav_task.hpp"
#include "port_host/sim/devices/gps_receiver_model.hpp"
#include "support/fake_hal.hpp"
#include "support/same_model_truth.hpp"

namespace {

using swarmsat::Status;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
namespace sim = swarmsat::sim;
namespace orbit = swarmsat::sim::orbit;

class Modes final : public swarmsat::app::ModeControl {
 public:
  Mode mode() const override { return m; }
  ModeReason mode_reason() const override { return ModeReason::boot; }
  uint64_t mode_entered_us() const override { return entered; }
  Status request_mode(Mode to, ModeReason) override {
    m = to;
    return Status::ok;
  }
  Mode m = Mode::nominal;
  uint64_t entered = 0;
};

struct Sink final : swarmsat::tasks::NavSink {
  void on_nav_state(const swarmsat::flight_log::NavStateRecord& r, uint64_t) override { records.push_back(r); }
  std::vector<swarmsat::flight_log::NavStateRecord> records;
};

constexpr double kJd0 = 2461406.5;
constexpr double kA = 6378137.0 + 525e3;

// The filter's own force model (RK4 at 1 s, double) from a 525 km,
// 97.5 deg orbit, in ECEF by the firmware's frames, at whole seconds.
struct Truth {
  std::vector<swarmsat::nav::Vec3> r, v;  // inertial, at t = 0, 1, 2, ... s
  explicit Truth(int seconds = 700) {
    using namespace swarmsat::nav;
    const double vc = std::sqrt(kMuEarth / kA), inc = 97.5 * kPi / 180;
    Vec3 rr{kA, 0, 0}, vv{0, vc * std::cos(inc), vc * std::sin(inc)};
    const ForceEnv env{sun_position(kJd0), moon_position(kJd0)};
    const ForceParams p{0.015, 6.5e-8};
    for (int s = 0; s <= seconds; ++s) {
      r.push_back(rr);
      v.push_back(vv);
      swarmsat::test::same_model_rk4_step(rr, vv, p, env);
    }
  }
  sim::GpsTruth at(uint64_t t_us) const {
    const size_t i = static_cast<size_t>(t_us / 1000000);
    const double jd = kJd0 + static_cast<double>(i) / 86400.0;
    swarmsat::nav::Vec3 re, ve;
    swarmsat::nav::eci_to_ecef(swarmsat::nav::gmst_rad(jd), r[i], v[i], re, ve);
    return {{re.x, re.y, re.z}, {ve.x, ve.y, ve.z}, jd};
  }
};

// EN_GPS as the nav task sees it (the bench mirrors it into the receiver).
class Pin final : public hal::GpioPin {
 public:
  hal::Status configure(hal::PinMode, hal::Edge) override { return hal::Status::ok; }
  void write(bool l) override {
    level = l;
    ++writes;
  }
  bool read() override { return level; }
  hal::Status wait_level(bool, uint32_t) override { return hal::Status::not_supported; }
  hal::EventMask edge_event() const override { return 0; }
  bool level = true;
  int writes = 0;
};

// The receiver and the task on one clock, run once a second as the scheduler would.
struct Bench {
  explicit Bench(sim::GpsReceiverConfig cfg, int seconds)
      : truth(seconds),
        console(console_uart),
        nav(gps_uart, modes, console, "sat", 60),
        rx(
            cfg, [this](uint64_t t) { return truth.at(t); },
            [this](uint64_t, const std::vector<uint8_t>& b) {
              gps_uart.rx.append(reinterpret_cast<const char*>(b.data()), b.size());
            }) {
    rx.set_power(0, true);
  }
  void run_to(uint64_t s_end) {
    for (; s <= s_end; ++s) {
      const uint64_t t = s * 1000000;
      rx.advance_to(t);
      nav.run({t, swarmsat::core::Wake::periodic, 0});
      if (mirror_en_gps && rx.powered() != en_gps.level) rx.set_power(t, en_gps.level);
      if (gps_uart.text.size() > written) {
        rx.receive(t, reinterpret_cast<const uint8_t*>(gps_uart.text.data()) + written, gps_uart.text.size() - written);
        written = gps_uart.text.size();
      }
    }
  }
  // The estimate against the truth at the filter's own time.
  double error_m() const {
    const auto& f = nav.filter();
    const double t_s = (sim::jd_of_gps_seconds(f.time_s()) - kJd0) * 86400.0;
    const auto i = static_cast<size_t>(std::lround(t_s));
    return swarmsat::nav::norm(f.position() - truth.r[i]);
  }
  Truth truth;
  swarmsat::test::FakeUart gps_uart, console_uart;
  swarmsat::app::Console console;
  Modes modes;
  Pin en_gps;
  bool mirror_en_gps = true;
  swarmsat::tasks::NavTask nav;
  sim::GpsReceiverModel rx;
  uint64_t s = 1;
  size_t written = 0;
};

// A 20-minute outage: the filter coasts (its time keeps up with the
// receiver's, 2 s behind; its covariance grows), nothing is reset, and the
// first fixes after it are used and pull the estimate back.
TEST(NavTask, CoastsThroughAnOutageAndTakesTheFixesAfterIt) {
  sim::GpsReceiverConfig cfg;
  cfg.ttff_s = 5;
  cfg.outages = {{600, 1800}};
  Bench b(cfg, 2400);
  b.run_to(601);  // the fix of second 599 is read at 600
  const double sigma_before = b.nav.filter().covariance(0, 0);
  const uint32_t used = b.nav.stats().fixes_used;
  const double t_before = b.nav.filter().time_s();  // second 599's
  b.run_to(1790);
  const double gps_now = t_before + (1790 - 599);
  EXPECT_NEAR(b.nav.filter().time_s(), gps_now - 2.0, 1.01);  // current, 2 s behind
  EXPECT_EQ(b.nav.stats().fixes_used, used);
  EXPECT_GT(b.nav.stats().coast_runs, 1100u);
  EXPECT_GT(b.nav.filter().covariance(0, 0), 10 * sigma_before);
  EXPECT_LT(b.error_m(), 100.0);  // the same force model: the coast drifts little
  b.run_to(2400);
  EXPECT_EQ(b.nav.stats().filter_resets, 0u);
  EXPECT_EQ(b.nav.stats().fixes_stale, 0u);
  EXPECT_GT(b.nav.stats().fixes_used, used + 590);
  EXPECT_LT(b.error_m(), 8.0);
}

// Fixes far ahead of the filter (the task did not run for five minutes):
// it catches up 30 s per run instead of propagating 300 s in one.
TEST(NavTask, CatchesUpAfterAGapInBoundedStretches) {
  sim::GpsReceiverConfig cfg;
  cfg.ttff_s = 5;
  Bench b(cfg, 1200);
  b.run_to(300);
  const double t0 = b.nav.filter().time_s();
  // Five minutes in which the task did not run (the receiver talked on).
  b.rx.advance_to(600 * 1000000);
  b.gps_uart.rx.clear();
  b.s = 601;
  b.run_to(601);
  EXPECT_LE(b.nav.filter().time_s() - t0, 31.0);
  EXPECT_GE(b.nav.stats().fixes_deferred, 1u);
  b.run_to(640);
  EXPECT_EQ(b.nav.stats().filter_resets, 0u);
  EXPECT_NEAR(b.nav.filter().time_s(), t0 + 339, 2.0);  // caught up and tracking
  b.run_to(900);
  EXPECT_LT(b.error_m(), 8.0);
}

// Chaser mode (issue 7): 300 s after its first fix the task switches
// EN_GPS off, takes no more fixes and asks nothing of the receiver, keeps its
// GPS time from the spacecraft clock, keeps the filter current (2 s behind,
// forward only: a range update ahead of it is not undone), hands it out as
// the relative filter and marks its NAV lines src=range.
TEST(NavTask, ChaserSwitchesTheGpsOffAndKeepsTheFilterByTheClock) {
  sim::GpsReceiverConfig cfg;
  cfg.ttff_s = 5;
  Bench b(cfg, 1300);
  b.nav.set_chaser(300, &b.en_gps);
  // The receiver here stays powered whatever EN_GPS says, so that fixes
  // keep coming: the task must not take them.
  b.mirror_en_gps = false;
  b.run_to(200);
  EXPECT_FALSE(b.nav.chasing());
  EXPECT_EQ(b.nav.chaser_filter(), nullptr);  // a GPS filter is never given out for ranges
  EXPECT_TRUE(b.en_gps.level);
  b.run_to(400);
  ASSERT_TRUE(b.nav.chasing());
  EXPECT_FALSE(b.en_gps.level);
  EXPECT_EQ(b.en_gps.writes, 1);
  EXPECT_EQ(b.nav.chaser_filter(), &b.nav.filter());
  // The chaser's process noise: far below the GPS filter's (the S-band task
  // takes the missed field's common mode out; docs/navigation.md).
  EXPECT_LT(b.nav.filter().config().q_vel, 0.01 * swarmsat::nav::EkfConfig{}.q_vel);
  EXPECT_LT(b.nav.filter().config().q_pos, 0.01 * swarmsat::nav::EkfConfig{}.q_pos);
  // First fix read at about 6-7 s: the phase begins 300 s after it.
  EXPECT_NEAR(b.nav.stats().chaser_start_us / 1e6, 307, 2);
  const uint32_t used = b.nav.stats().fixes_used, skipped = b.nav.stats().fixes_skipped;
  const uint32_t attempts = b.nav.stats().config_attempts;
  EXPECT_GT(used, 290u);
  double gps_at_400 = 0;
  ASSERT_TRUE(b.nav.gps_time_s(400000000, gps_at_400));
  b.run_to(1000);
  EXPECT_EQ(b.nav.stats().fixes_used, used);
  EXPECT_EQ(b.nav.stats().fixes_skipped, skipped);
  EXPECT_EQ(b.nav.stats().config_attempts, attempts);
  double gps_at_1000 = 0;
  ASSERT_TRUE(b.nav.gps_time_s(1000000000, gps_at_1000));
  EXPECT_NEAR(gps_at_1000 - gps_at_400, 600.0, 1e-6);  // the spacecraft clock keeps GPS time
  EXPECT_NEAR(b.nav.filter().time_s(), gps_at_1000 - 2.0, 1.01);  // coasting, current
  EXPECT_LT(b.error_m(), 50.0);  // the same force model: ten minutes of coasting drift little
  // A range update moved the filter ahead of the clock's target: the next
  // runs leave it there (never back) and go on from it.
  swarmsat::nav::OrbitEkf<float>* f = b.nav.chaser_filter();
  const double ahead = gps_at_1000 + 0.5;
  f->predict_to(ahead, {});
  b.run_to(1001);
  EXPECT_DOUBLE_EQ(b.nav.filter().time_s(), ahead);
  b.run_to(1300);
  EXPECT_NEAR(b.nav.filter().time_s(), gps_at_1000 + 300 - 2.0, 1.01);
  EXPECT_EQ(b.nav.stats().filter_resets, 0u);
  // A mode change does not bring the receiver back.
  b.modes.entered = 1301000000;
  b.nav.run({1301000000, swarmsat::core::Wake::periodic, 0});
  EXPECT_EQ(b.nav.stats().config_attempts, attempts);
  bool marked = false;
  for (const std::string& l : b.console_uart.lines()) {
    marked |= l.rfind("NAV node=sat gps_ms=", 0) == 0 && l.find(" src=range") != std::string::npos;
  }
  EXPECT_TRUE(marked);
  bool line = false;
  for (const std::string& l : b.console_uart.lines()) line |= l.rfind("CHASER node=sat event=start gps=off", 0) == 0;
  EXPECT_TRUE(line);
}

// Without set_chaser nothing changes: the receiver stays on.
TEST(NavTask, NoChaserKeepsTheGps) {
  sim::GpsReceiverConfig cfg;
  cfg.ttff_s = 5;
  Bench b(cfg, 700);
  b.run_to(650);
  EXPECT_FALSE(b.nav.chasing());
  EXPECT_EQ(b.nav.chaser_filter(), nullptr);
  EXPECT_EQ(b.en_gps.writes, 0);
  EXPECT_GT(b.nav.stats().fixes_used, 620u);
}

TEST(NavTask, ConfiguresBinaryFeedsTheFilterAndLogsItsEstimate) {
  sim::GpsReceiverConfig cfg;
  cfg.ttff_s = 5;
  Bench b(cfg, 700);
  Sink sink;
  b.nav.set_sink(&sink);
  b.run_to(600);  // what the task writes to the receiver reaches it
  auto& nav = b.nav;
  auto& rx = b.rx;
  auto& modes = b.modes;
  const Truth& truth = b.truth;
  auto& console_uart = b.console_uart;
  EXPECT_TRUE(rx.binary_output());  // the 0x09 command was sent and taken
  EXPECT_GE(nav.stats().config_attempts, 1u);
  EXPECT_GT(nav.stats().fixes_used, 580u);
  ASSERT_GE(sink.records.size(), 9u);
  // The last record against the truth at its GPS time.
  const auto& last = sink.records.back();
  const double gps_s = last.gps_ms / 1000.0;
  const double t_s = (sim::jd_of_gps_seconds(gps_s) - kJd0) * 86400.0;
  const sim::GpsTruth tr = truth.at(static_cast<uint64_t>(t_s * 1e6 + 0.5));
  const double dx = last.pos_cm[0] / 100.0 - tr.r_ecef.x, dy = last.pos_cm[1] / 100.0 - tr.r_ecef.y,
               dz = last.pos_cm[2] / 100.0 - tr.r_ecef.z;
  EXPECT_LT(std::sqrt(dx * dx + dy * dy + dz * dz), 8.0);  // 10 m fixes, filtered
  EXPECT_GT(last.variance[0], 0.0f);
  EXPECT_NEAR(last.fixes, 60, 1);
  // The 'N' beacon summary: tracking, every fix counted, a few metres of sigma.
  swarmsat::comms::NavSummary ns;
  ASSERT_TRUE(nav.nav_summary(600000000, ns));
  EXPECT_EQ(ns.status, 2u);
  EXPECT_EQ(ns.fixes, nav.stats().fixes_used);
  EXPECT_GT(ns.pos_sigma_dm, 0u);
  EXPECT_LT(ns.pos_sigma_dm, 100u);
  EXPECT_LE(ns.age_s, 1u);
  EXPECT_TRUE(nav.nav_summary(700000000, ns));
  EXPECT_EQ(ns.status, 3u);  // no fix for 100 s: coasting
  bool nav_line = false;
  for (const std::string& l : console_uart.lines()) nav_line |= l.rfind("NAV node=sat gps_ms=", 0) == 0;
  EXPECT_TRUE(nav_line);
  // Out of a GPS mode the task does nothing; back in it asks for binary again.
  modes.m = Mode::low_power;
  modes.entered = 601000000;
  nav.run({601000000, swarmsat::core::Wake::periodic, 0});
  modes.m = Mode::nominal;
  modes.entered = 700000000;
  const uint32_t attempts = nav.stats().config_attempts;
  nav.run({700000000, swarmsat::core::Wake::periodic, 0});
  EXPECT_EQ(nav.stats().config_attempts, attempts + 1);
}

}  // namespace
