// Team knowledge (issue 7 item 6, firmware/nav/team_knowledge): the
// broadcast rule, acknowledgements, the one resend and its back-off,
// dropping a silent teammate; then the Browne thesis' comparison (§5.2,
// digest §6.2) against the simulator's high-fidelity truth: sharing the
// EKF's state lets a satellite broadcast several times less often than
// sharing raw GPS fixes at a 10 m tolerance, and its teammate's prediction
// of it stays within the tolerance most of the time (thesis Fig. 54).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "firmware/nav/constants.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"
#include "firmware/nav/team_knowledge.hpp"
#include "port_host/sim/orbit/truth_propagator.hpp"

namespace {

using namespace swarmsat::nav;
using Action = TeamKnowledge::Action;
namespace o = swarmsat::sim::orbit;

constexpr double kJd0 = 2461406.5;

SharedState state_at(uint8_t id, double t, double along_m = 0) {
  // A 525 km circular orbit in the equator plane, `along_m` ahead.
  const double a = kEarthRadius + 525e3, n = std::sqrt(kMuEarth / (a * a * a));
  const double u = n * t + along_m / a;
  SharedState s;
  s.id = id;
  s.t_s = t;
  s.r = {a * std::cos(u), a * std::sin(u), 0};
  s.v = {-a * n * std::sin(u), a * n * std::cos(u), 0};
  s.params = {0.01, 5e-8};
  return s;
}

const ForceEnv kEnv{sun_position(kJd0), moon_position(kJd0)};

// Our own estimate as the on-board model flies it from state_at(1, 0): what
// a teammate that holds that state predicts, to the millimetre.
struct Flight {
  StatePropagator p;
  Flight() { p.reset(state_at(1, 0)); }
  SharedState at(double t) {
    p.advance_to(t, kEnv, 100000);
    SharedState s = p.origin();
    s.t_s = t;
    s.r = p.position();
    s.v = p.velocity();
    return s;
  }
};

TEST(TeamKnowledge, AnnouncesItselfThenBroadcastsOnlyPastTheTolerance) {
  TeamKnowledge tk(1);
  EXPECT_EQ(tk.tick(0, state_at(1, 0), kEnv), Action::broadcast);  // nobody knows us yet
  tk.on_state(state_at(2, 0, 5000), 0);                            // a teammate appears
  tk.on_sent(state_at(1, 0), 7, 0);
  EXPECT_EQ(tk.active_peers(), 1);
  EXPECT_EQ(tk.tick(1, state_at(1, 1), kEnv), Action::none);  // awaiting its ack
  tk.on_ack(2, 7, 2);
  // Its prediction of us is our own propagation: within the tolerance...
  SharedState own = state_at(1, 2);
  EXPECT_EQ(tk.tick(2, own, kEnv), Action::none);
  EXPECT_LT(tk.worst_prediction_error_m(), 1.0);
  // ... until our estimate moves 12 m away from it (a manoeuvre, a better fix).
  own = state_at(1, 3);
  own.r += Vec3{12, 0, 0};
  EXPECT_EQ(tk.tick(3, own, kEnv), Action::broadcast);
  EXPECT_GT(tk.worst_prediction_error_m(), 10.0);
  // Our prediction of it follows its orbit.
  const TeamKnowledge::Peer* p = tk.peer(2);
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->theirs.time_s(), 3.0, 1e-9);
  EXPECT_LT(norm(p->theirs.position() - state_at(2, 3, 5000).r), 0.5);
}

TEST(TeamKnowledge, ResendsOnceAfterFifteenSecondsThenBacksOff) {
  TeamConfig cfg;
  TeamKnowledge tk(1, cfg);
  Flight own;
  tk.on_state(state_at(2, 0, 3000), 0);
  tk.on_state(state_at(3, 0, -3000), 0);
  ASSERT_EQ(tk.tick(0, own.at(0), kEnv), Action::broadcast);
  tk.on_sent(own.at(0), 1, 0);
  tk.on_ack(2, 1, 1);  // 3 never answers
  for (int t = 1; t < 15; ++t) EXPECT_EQ(tk.tick(t, own.at(t), kEnv), Action::none) << t;
  EXPECT_EQ(tk.tick(15, own.at(15), kEnv), Action::resend);
  tk.on_sent(state_at(1, 0), 1, 15);  // the identical message
  EXPECT_EQ(tk.stats().resends, 1u);
  EXPECT_TRUE(tk.peer(3)->awaiting);
  EXPECT_FALSE(tk.peer(2)->awaiting);  // it had it already
  for (int t = 16; t < 30; ++t) EXPECT_EQ(tk.tick(t, own.at(t), kEnv), Action::none) << t;
  // No second resend: 3 is given up on for the back-off, and nothing else is due.
  EXPECT_EQ(tk.tick(30, own.at(30), kEnv), Action::none);
  EXPECT_FALSE(tk.peer(3)->awaiting);
  for (int t = 31; t < 90; ++t) ASSERT_EQ(tk.tick(t, own.at(t), kEnv), Action::none) << t;
  // After the back-off, 3 still holds nothing of ours: broadcast again.
  EXPECT_EQ(tk.tick(90, own.at(90), kEnv), Action::broadcast);
  // An ack of an older broadcast changes nothing.
  tk.on_sent(own.at(90), 2, 90);
  tk.on_ack(3, 1, 91);
  EXPECT_EQ(tk.stats().stale_acks, 1u);
  EXPECT_TRUE(tk.peer(3)->awaiting);
}

