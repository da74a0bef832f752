// The chaser's relative-navigation figure (issue 7; V-R3x Fig. 6): for a
// node with "rtn_target", each NAV estimate's position error expressed in
// the target's truth RTN frame at the estimate's time (R = r/|r|,
// N = r x v/|r x v|, T = N x R, from the target's inertial truth state).
// Statistics after convergence, from the chaser phase's start (the node's
// CHASER line; without one, its first NAV line) plus one orbit, and
// out/<scenario>/rtn.png.
#include <cmath>
#include <cstdio>

#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

void Simulator::rtn_report(Node& n, uint64_t t_us, const orbit::Vec3& est_ecef, const orbit::Vec3& truth_ecef) {
  if (n.spec.rtn_target.empty() || !rf_) return;
  size_t target = nodes_.size();
  for (const auto& np : nodes_)
    if (np->spec.name == n.spec.rtn_target) target = np->index;
  if (target == nodes_.size() || !rf_->has_orbit(target)) return;
  const orbit::StateVector tg = rf_->state_of(target, t_us);
  const double g = orbit::gmst_rad(rf_->epoch_jd() + static_cast<double>(t_us) / 86400e6);
  const orbit::Vec3 e = orbit::ecef_to_eci(est_ecef - truth_ecef, g);  // a rotation: the error vector in ECI
  const orbit::Vec3 r_hat = tg.r * (1.0 / orbit::norm(tg.r));
  const orbit::Vec3 h = orbit::cross(tg.r, tg.v);
  const orbit::Vec3 n_hat = h * (1.0 / orbit::norm(h));
  const orbit::Vec3 t_hat = orbit::cross(n_hat, r_hat);
  const double t_s = static_cast<double>(t_us) / 1e6;
  const Node::RtnSample x{t_s, orbit::dot(e, r_hat), orbit::dot(e, t_hat), orbit::dot(e, n_hat)};
  n.rtn_samples.push_back(x);
  n.sum.has_rtn = true;
  char buf[160];
  std::snprintf(buf, sizeof buf, "target=%s r_m=%.3f t_m=%.3f n_m=%.3f", n.spec.rtn_target.c_str(), x.r, x.t, x.n);
  log(n, "rtn", buf);
}

// Once at the end: the converged statistics (they need the chaser's start
// and its orbit period) and the plot.
void Simulator::finish_rtn_report() {
  bool any = false;
  for (auto& np : nodes_) {
    Node& n = *np;
    if (n.rtn_samples.empty()) continue;
    any = true;
    NodeSummary& s = n.sum;
    const double a = 6378137.0 + n.spec.orbit.altitude_km * 1000.0;
    const double orbit_s = 2.0 * M_PI * std::sqrt(a * a * a / 3.986004418e14);
    const double start = n.chaser_start_t_s >= 0 ? n.chaser_start_t_s : n.rtn_samples.front().t_s;
    s.nav_rtn_conv_from_s = start + orbit_s;
    // From when on every estimate is within 10 m (3-D), counted from the start.
    double last_above = start;
    for (const Node::RtnSample& x : n.rtn_samples) {
      const double e3 = std::sqrt(x.r * x.r + x.t * x.t + x.n * x.n);
      if (x.t_s >= start && e3 >= 10.0) last_above = x.t_s;
      if (x.t_s < s.nav_rtn_conv_from_s) continue;
      s.nav_rtn_r_m.add(x.r);
      s.nav_rtn_t_m.add(x.t);
      s.nav_rtn_n_m.add(x.n);
      s.nav_rtn_3d_m.add(e3);
    }
    s.nav_rtn_below_10m_after_s = last_above - start;
    if (!n.rtn_samples.empty() && last_above >= n.rtn_samples.back().t_s) s.nav_rtn_below_10m_after_s = -1;
  }
  if (!any) return;
  const double unit = run_plot_unit();
  plot::LinePlot p = run_plot("relative navigation: position error in the target's RTN frame");
  plot::Panel& pr = p.add_panel("radial error [m]");
  plot::Panel& pt = p.add_panel("along-track error [m]");
  plot::Panel& pn = p.add_panel("cross-track error [m]");
  plot::Panel& p3 = p.add_panel("3-D error [m]");
  for (const auto& np : nodes_) {
    const Node& n = *np;
    if (n.rtn_samples.empty()) continue;
    std::vector<double> t, r, tt, nn, e3;
    for (const Node::RtnSample& x : n.rtn_samples) {
      t.push_back(x.t_s / unit);
      r.push_back(x.r);
      tt.push_back(x.t);
      nn.push_back(x.n);
      e3.push_back(std::sqrt(x.r * x.r + x.t * x.t + x.n * x.n));
    }
    const std::string label = n.spec.name + " in " + n.spec.rtn_target + "'s RTN";
    pr.add(label, t, r);
    pt.add(label, t, tt);
    pn.add(label, t, nn);
    p3.add(label, t, e3);
    if (n.chaser_start_t_s >= 0) {  // where the GPS went off, and one orbit later
      const double a = 6378137.0 + n.spec.orbit.altitude_km * 1000.0;
      const double orbit_s = 2.0 * M_PI * std::sqrt(a * a * a / 3.986004418e14);
      double ymax = 0;
      for (double v : e3) ymax = std::fmax(ymax, v);
      p3.add("GPS off", {n.chaser_start_t_s / unit, n.chaser_start_t_s / unit}, {0.0, ymax});
      p3.add("+1 orbit", {(n.chaser_start_t_s + orbit_s) / unit, (n.chaser_start_t_s + orbit_s) / unit},
             {0.0, ymax});
    }
  }
  p3.y_min = 0.0;
  const std::string path = opt_.out_dir + "/rtn.png";
  if (!p.write_png(path)) std::fprintf(stderr, "swarmsat-sim: cannot write %s\n", path.c_str());
}

}  // namespace swarmsat::sim
