// RANGE lines (firmware/tasks/sband_task): each exchange's uncalibrated and
// calibrated distance against the truth distance between the two
// satellites at that instant; statistics for the summary and a plot of the
// calibrated error and the distance over the run.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

double Simulator::truth_distance_m(const Node& a, size_t b, uint64_t t_us) const {
  const orbit::Vec3 p = rf_->position_of(a.index, t_us), q = rf_->position_of(b, t_us);
  const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The node whose satellite_id (config) is `id`, or -1.
int Simulator::node_of_satellite(uint32_t id) const {
  for (const auto& np : nodes_) {
    const auto it = np->spec.config.find("satellite_id");
    if (it != np->spec.config.end() && std::strtoul(it->second.c_str(), nullptr, 0) == id)
      return static_cast<int>(np->index);
  }
  return -1;
}

void Simulator::range_report(Node& n, std::map<std::string, std::string> f) {
  if (!rf_) return;
  const int peer = node_of_satellite(static_cast<uint32_t>(std::stoul(f["peer"])));
  if (peer < 0) return;
  const uint64_t t_us = std::stoull(f["t_ms"]) * 1000;  // a bad field throws: the caller logs it
  const double truth = truth_distance_m(n, static_cast<size_t>(peer), t_us);
  n.range_attempts.push_back({truth, f.count("fail") == 0});
  if (f.count("fail") != 0) {  // the exchange failed: no distance
    ++n.sum.range_failures;
    return;
  }
  auto metres = [&](const char* k) { return static_cast<double>(std::stoll(f[k].empty() ? "0" : f[k])) / 1000.0; };
  const double raw_err = metres("mm") - truth, cal_err = metres("cal_mm") - truth;
  NodeSummary& s = n.sum;
  ++s.ranges;
  s.range_raw_err_m.add(std::fabs(raw_err));
  s.range_cal_err_m.add(std::fabs(cal_err));
  if (s.ranges == 1) n.range_first_t_s = static_cast<double>(t_us) / 1e6;
  // After an hour of pairs the calibration has had its chance (both ends' filters warm).
  if (static_cast<double>(t_us) / 1e6 >= n.range_first_t_s + 3600.0) s.range_cal_conv_err_m.add(std::fabs(cal_err));
  n.range_samples.push_back({static_cast<double>(t_us) / 1e6, static_cast<size_t>(peer), truth, raw_err, cal_err});
  log(n, "range", "peer=" + nodes_[static_cast<size_t>(peer)]->spec.name + " truth_m=" + std::to_string(truth) +
                      " error_m=" + std::to_string(raw_err) + " cal_error_m=" + std::to_string(cal_err));
}

void Simulator::write_range_plot() const {
  bool any = false;
  for (const auto& n : nodes_) any = any || !n->range_samples.empty();
  if (!any) return;
  const double unit = run_plot_unit();
  plot::LinePlot p = run_plot("S-band ranging against the truth");
  plot::Panel& cal = p.add_panel("calibrated range error [m]");
  plot::Panel& raw = p.add_panel("uncalibrated range error [m]");
  plot::Panel& dist = p.add_panel("distance [km]");
  for (const auto& np : nodes_) {
    const Node& n = *np;
    for (const auto& other : nodes_) {
      std::vector<double> t, c, r, d;
      for (const Node::RangeSample& s : n.range_samples) {
        if (s.peer != other->index) continue;
        t.push_back(s.t_s / unit);
        c.push_back(s.cal_err_m);
        r.push_back(s.raw_err_m);
        d.push_back(s.truth_m / 1000.0);
      }
      if (t.empty()) continue;
      const std::string label = n.spec.name + "-" + other->spec.name;
      cal.add(label, t, c);
      raw.add(label, t, r);
      dist.add(label, t, d);
    }
  }
  const std::string path = opt_.out_dir + "/ranging.png";
  if (!p.write_png(path)) std::fprintf(stderr, "swarmsat-sim: cannot write %s\n", path.c_str());
}

}  // namespace swarmsat::sim
