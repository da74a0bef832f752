#include "firmware/nav/team_knowledge.hpp"

#include <cmath>

#include "firmware/nav/orbit_ekf.hpp"

namespace swarmsat::nav {

void StatePropagator::reset(const SharedState& s) {
  origin_ = s;
  valid_ = true;
  t_ = s.t_s;
  r_ = s.r;
  v_ = s.v;
}

bool StatePropagator::advance_to(double t_s, const ForceEnv& env, uint32_t max_steps) {
  if (!valid_) return false;
  for (uint32_t n = 0; n < max_steps && t_s - t_ > 1e-9; ++n) {
    const double dt = t_s - t_ < 1.0 ? t_s - t_ : 1.0;
    (void)rk4_state_step<float>(r_, v_, dt, origin_.params, env, ForceTerms{});
    t_ += dt;
  }
  return t_s - t_ <= 1e-9;
}

TeamKnowledge::Peer* TeamKnowledge::find(uint8_t id) {
  for (Peer& p : peers_)
    if (p.active && p.id == id) return &p;
  return nullptr;
}

const TeamKnowledge::Peer* TeamKnowledge::peer(uint8_t id) const {
  for (const Peer& p : peers_)
    if (p.active && p.id == id) return &p;
  return nullptr;
}

TeamKnowledge::Peer* TeamKnowledge::find_or_add(uint8_t id, double now_s) {
  if (id == own_id_) return nullptr;
  if (Peer* p = find(id)) return p;
  for (Peer& p : peers_)
    if (!p.active) {
      p = Peer{};
      p.active = true;
      p.id = id;
      p.last_heard_s = now_s;
      return &p;
    }
  ++stats_.table_full;
  return nullptr;
}

int TeamKnowledge::active_peers() const {
  int n = 0;
  for (const Peer& p : peers_) n += p.active ? 1 : 0;
  return n;
}

void TeamKnowledge::on_state(const SharedState& s, double now_s) {
  Peer* p = find_or_add(s.id, now_s);
  if (p == nullptr) return;
  p->last_heard_s = now_s;
  if (p->theirs.valid() && s.t_s <= p->theirs.origin().t_s) {
    ++stats_.stale_states;
    return;
  }
  if (p->theirs.valid() && std::fabs(s.t_s - p->theirs.time_s()) < 10.0) {
    // The prediction carried to the new state's time (a few seconds either
    // way: one RK4 step of the field with J2; drag, SRP and the Sun and Moon
    // change nothing there at the millimetre level).
    Vec3 pr = p->theirs.position(), pv = p->theirs.velocity();
    const double dt = s.t_s - p->theirs.time_s();
    if (dt != 0) {
      ForceTerms terms;
      terms.drag = terms.srp = terms.third_bodies = false;
      (void)rk4_state_step<double>(pr, pv, dt, p->theirs.origin().params, ForceEnv{}, terms);
    }
    p->surprise_r = s.r - pr;
    p->surprise_v = s.v - pv;
    p->surprise_from_s = p->theirs.origin().t_s;
    p->surprise_pending = true;
    ++p->surprises;
  }
  p->theirs.reset(s);
  ++stats_.states_received;
}

bool TeamKnowledge::take_surprise(uint8_t id, Vec3& dr, Vec3& dv, double& from_s) {
  Peer* p = find(id);
  if (p == nullptr || !p->surprise_pending) return false;
  p->surprise_pending = false;
  from_s = p->surprise_from_s;
  dr = p->surprise_r;
  dv = p->surprise_v;
  return true;
}

void TeamKnowledge::on_ack(uint8_t id, uint16_t seq, double now_s) {
  Peer* p = find_or_add(id, now_s);
  if (p == nullptr) return;
  p->last_heard_s = now_s;
  if (!have_sent_ || seq != last_seq_) {
    ++stats_.stale_acks;  // an ack of an older broadcast: superseded
    return;
  }
  p->ours.reset(last_sent_);
  p->awaiting = false;
  p->resends = 0;
  ++stats_.acks;
}

void TeamKnowledge::on_sent(const SharedState& own, uint16_t seq, double now_s) {
  const bool resend = have_sent_ && seq == last_seq_;
  last_sent_ = own;
  last_seq_ = seq;
  have_sent_ = true;
  resend ? ++stats_.resends : ++stats_.broadcasts;
  for (Peer& p : peers_) {
    if (!p.active) continue;
    if (!resend) p.resends = 0;
    if (resend && !p.awaiting) continue;  // it has this one already
    p.awaiting = true;
    p.awaiting_seq = seq;
    p.sent_at_s = now_s;
    if (resend) ++p.resends;
  }
}

TeamKnowledge::Action TeamKnowledge::tick(double now_s, const SharedState& own, const ForceEnv& env) {
  worst_error_m_ = 0;
  bool need_broadcast = !have_sent_;  // nobody knows us yet
  bool need_resend = false;
  for (Peer& p : peers_) {
    if (!p.active) continue;
    if (now_s - p.last_heard_s > cfg_.drop_after_s) {
      p.active = false;
      ++stats_.dropped;
      continue;
    }
    (void)p.theirs.advance_to(now_s, env, cfg_.max_steps_per_tick);
    if (p.awaiting && now_s - p.sent_at_s >= cfg_.ack_timeout_s) {
      if (p.resends < cfg_.max_resends) {
        need_resend = true;
      } else {
        p.awaiting = false;  // give up on this one for a while
        p.backoff_until_s = now_s + cfg_.retry_after_s;
      }
    }
    // Its prediction of us, carried to our estimate's time every tick (also
    // while awaiting or backing off, so it never falls behind); compared
    // only once it is there (a catch-up is bounded per tick).
    const bool current = p.ours.valid() && p.ours.advance_to(own.t_s, env, cfg_.max_steps_per_tick) &&
                         std::fabs(p.ours.time_s() - own.t_s) < 1e-6;
    if (p.awaiting || now_s < p.backoff_until_s) continue;
    if (!p.ours.valid()) {
      need_broadcast = true;  // it has never acknowledged a state of ours
      continue;
    }
    if (!current) {
      // Ahead of our estimate: our filter started again; tell them anew.
      if (p.ours.time_s() > own.t_s + 1.0) need_broadcast = true;
      continue;
    }
    const double e = norm(p.ours.position() - own.r);
    if (e > worst_error_m_) worst_error_m_ = e;
    if (e + cfg_.own_sigma_margin * own.pos_sigma_m > cfg_.tolerance_m) need_broadcast = true;
  }
  if (need_broadcast) return Action::broadcast;
  if (need_resend) return Action::resend;
  return Action::none;
}

}  // namespace swarmsat::nav
