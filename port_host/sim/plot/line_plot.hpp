// Line plots for swarmsat-sim's summaries: several time series on stacked
// panels that share the x axis (e.g. battery voltage per satellite on one
// panel, mode per satellite as a step plot on the next), with tick labels in
// the built-in 5×7 font, a title, and a legend per panel.
//
//   plot::LinePlot p("vr3x-heartbeat: power");
//   p.set_x_label("time [h]");
//   auto& v = p.add_panel("battery [V]");
//   v.add("littlefoot", t_h, vbat);
//   auto& m = p.add_panel("mode");
//   m.add("littlefoot", t_h, mode, /*step=*/true);
//   m.y_ticks = {{0, "boot"}, {1, "safe"}, {2, "nominal"}};
//   p.write_png("out/x/power.png");
//
// Axes: the x range covers every series (or x_min/x_max); each panel's y
// range covers its series with 5 % padding (or y_min/y_max). Ticks are
// "nice" steps of 1, 2 or 5 × 10^k, about five per axis; custom y ticks
// replace the automatic ones (categorical values such as modes). Non-finite
// points break a line.
#pragma once
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "port_host/sim/plot/png_writer.hpp"

namespace swarmsat::sim::plot {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::optional<Rgb> color;  // unset: the palette, in order of the panel's series
  bool step = false;         // hold each value until the next x (a step plot)
};

struct Panel {
  std::string y_label;  // written above the panel's frame
  std::deque<Series> series;  // a deque: add() must not move earlier series
  std::optional<double> y_min, y_max;
  std::vector<std::pair<double, std::string>> y_ticks;  // empty: automatic

  Series& add(std::string label, std::vector<double> x, std::vector<double> y, bool step = false);
};

// "Nice" tick positions covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);
// A tick label with the decimals the step needs ("0.25", "7.5", "3600").
std::string tick_label(double value, double step);
// The default series colours.
Rgb palette(size_t i);

class LinePlot {
 public:
  explicit LinePlot(std::string title = "", int width = 1000, int panel_height = 200);

  void set_title(std::string t) { title_ = std::move(t); }
  void set_x_label(std::string l) { x_label_ = std::move(l); }
  // The reference stays valid as more panels are added.
  Panel& add_panel(std::string y_label);
  std::deque<Panel>& panels() { return panels_; }

  std::optional<double> x_min, x_max;
  int line_width = 2;  // pixels

  Image render() const;
  bool write_png(const std::string& path) const;

 private:
  std::string title_, x_label_;
  int width_, panel_height_;
  std::deque<Panel> panels_;  // a deque: add_panel() must not move earlier panels
};

}  // namespace swarmsat::sim::plot
