// The navigation summary plot: each node's on-board estimate (its NAV lines,
// one a minute) against the truth: position error, velocity error, and the
// filter's own 1-sigma position uncertainty, which should follow the error.
#include <cstdio>

#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

void Simulator::write_nav_plot() const {
  bool any = false;
  for (const auto& n : nodes_) any = any || !n->nav_samples.empty();
  if (!any) return;
  const double unit = run_plot_unit();
  plot::LinePlot p = run_plot("on-board orbit estimate against the truth");
  plot::Panel& pos = p.add_panel("position error [m]");
  plot::Panel& vel = p.add_panel("velocity error [cm/s]");
  plot::Panel& sig = p.add_panel("filter position sigma [m]");
  for (const auto& np : nodes_) {
    const Node& n = *np;
    if (n.nav_samples.empty()) continue;
    std::vector<double> t, ep, ev, sp;
    for (const Node::NavSample& s : n.nav_samples) {
      t.push_back(s.t_s / unit);
      ep.push_back(s.pos_err_m);
      ev.push_back(100.0 * s.vel_err_mps);
      sp.push_back(s.sigma_m);
    }
    pos.add(n.spec.name, t, ep);
    vel.add(n.spec.name, t, ev);
    sig.add(n.spec.name, t, sp);
  }
  pos.y_min = vel.y_min = sig.y_min = 0.0;
  const std::string path = opt_.out_dir + "/nav.png";
  if (!p.write_png(path)) std::fprintf(stderr, "swarmsat-sim: cannot write %s\n", path.c_str());
}

}  // namespace swarmsat::sim
