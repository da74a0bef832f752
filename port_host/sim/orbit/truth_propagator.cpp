#include "port_host/sim/orbit/truth_propagator.hpp"

#include <algorithm>
#include <limits>

#include "port_host/sim/orbit/moon.hpp"
#include "port_host/sim/orbit/sun.hpp"
#include "port_host/sim/orbit/third_body.hpp"

namespace swarmsat::sim::orbit {
namespace {

OdeState pack(const StateVector& s) { return {s.r.x, s.r.y, s.r.z, s.v.x, s.v.y, s.v.z}; }
StateVector unpack(const OdeState& y) { return {{y[0], y[1], y[2]}, {y[3], y[4], y[5]}}; }

}  // namespace

TruthPropagator::TruthPropagator(const StateVector& epoch_state, const TruthConfig& cfg)
    : cfg_(cfg),
      field_(cfg.gravity_degree, cfg.gravity_order),
      epoch_(epoch_state),
      integrator_([this](double t, const OdeState& y, OdeState& dy) { rhs(t, y, dy); }, cfg.integrator) {
  integrator_.reset(0.0, pack(epoch_));
}

ForceBreakdown TruthPropagator::forces(double t_s, const StateVector& s) const {
  ForceBreakdown f;
  const double jd = julian_date_after(cfg_.epoch_jd, t_s);
  f.gravity = field_.accel_eci(s.r, gmst_rad(jd));
  const bool need_sun =
      cfg_.sun || cfg_.srp || (cfg_.drag && cfg_.atmosphere == AtmosphereModel::kHarrisPriester);
  const Vec3 sun = need_sun ? sun_position_eci(jd) : Vec3{};
  if (cfg_.drag) {
    f.density = cfg_.atmosphere == AtmosphereModel::kHarrisPriester
                    ? harris_priester_density(s.r, sun, cfg_.harris_priester_exponent)
                    : exponential_density(norm(s.r) - kWgs84A);
    f.drag = drag_accel(s.r, s.v, f.density, cfg_.cd_area_over_mass);
  }
  if (cfg_.srp) {
    f.sunlit = sunlit_fraction(s.r, sun, cfg_.shadow);
    f.srp = srp_accel(s.r, sun, cfg_.cr_area_over_mass, cfg_.shadow);
  }
  if (cfg_.sun) f.sun = third_body_accel(s.r, sun, kMuSun);
  if (cfg_.moon) f.moon = third_body_accel(s.r, moon_position_eci(jd), kMuMoon);
  return f;
}

void TruthPropagator::rhs(double t, const OdeState& y, OdeState& dy) const {
  const StateVector s = unpack(y);
  const Vec3 a = forces(t, s).total();
  dy = {s.v.x, s.v.y, s.v.z, a.x, a.y, a.z};
}

StateVector TruthPropagator::state_at(double t_s) {
  if (segments_.empty() && t_s <= 0) return epoch_;
  while (!failed_ && integrator_.t() < t_s) {
    DenseSegment seg;
    // No step is cut short to land on t_s: the step sequence (hence every
    // answer) does not depend on which times were asked.
    if (!integrator_.step(std::numeric_limits<double>::max(), &seg)) {
      failed_ = true;
      break;
    }
    segments_.push_back(seg);
  }
  if (segments_.empty()) return epoch_;
  if (t_s >= integrator_.t()) return unpack(integrator_.y());  // failed, or exactly at the end
  const double t = std::max(t_s, segments_.front().t0);
  // The segment with t0 <= t < t1.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const DenseSegment& s) { return v < s.t0; });
  if (it != segments_.begin()) --it;
  return unpack(it->eval(t));
}

void TruthPropagator::forget_before(double t_s) {
  while (segments_.size() > 1 && segments_.front().t1() < t_s) segments_.pop_front();
}

}  // namespace swarmsat::sim::orbit
