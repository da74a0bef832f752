#include "port_host/sim/plot/line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "port_host/sim/plot/font5x7.hpp"

namespace swarmsat::sim::plot {
namespace {

constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kGrid{225, 225, 225};
constexpr Rgb kLegendBorder{160, 160, 160};
constexpr Rgb kWhite{255, 255, 255};

constexpr int kMarginLeft = 80;
constexpr int kMarginRight = 20;
constexpr int kPanelGap = 22;  // room for the panel's label above it
constexpr int kBottom = 40;    // x tick labels and the x label

struct Rect {
  int x0, y0, x1, y1;  // inclusive
  bool contains(int x, int y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
};

// Makes a usable axis range: a default when empty, widened when flat.
Range finish(Range r, double pad_fraction) {
  if (!r.valid()) return {0, 1};
  if (r.hi - r.lo <= 0) {
    const double d = r.lo == 0 ? 1.0 : std::fabs(r.lo) * 0.05;
    return {r.lo - d, r.hi + d};
  }
  const double pad = (r.hi - r.lo) * pad_fraction;
  return {r.lo - pad, r.hi + pad};
}

void pen(Image& img, const Rect& clip, int x, int y, int w, Rgb c) {
  const int off = (w - 1) / 2;
  for (int dy = 0; dy < w; ++dy)
    for (int dx = 0; dx < w; ++dx)
      if (clip.contains(x - off + dx, y - off + dy)) img.set(x - off + dx, y - off + dy, c);
}

// Liang-Barsky: clips the segment to the rectangle; false when outside.
bool clip_segment(double& xa, double& ya, double& xb, double& yb, const Rect& r) {
  double t0 = 0, t1 = 1;
  const double dx = xb - xa, dy = yb - ya;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {xa - r.x0, r.x1 - xa, ya - r.y0, r.y1 - ya};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const double x0 = xa + t0 * dx, y0 = ya + t0 * dy;
  xb = xa + t1 * dx;
  yb = ya + t1 * dy;
  xa = x0;
  ya = y0;
  return true;
}

void line(Image& img, const Rect& clip, double xa, double ya, double xb, double yb, int w, Rgb c) {
  if (!std::isfinite(xa) || !std::isfinite(ya) || !std::isfinite(xb) || !std::isfinite(yb)) return;
  if (!clip_segment(xa, ya, xb, yb, clip)) return;
  int x0 = static_cast<int>(std::lround(xa)), y0 = static_cast<int>(std::lround(ya));
  const int x1 = static_cast<int>(std::lround(xb)), y1 = static_cast<int>(std::lround(yb));
  // Bresenham.
  const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
  const int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    pen(img, clip, x0, y0, w, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

void hline(Image& img, int x0, int x1, int y, Rgb c) { img.fill_rect(x0, y, x1, y, c); }
void vline(Image& img, int x, int y0, int y1, Rgb c) { img.fill_rect(x, y0, x, y1, c); }

}  // namespace

Series& Panel::add(std::string label, std::vector<double> x, std::vector<double> y, bool step) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.step = step;
  series.push_back(std::move(s));
  return series.back();
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1) {
    const double v = k * step;
    out.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  }
  return out;
}

std::string tick_label(double value, double step) {
  int decimals = 0;
  if (step > 0 && std::isfinite(step)) decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  decimals = std::min(decimals, 6);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

Rgb palette(size_t i) {
  static const Rgb colors[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
                               {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return colors[i % (sizeof colors / sizeof colors[0])];
}

LinePlot::LinePlot(std::string title, int width, int panel_height)
    : title_(std::move(title)), width_(std::max(200, width)), panel_height_(std::max(40, panel_height)) {}

Panel& LinePlot::add_panel(std::string y_label) {
  panels_.push_back(Panel{});
  panels_.back().y_label = std::move(y_label);
  return panels_.back();
}

Image LinePlot::render() const {
  const int n = std::max<int>(1, static_cast<int>(panels_.size()));
  const int title_h = title_.empty() ? 8 : 34;
  const int height = title_h + n * (kPanelGap + panel_height_) + kBottom;
  Image img(width_, height, kWhite);

  if (!title_.empty()) draw_text(img, (width_ - text_width(title_, 2)) / 2, 10, title_, kBlack, 2);

  // The shared x range.
  Range xr;
  for (const Panel& p : panels_)
    for (const Series& s : p.series)
      for (double v : s.x) xr.add(v);
  if (x_min) xr.lo = *x_min;
  if (x_max) xr.hi = *x_max;
  xr = finish(xr, 0.0);
  const std::vector<double> xt = nice_ticks(xr.lo, xr.hi, 8);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;

  const int x0 = kMarginLeft, x1 = width_ - kMarginRight;
  auto px = [&](double x) { return x0 + (x - xr.lo) / (xr.hi - xr.lo) * (x1 - x0); };

  for (int k = 0; k < n; ++k) {
    const int top = title_h + k * (kPanelGap + panel_height_) + kPanelGap;
    const Rect r{x0, top, x1, top + panel_height_};
    const Panel* p = k < static_cast<int>(panels_.size()) ? &panels_[static_cast<size_t>(k)] : nullptr;

    Range yr;
    if (p) {
      for (const Series& s : p->series)
        for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) yr.add(s.y[i]);
      for (const auto& t : p->y_ticks) yr.add(t.first);
    }
    yr = finish(yr, 0.05);
    if (p && p->y_min) yr.lo = *p->y_min;
    if (p && p->y_max) yr.hi = *p->y_max;
    if (!(yr.hi > yr.lo)) yr.hi = yr.lo + 1;
    auto py = [&](double y) { return r.y1 - (y - yr.lo) / (yr.hi - yr.lo) * (r.y1 - r.y0); };

    // Grid and tick labels.
    std::vector<std::pair<double, std::string>> yt;
    if (p && !p->y_ticks.empty()) yt = p->y_ticks;
    else {
      const std::vector<double> v = nice_ticks(yr.lo, yr.hi, 5);
      const double step = v.size() > 1 ? v[1] - v[0] : 1.0;
      for (double t : v) yt.emplace_back(t, tick_label(t, step));
    }
    for (const auto& [v, label] : yt) {
      const int y = static_cast<int>(std::lround(py(v)));
      if (y < r.y0 || y > r.y1) continue;
      hline(img, r.x0, r.x1, y, kGrid);
      hline(img, r.x0 - 4, r.x0, y, kBlack);
      draw_text(img, r.x0 - 7 - text_width(label), y - 3, label, kBlack);
    }
    for (double v : xt) {
      const int x = static_cast<int>(std::lround(px(v)));
      if (x < r.x0 || x > r.x1) continue;
      vline(img, x, r.y0, r.y1, kGrid);
      vline(img, x, r.y1, r.y1 + 3, kBlack);
      if (k == n - 1) {
        const std::string label = tick_label(v, xstep);
        draw_text(img, x - text_width(label) / 2, r.y1 + 7, label, kBlack);
      }
    }
    if (p) draw_text(img, r.x0, top - 12, p->y_label, kBlack);

    // The series, clipped to the inside of the frame.
    const Rect inside{r.x0 + 1, r.y0 + 1, r.x1 - 1, r.y1 - 1};
    if (p) {
      for (size_t si = 0; si < p->series.size(); ++si) {
        const Series& s = p->series[si];
        const Rgb c = s.color.value_or(palette(si));
        const size_t m = std::min(s.x.size(), s.y.size());
        for (size_t i = 0; i + 1 < m; ++i) {
          const double xa = px(s.x[i]), ya = py(s.y[i]), xb = px(s.x[i + 1]), yb = py(s.y[i + 1]);
          if (s.step) {
            line(img, inside, xa, ya, xb, ya, line_width, c);
            line(img, inside, xb, ya, xb, yb, line_width, c);
          } else {
            line(img, inside, xa, ya, xb, yb, line_width, c);
          }
        }
        if (m == 1) line(img, inside, px(s.x[0]), py(s.y[0]), px(s.x[0]), py(s.y[0]), line_width + 2, c);
      }
    }

    // The frame.
    hline(img, r.x0, r.x1, r.y0, kBlack);
    hline(img, r.x0, r.x1, r.y1, kBlack);
    vline(img, r.x0, r.y0, r.y1, kBlack);
    vline(img, r.x1, r.y0, r.y1, kBlack);

    // The legend, top right inside the frame.
    if (p && !p->series.empty()) {
      int label_w = 0;
      for (const Series& s : p->series) label_w = std::max(label_w, text_width(s.label));
      const int row_h = 11;
      const int box_w = label_w + 30, box_h = static_cast<int>(p->series.size()) * row_h + 6;
      const int bx1 = r.x1 - 6, bx0 = bx1 - box_w, by0 = r.y0 + 6, by1 = by0 + box_h;
      img.fill_rect(bx0, by0, bx1, by1, kWhite);
      hline(img, bx0, bx1, by0, kLegendBorder);
      hline(img, bx0, bx1, by1, kLegendBorder);
      vline(img, bx0, by0, by1, kLegendBorder);
      vline(img, bx1, by0, by1, kLegendBorder);
      for (size_t si = 0; si < p->series.size(); ++si) {
        const Series& s = p->series[si];
        const int y = by0 + 4 + static_cast<int>(si) * row_h;
        img.fill_rect(bx0 + 5, y + 2, bx0 + 19, y + 4, s.color.value_or(palette(si)));
        draw_text(img, bx0 + 24, y, s.label, kBlack);
      }
    }
  }

  if (!x_label_.empty())
    draw_text(img, x0 + (x1 - x0 - text_width(x_label_)) / 2, height - 14, x_label_, kBlack);
  return img;
}

bool LinePlot::write_png(const std::string& path) const { return plot::write_png(path, render()); }

}  // namespace swarmsat::sim::plot
