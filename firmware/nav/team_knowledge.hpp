// What a satellite knows of its teammates, and what they know of it (issue
// 7 item 6; the Browne thesis' state sharing). Each satellite propagates its
// teammates from the last states they shared, with the on-board force model
// by direct propagation (no state transition matrix: the thesis shows those
// fail beyond a few hundred km). It also propagates, for each teammate, the
// state of its own that this teammate last acknowledged: that is the
// teammate's prediction of it. When any such prediction drifts from its own
// current estimate by more than the tolerance, it broadcasts its state; a
// teammate that does not acknowledge within 15 s gets one resend, then the
// satellite waits a back-off before trying that teammate again. A teammate
// silent for a day is dropped. Pure logic: the crosslink task carries the
// states and acknowledgements (docs/formats/crosslink.md).
#pragma once
#include <cstdint>

#include "firmware/nav/force_model.hpp"
#include "firmware/nav/vec3.hpp"

namespace swarmsat::nav {

// A satellite's orbit state as it is shared: inertial, at a GPS time.
struct SharedState {
  uint8_t id = 0;
  double t_s = 0;  // GPS seconds of the epoch
  Vec3 r, v;
  ForceParams params{};
  float pos_sigma_m = 0, vel_sigma_mps = 0;
};

// A shared state carried forward with the on-board model, one RK4 step a
// second (float stage accelerations, like the filter), bounded per call.
class StatePropagator {
 public:
  void reset(const SharedState& s);
  bool valid() const { return valid_; }
  // Towards t_s, at most max_steps steps; true once there.
  bool advance_to(double t_s, const ForceEnv& env, uint32_t max_steps);
  double time_s() const { return t_; }
  const Vec3& position() const { return r_; }
  const Vec3& velocity() const { return v_; }
  const SharedState& origin() const { return origin_; }

 private:
  SharedState origin_;
  bool valid_ = false;
  double t_ = 0;
  Vec3 r_, v_;
};

struct TeamConfig {
  double tolerance_m = 10.0;    // a teammate's prediction of us may be this far off
  // ... from the truth, which we know only to our own position sigma: a
  // prediction is held off by this many of those sigmas (0: against the
  // estimate alone, as in the thesis).
  double own_sigma_margin = 1.0;
  double ack_timeout_s = 15.0;  // then one resend
  uint8_t max_resends = 1;
  double retry_after_s = 60.0;  // after the resend went unanswered too
  double drop_after_s = 86400.0;  // a teammate silent this long is forgotten
  uint32_t max_steps_per_tick = 32;  // propagation per propagator per tick
};

struct TeamStats {
  uint32_t broadcasts = 0, resends = 0, acks = 0, stale_acks = 0, states_received = 0, stale_states = 0;
  uint32_t dropped = 0, table_full = 0;
};

class TeamKnowledge {
 public:
  static constexpr int kMaxPeers = 8;

  struct Peer {
    bool active = false;
    uint8_t id = 0;
    double last_heard_s = 0;       // a state or an ack from it
    StatePropagator theirs;        // our prediction of it
    StatePropagator ours;          // its prediction of us (what it acknowledged)
    uint16_t awaiting_seq = 0;     // our broadcast it has not acknowledged
    bool awaiting = false;
    double sent_at_s = 0;
    uint8_t resends = 0;
    double backoff_until_s = 0;
    // How far its new state was from our prediction of it, at the new
    // state's time (new minus predicted): the effect of what the on-board
    // model misses over the interval since its last state (and of its
    // filter's own corrections). A chaser near it misses the same field.
    Vec3 surprise_r, surprise_v;
    double surprise_from_s = 0;  // the interval it covers: the previous state's time
    bool surprise_pending = false;
    uint32_t surprises = 0;
  };

  enum class Action : uint8_t { none, broadcast, resend };

  TeamKnowledge(uint8_t own_id, const TeamConfig& cfg = {}) : own_id_(own_id), cfg_(cfg) {}

  // A teammate's shared state (already authenticated). Older than the one
  // held: ignored.
  void on_state(const SharedState& s, double now_s);
  // A teammate acknowledged our broadcast `seq`.
  void on_ack(uint8_t peer, uint16_t seq, double now_s);
  // The crosslink task sent our state as `seq` (a broadcast or a resend).
  void on_sent(const SharedState& own, uint16_t seq, double now_s);

  // Once a second: carries every prediction to now, drops silent
  // teammates, and says whether to broadcast our state (own: the current
  // filter estimate at now_s) or resend the last broadcast.
  Action tick(double now_s, const SharedState& own, const ForceEnv& env);

  // The largest distance between our estimate and a teammate's prediction
  // of us at the last tick (m), and how many teammates are active.
  double worst_prediction_error_m() const { return worst_error_m_; }
  int active_peers() const;
  const Peer* peer(uint8_t id) const;
  // The surprise of the teammate's latest state (Peer::surprise_r/_v), once:
  // false when none arrived since the last call.
  // from_s: the start of the interval it covers (the previous state's time).
  bool take_surprise(uint8_t id, Vec3& dr, Vec3& dv, double& from_s);
  const TeamStats& stats() const { return stats_; }
  const TeamConfig& config() const { return cfg_; }

 private:
  Peer* find(uint8_t id);
  Peer* find_or_add(uint8_t id, double now_s);

  uint8_t own_id_;
  TeamConfig cfg_;
  Peer peers_[kMaxPeers];
  SharedState last_sent_{};
  uint16_t last_seq_ = 0;
  bool have_sent_ = false;
  double worst_error_m_ = 0;
  TeamStats stats_;
};

}  // namespace swarmsat::nav