TEST(TeamKnowledge, ForgetsATeammateSilentForADayAndIgnoresOldStates) {
  TeamKnowledge tk(1);
  tk.on_state(state_at(2, 100, 1000), 100);
  tk.on_state(state_at(2, 50, 1000), 101);  // older than the one held
  EXPECT_EQ(tk.stats().stale_states, 1u);
  EXPECT_EQ(tk.stats().states_received, 1u);
  tk.on_state(state_at(1, 100), 101);  // our own id: not a teammate
  EXPECT_EQ(tk.active_peers(), 1);
  tk.tick(100 + 86400, state_at(1, 100), kEnv);
  EXPECT_EQ(tk.active_peers(), 1);  // a day to the second: still there
  tk.tick(100 + 86402, state_at(1, 100), kEnv);
  EXPECT_EQ(tk.active_peers(), 0);
  EXPECT_EQ(tk.stats().dropped, 1u);
  // The table is bounded.
  for (uint8_t id = 10; id < 10 + TeamKnowledge::kMaxPeers + 2; ++id) tk.on_state(state_at(id, 200), 200);
  EXPECT_EQ(tk.active_peers(), TeamKnowledge::kMaxPeers);
  EXPECT_EQ(tk.stats().table_full, 2u);
}

// The surprise of a teammate's new state (issue 7, the chaser's common-mode
// correction): new minus our prediction of it at the new state's time, once.
// A teammate flown by the on-board model from its first state and shared 2 s
// after our last tick, displaced by a known 3 m and 2 mm/s, gives exactly
// that (the two-body carry over 2 s is good to centimetres).
TEST(TeamKnowledge, ANewStateGivesItsSurpriseOnce) {
  TeamKnowledge tk(2);
  Flight f;  // teammate 1, as the model flies it
  Vec3 dr, dv;
  double from = -1;
  tk.on_state(f.at(0), 0);
  EXPECT_FALSE(tk.take_surprise(1, dr, dv, from));  // nothing to compare the first with
  for (int t = 1; t <= 100; ++t) tk.tick(t, state_at(2, t), kEnv);
  SharedState s = f.at(102);
  s.r = s.r + Vec3{3, 0, 0};
  s.v = s.v + Vec3{0, 0.002, 0};
  tk.on_state(s, 102);
  ASSERT_TRUE(tk.take_surprise(1, dr, dv, from));
  EXPECT_NEAR(dr.x, 3.0, 0.05);
  EXPECT_NEAR(dr.y, 0.0, 0.05);
  EXPECT_NEAR(dr.z, 0.0, 0.05);
  EXPECT_NEAR(dv.y, 0.002, 5e-4);
  EXPECT_EQ(from, 0.0);  // since the first state
  EXPECT_FALSE(tk.take_surprise(1, dr, dv, from));  // once
  EXPECT_FALSE(tk.take_surprise(9, dr, dv, from));  // no such teammate
  EXPECT_EQ(tk.peer(1)->surprises, 1u);
}

// A teammate's prediction of us keeps up while it owes an ack or backs off,
// and a tick long after the last one compares nothing until the bounded
// catch-up is there (review findings: epochs hundreds of km apart).
TEST(TeamKnowledge, PredictionsKeepUpThroughAcksBackOffsAndGaps) {
  TeamKnowledge tk(1);
  Flight own;
  tk.on_state(state_at(2, 0, 3000), 0);
  tk.on_state(state_at(3, 0, -3000), 0);
  ASSERT_EQ(tk.tick(0, own.at(0), kEnv), Action::broadcast);
  tk.on_sent(own.at(0), 1, 0);
  tk.on_ack(2, 1, 0);
  tk.on_ack(3, 1, 0);
  SharedState second;
  for (int t = 1; t <= 200; ++t) {
    const SharedState now = own.at(t);
    if (t == 5) {  // broadcast 2: 3 misses it (and its resend)
      second = now;
      tk.on_sent(second, 2, 5);
      tk.on_ack(2, 2, 5);
    }
    const Action a = tk.tick(t, now, kEnv);
    if (a == Action::resend) tk.on_sent(second, 2, t);
    ASSERT_NE(a, Action::broadcast) << t;  // both predictions are exact: nothing to say
    ASSERT_LT(tk.worst_prediction_error_m(), 1.0) << t;
  }
  EXPECT_NEAR(tk.peer(3)->ours.time_s(), 200.0, 1e-9);
  // One tick 300 s later: no comparison of mismatched epochs.
  EXPECT_EQ(tk.tick(500, own.at(500), kEnv), Action::none);
  EXPECT_LT(tk.worst_prediction_error_m(), 1.0);
}

