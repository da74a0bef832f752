// The swarm's lines (firmware/tasks/sband_task, docs/sband.md) against the
// truth: the bulk link test's goodput at the distance it ran over (BULKTX,
// BULK), each satellite's prediction of its teammates (TEAM) against their
// truth orbits, and the state broadcasts (SHARE). With the ranging attempts
// of range_report.cpp they make out/<scenario>/swarm.png: goodput and
// ranging success against distance, and the prediction errors over time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "port_host/sim/devices/gps_receiver_model.hpp"
#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/sim_node.hpp"

namespace swarmsat::sim {

void Simulator::swarm_report(Node& n, const std::string& word, std::map<std::string, std::string> f) {
  if (!rf_) return;
  NodeSummary& s = n.sum;
  auto u64 = [&](const char* k) { return std::stoull(f.at(k)); };  // a missing field throws: the caller logs it
  if (word == "BULKTX") {
    const int peer = node_of_satellite(static_cast<uint32_t>(u64("peer")));
    if (peer < 0) return;
    ++s.bulk_sessions;
    const bool ok = f["result"] == "complete";
    const uint64_t start_us = u64("start_ms") * 1000, dur_us = u64("dur_ms") * 1000;
    // The distance half way through (a session lasts seconds; they drift metres).
    const double d = truth_distance_m(n, static_cast<size_t>(peer), start_us + dur_us / 2);
    const double goodput = dur_us > 0 ? static_cast<double>(u64("bytes")) * 8e6 / static_cast<double>(dur_us) : 0.0;
    if (ok) {
      ++s.bulk_complete;
      s.bulk_goodput_bps.add(goodput);
      if (d <= 10000.0) s.bulk_goodput_10km_bps.add(goodput);
      const double raw = static_cast<double>(u64("raw_bps"));
      if (raw > 0) s.bulk_raw_fraction.add(goodput / raw);
    }
    n.bulk_samples.push_back({static_cast<double>(start_us) / 1e6, d, ok ? goodput : 0.0, ok});
    log(n, "bulk", "peer=" + nodes_[static_cast<size_t>(peer)]->spec.name + " distance_m=" + std::to_string(d) +
                       " goodput_bps=" + std::to_string(goodput) + (ok ? "" : " failed"));
  } else if (word == "BULK") {
    ++s.bulk_received;
    s.bulk_data_errors += u64("errors");
  } else if (word == "TEAM") {
    const int peer = node_of_satellite(static_cast<uint32_t>(u64("peer")));
    if (peer < 0 || !rf_->has_orbit(static_cast<size_t>(peer))) return;
    const double gps_s = static_cast<double>(u64("gps_ms")) / 1000.0;
    const double t_s = (jd_of_gps_seconds(gps_s) - rf_->epoch_jd()) * 86400.0;
    if (t_s < 0) return;
    const orbit::StateVector truth = rf_->ecef_state_of(static_cast<size_t>(peer), static_cast<uint64_t>(t_s * 1e6 + 0.5));
    auto cm = [&](const char* k) { return static_cast<double>(std::stoll(f.at(k))) / 100.0; };
    const double dx = cm("x_cm") - truth.r.x, dy = cm("y_cm") - truth.r.y, dz = cm("z_cm") - truth.r.z;
    const double e = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double tol = cm("tol_cm");
    n.team_tol_m = tol;
    ++s.team_predictions;
    s.team_pred_err_m.add(e);
    if (e <= tol) ++s.team_within_tol;
    if (e <= 2 * tol) ++s.team_within_2tol;
    if (f.count("heard_s") != 0 && u64("heard_s") <= 600) {
      ++s.team_contact;
      s.team_contact_err_m.add(e);
      if (e <= tol) ++s.team_contact_within_tol;
      if (e <= 2 * tol) ++s.team_contact_within_2tol;
    }
    n.team_samples.push_back({t_s, static_cast<size_t>(peer), e});
  } else if (word == "SHARE") {
    const double t = static_cast<double>(u64("t_ms")) / 1000.0;
    if (n.first_share_s < 0) n.first_share_s = t;
    n.last_share_s = t;
    ++s.state_broadcasts;
    if (s.state_broadcasts > 1)
      s.state_broadcast_interval_s = (n.last_share_s - n.first_share_s) / static_cast<double>(s.state_broadcasts - 1);
  }
}

void Simulator::write_swarm_plot() const {
  bool any = false;
  double max_d = 0;
  for (const auto& n : nodes_) {
    any = any || !n->bulk_samples.empty() || !n->range_attempts.empty() || !n->team_samples.empty();
    for (const auto& s : n->range_attempts) max_d = std::max(max_d, s.dist_m);
    for (const auto& s : n->bulk_samples) max_d = std::max(max_d, s.dist_m);
  }
  if (!any) return;
  // Fractions of successes in distance bins of `width` (bins with attempts only).
  auto success_by_distance = [](const std::vector<Node::AttemptSample>& a, double width, std::vector<double>& x,
                                std::vector<double>& pct) {
    std::map<long, std::pair<size_t, size_t>> bins;  // bin -> (ok, all)
    for (const Node::AttemptSample& s : a) {
      auto& b = bins[static_cast<long>(std::floor(s.dist_m / width))];
      b.first += s.ok ? 1 : 0;
      ++b.second;
    }
    for (const auto& [bin, c] : bins) {
      x.push_back((static_cast<double>(bin) + 0.5) * width / 1000.0);
      pct.push_back(100.0 * static_cast<double>(c.first) / static_cast<double>(c.second));
    }
  };
  // Against distance: the bulk goodput of each session and the ranging success per bin.
  plot::LinePlot p(scenario_.name + ": S-band against distance", 1200, 220);
  p.set_x_label("distance [km]");
  plot::Panel& gp = p.add_panel("bulk goodput [kb/s] (0: session failed)");
  plot::Panel& rs = p.add_panel("ranging success [%]");
  const std::vector<double> ticks = plot::nice_ticks(0.0, std::max(max_d, 1000.0), 25);
  const double width = ticks.size() > 1 ? (ticks[1] - ticks[0]) : 1000.0;
  for (const auto& np : nodes_) {
    const Node& n = *np;
    if (!n.bulk_samples.empty()) {
      std::vector<Node::BulkSample> b = n.bulk_samples;
      std::sort(b.begin(), b.end(), [](const auto& l, const auto& r) { return l.dist_m < r.dist_m; });
      std::vector<double> x, y;
      for (const auto& s : b) {
        x.push_back(s.dist_m / 1000.0);
        y.push_back(s.goodput_bps / 1000.0);
      }
      gp.add(n.spec.name + " sending", x, y);
    }
    if (!n.range_attempts.empty()) {
      std::vector<double> x, y;
      success_by_distance(n.range_attempts, width, x, y);
      rs.add(n.spec.name + " as master", x, y);
    }
  }
  gp.y_min = 0.0;
  rs.y_min = 0.0;
  rs.y_max = 105.0;
  p.x_min = 0.0;
  const std::string path = opt_.out_dir + "/swarm.png";
  if (!p.write_png(path)) std::fprintf(stderr, "swarmsat-sim: cannot write %s\n", path.c_str());

  // Over time: each prediction of a teammate against its truth, with the tolerance.
  bool team = false;
  for (const auto& n : nodes_) team = team || !n->team_samples.empty();
  if (!team) return;
  const double unit = run_plot_unit();
  plot::LinePlot q = run_plot("team knowledge: each prediction of a teammate against its truth");
  plot::Panel& e = q.add_panel("prediction error [m] (clipped at four times the tolerance)");
  double tol = 0;
  double t_end = 0;
  for (const auto& np : nodes_) {
    const Node& n = *np;
    tol = std::max(tol, n.team_tol_m);
    for (const auto& other : nodes_) {
      std::vector<double> t, y;
      for (const Node::TeamSample& s : n.team_samples) {
        if (s.peer != other->index) continue;
        t.push_back(s.t_s / unit);
        y.push_back(s.err_m);
        t_end = std::max(t_end, s.t_s / unit);
      }
      if (!t.empty()) e.add(n.spec.name + " of " + other->spec.name, t, y);
    }
  }
  if (tol > 0) {
    e.add("tolerance", {0.0, t_end}, {tol, tol}).color = plot::Rgb{0, 0, 0};
    e.add("twice the tolerance", {0.0, t_end}, {2 * tol, 2 * tol}).color = plot::Rgb{128, 128, 128};
  }
  e.y_min = 0.0;
  // Out of crosslink reach a prediction ages by kilometres: the axis stays
  // where the sharing rule works.
  if (tol > 0) e.y_max = 4 * tol;
  const std::string tpath = opt_.out_dir + "/team.png";
  if (!q.write_png(tpath)) std::fprintf(stderr, "swarmsat-sim: cannot write %s\n", tpath.c_str());
}

}  // namespace swarmsat::sim
