// The power summary plot: battery voltage, state of charge, charger current
// and mode of every node with a power model, one sample a minute.
#include <cstdio>

#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

double Simulator::run_plot_unit() const { return static_cast<double>(end_us_) / 1e6 > 3 * 86400.0 ? 86400.0 : 3600.0; }

plot::LinePlot Simulator::run_plot(const std::string& what) const {
  plot::LinePlot p(scenario_.name + ": " + what, 1200, 190);
  p.set_x_label(run_plot_unit() == 86400.0 ? "time [days]" : "time [h]");
  return p;
}

void Simulator::write_power_plot() const {
  bool any = false;
  for (const auto& n : nodes_) any = any || !n->power_samples.empty();
  if (!any) return;
  const double unit = run_plot_unit();
  plot::LinePlot p = run_plot("power");
  plot::Panel& v = p.add_panel("battery [V]");
  plot::Panel& soc = p.add_panel("state of charge [%]");
  plot::Panel& sol = p.add_panel("charger current [mA]");
  plot::Panel& mode = p.add_panel("mode");
  mode.y_ticks = {{0, "deploy"}, {1, "nominal"}, {2, "low_power"}, {3, "downlink"}, {4, "safe"}};
  mode.y_min = -0.5;
  mode.y_max = 4.5;
  for (const auto& np : nodes_) {
    const Node& n = *np;
    if (n.power_samples.empty()) continue;
    std::vector<double> t, vb, sc, sm, md;
    for (const Node::PowerSample& s : n.power_samples) {
      t.push_back(s.t_s / unit);
      vb.push_back(s.battery_v);
      sc.push_back(100.0 * s.soc);
      sm.push_back(s.solar_ma);
      md.push_back(s.mode < 0 ? std::nan("") : static_cast<double>(s.mode));
    }
    v.add(n.spec.name, t, vb);
    soc.add(n.spec.name, t, sc);
    sol.add(n.spec.name, t, sm);
    mode.add(n.spec.name, t, md, /*step=*/true);
  }
  const std::string path = opt_.out_dir + "/power.png";
  if (!p.write_png(path)) std::fprintf(stderr, "swarmsat-sim: cannot write %s\n", path.c_str());
}

}  // namespace swarmsat::sim