// ------------------------------------------------- the thesis' comparison

// One satellite on the high-fidelity truth (EGM96 8x8, Harris-Priester,
// SRP, Sun and Moon) with 10 m / 0.3 m/s GPS at 1 Hz; a teammate that
// acknowledges every broadcast at once. It shares either its EKF estimate
// or its raw fix; over 10 orbits after half an orbit of warm-up, count the
// broadcasts and score the teammate's prediction of it against the truth.
struct SharingResult {
  double mean_between_s = 0;
  double within_tol = 0, within_2tol = 0;  // fractions of seconds
  uint32_t broadcasts = 0;
};

SharingResult share(bool with_filter) {
  o::ClassicalElements el{};
  el.a_m = 6378137.0 + 525e3;
  el.i_rad = 97.5 * kPi / 180;
  el.raan_rad = 30 * kPi / 180;
  o::TruthConfig tc;
  o::TruthPropagator truth(el, tc);
  const double period = 2 * kPi * std::sqrt(el.a_m * el.a_m * el.a_m / kMuEarth);
  const int warmup = static_cast<int>(period / 2), total = warmup + static_cast<int>(10 * period);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01(0, 1);
  EkfConfig ec;
  ec.sigma_vel_mps = 0.3;
  OrbitEkf<float> f(ec);
  TeamKnowledge tk(1);
  tk.on_state(state_at(2, 0, 20000), 0);
  ForceEnv env = kEnv;
  SharingResult res;
  uint16_t seq = 0;
  int scored = 0, in1 = 0, in2 = 0;
  for (int t = 0; t <= total; ++t) {
    const o::StateVector x = truth.state_at(t);
    if (t % 3600 == 0) truth.forget_before(t - 10.0);
    if (t % 60 == 0) env = {sun_position(kJd0 + t / 86400.0), moon_position(kJd0 + t / 86400.0)};
    const Vec3 tr{x.r.x, x.r.y, x.r.z}, tv{x.v.x, x.v.y, x.v.z};
    const Vec3 zr = tr + Vec3{n01(rng), n01(rng), n01(rng)} * 10.0;
    const Vec3 zv = tv + Vec3{n01(rng), n01(rng), n01(rng)} * 0.3;
    if (t == 0) {
      f.initialise(0, zr, zv, true);
    } else {
      f.predict_to(t, env);
      f.update(zr, &zv);
    }
    SharedState own;
    own.id = 1;
    own.t_s = t;
    own.r = with_filter ? f.position() : zr;
    own.v = with_filter ? f.velocity() : zv;
    own.params = with_filter ? f.params() : ec.params0;
    if (tk.tick(t, own, env) != Action::none) {
      tk.on_sent(own, ++seq, t);
      tk.on_ack(2, seq, t);
      if (t >= warmup) ++res.broadcasts;
    }
    if (t >= warmup) {
      // What the teammate believes of us, against where we really are.
      const double e = norm(tk.peer(2)->ours.position() - tr);
      ++scored;
      in1 += e <= 10.0;
      in2 += e <= 20.0;
    }
    // The teammate keeps talking (its own shares), so it is never dropped.
    if (t % 600 == 0) tk.on_state(state_at(2, t, 20000), t);
  }
  res.mean_between_s = res.broadcasts ? (total - warmup) / static_cast<double>(res.broadcasts) : 1e9;
  res.within_tol = static_cast<double>(in1) / scored;
  res.within_2tol = static_cast<double>(in2) / scored;
  return res;
}

TEST(TeamKnowledge, SharingTheFilteredStateBroadcastsSeveralTimesLessThanRawFixes) {
  const SharingResult raw = share(false), ekf = share(true);
  std::printf("10 m tolerance, 10 orbits: raw fixes every %.0f s (%u), EKF states every %.0f s (%u), %.1fx; "
              "teammate's prediction of the EKF sharer within 10 m %.1f %%, within 20 m %.1f %%\n",
              raw.mean_between_s, raw.broadcasts, ekf.mean_between_s, ekf.broadcasts,
              ekf.mean_between_s / raw.mean_between_s, 100 * ekf.within_tol, 100 * ekf.within_2tol);
  EXPECT_GE(ekf.mean_between_s, 3.0 * raw.mean_between_s);  // the bound (thesis: 3.7x)
  EXPECT_GE(ekf.within_tol, 0.80);                           // thesis Fig. 54
  EXPECT_GE(ekf.within_2tol, 0.99);
}

}  // namespace
