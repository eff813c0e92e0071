#include "scantour/io/plots.hpp"

#include <cairo.h>

#include <algorithm>
#include <cstdio>
#include <limits>

#include "cairo_png.hpp"

namespace scantour::io {

namespace {

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

Result<std::string> tour_cost_histogram_png(const std::vector<double>& costs, double ours,
                                            double paper, const std::string& title) {
  if (costs.empty()) return Status::Invalid("tour cost histogram: there are no costs to draw");
  const int w = 700, h = 360, left = 50, bottom = 40, top = 30;
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  cairo_t* c = cairo_create(s);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  double lo = *std::min_element(costs.begin(), costs.end()),
         hi = *std::max_element(costs.begin(), costs.end());
  hi = std::max(hi, std::max(ours, paper));
  if (hi - lo < 1e-9) hi = lo + 1;
  const int bins = 60;
  std::vector<int> count(bins, 0);
  for (double v : costs) ++count[std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins))];
  const int peak = std::max(1, *std::max_element(count.begin(), count.end()));
  const double bw = static_cast<double>(w - left - 20) / bins;
  cairo_set_source_rgb(c, 0.55, 0.6, 0.7);
  for (int b = 0; b < bins; ++b) {
    const double bh =
        static_cast<double>(h - bottom - top) * count[static_cast<std::size_t>(b)] / peak;
    cairo_rectangle(c, left + b * bw, h - bottom - bh, bw - 1, bh);
  }
  cairo_fill(c);
  auto x_of = [&](double v) { return left + (v - lo) / (hi - lo) * (w - left - 20); };
  cairo_set_line_width(c, 2);
  cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
  cairo_move_to(c, x_of(ours), top);
  cairo_line_to(c, x_of(ours), h - bottom);
  cairo_stroke(c);
  cairo_set_source_rgb(c, 0.1, 0.3, 0.9);
  cairo_move_to(c, x_of(paper), top);
  cairo_line_to(c, x_of(paper), h - bottom);
  cairo_stroke(c);
  cairo_set_source_rgb(c, 0, 0, 0);
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, 13);
  cairo_move_to(c, 10, 18);
  cairo_show_text(c, title.c_str());
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f", lo);
  cairo_move_to(c, left, h - 20);
  cairo_show_text(c, buf);
  std::snprintf(buf, sizeof buf, "%.1f", hi);
  cairo_move_to(c, w - 70, h - 20);
  cairo_show_text(c, buf);
  cairo_move_to(c, w / 2 - 120, h - 8);
  cairo_show_text(c, "tour cost (red: ours, blue: paper's method)");
  auto png = detail::encode_png(s);
  cairo_destroy(c);
  cairo_surface_destroy(s);
  return png;
}

Result<std::string> stacked_lines_png(const std::string& title,
                                      const std::vector<std::string>& ylabels,
                                      const std::vector<std::vector<PlotLine>>& panels,
                                      double marker_x, const std::string& xlabel) {
  if (ylabels.size() != panels.size())
    return Status::Invalid("line plot '" + title + "': " + std::to_string(panels.size()) +
                           " panels but " + std::to_string(ylabels.size()) + " y labels");
  for (const auto& p : panels)
    for (const auto& l : p)
      if (l.x.size() != l.y.size())
        return Status::Invalid("line plot '" + title + "': line '" + l.label + "' has " +
                               std::to_string(l.x.size()) + " x values but " +
                               std::to_string(l.y.size()) + " y values");
  const int W = 900, ph = 230, top = 30, gap = 40, left = 80, right = 20;
  const int H = top + static_cast<int>(panels.size()) * (ph + gap) + 30;
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  cairo_t* c = cairo_create(s);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, 14);
  cairo_set_source_rgb(c, 0, 0, 0);
  cairo_move_to(c, 10, 20);
  cairo_show_text(c, title.c_str());
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  for (const auto& p : panels)
    for (const auto& l : p)
      for (double x : l.x) xmin = std::min(xmin, x), xmax = std::max(xmax, x);
  if (!(xmax > xmin)) xmax = xmin + 1;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const double y0 = top + static_cast<double>(k) * (ph + gap) + 10;
    double ymax = 0.0;
    for (const auto& l : panels[k])
      for (double y : l.y) ymax = std::max(ymax, y);
    if (!(ymax > 0)) ymax = 1;
    ymax *= 1.05;
    auto X = [&](double x) { return left + (x - xmin) / (xmax - xmin) * (W - left - right); };
    auto Y = [&](double y) { return y0 + ph - y / ymax * ph; };
    cairo_set_source_rgb(c, 0, 0, 0);
    cairo_set_line_width(c, 1);
    cairo_rectangle(c, left, y0, W - left - right, ph);
    cairo_stroke(c);
    cairo_set_font_size(c, 11);
    for (int t = 0; t <= 4; ++t) {
      const double yv = ymax * t / 4.0;
      cairo_move_to(c, 5, Y(yv) + 4);
      cairo_show_text(c, fmt(yv, ymax < 1 ? 3 : 1).c_str());
      const double xv = xmin + (xmax - xmin) * t / 4.0;
      cairo_move_to(c, X(xv) - 15, y0 + ph + 14);
      cairo_show_text(c, fmt(xv, 0).c_str());
    }
    cairo_save(c);
    cairo_move_to(c, left + 8, y0 + 16);
    cairo_set_font_size(c, 12);
    cairo_show_text(c, ylabels[k].c_str());
    cairo_restore(c);
    if (marker_x > xmin && marker_x < xmax) {
      cairo_set_source_rgb(c, 0.6, 0.6, 0.6);
      const double d[] = {3, 3};
      cairo_set_dash(c, d, 2, 0);
      cairo_move_to(c, X(marker_x), y0);
      cairo_line_to(c, X(marker_x), y0 + ph);
      cairo_stroke(c);
      cairo_set_dash(c, nullptr, 0, 0);
    }
    int legend = 0;
    for (const auto& l : panels[k]) {
      cairo_set_source_rgb(c, l.r, l.g, l.b);
      cairo_set_line_width(c, 1.5);
      if (l.dashed) {
        const double d[] = {6, 3};
        cairo_set_dash(c, d, 2, 0);
      }
      for (std::size_t i = 0; i < l.x.size(); ++i) {
        if (i == 0)
          cairo_move_to(c, X(l.x[i]), Y(l.y[i]));
        else
          cairo_line_to(c, X(l.x[i]), Y(l.y[i]));
      }
      cairo_stroke(c);
      cairo_set_dash(c, nullptr, 0, 0);
      if (k == 0) {
        const double lx = W - right - 230, ly = y0 + 16 + 15 * legend++;
        cairo_move_to(c, lx, ly - 4);
        cairo_line_to(c, lx + 20, ly - 4);
        cairo_stroke(c);
        cairo_move_to(c, lx + 25, ly);
        cairo_set_font_size(c, 11);
        cairo_show_text(c, l.label.c_str());
      }
    }
  }
  cairo_set_source_rgb(c, 0, 0, 0);
  cairo_set_font_size(c, 12);
  cairo_move_to(c, W / 2.0 - 20, H - 8);
  cairo_show_text(c, xlabel.c_str());
  auto png = detail::encode_png(s);
  cairo_destroy(c);
  cairo_surface_destroy(s);
  return png;
}

Result<std::string> grid_map_png(const GridMapPicture& p) {
  if (!p.map) return Status::Invalid("map picture '" + p.title + "': no map given");
  const Grid2D<double>& map = *p.map;
  const GridGeometry& g = map.geometry();
  if (g.width < 1 || g.height < 1)
    return Status::Invalid("map picture '" + p.title + "': the grid is empty");
  if (p.selected.size() != p.landmarks.size())
    return Status::Invalid("map picture '" + p.title + "': " + std::to_string(p.landmarks.size()) +
                           " landmarks but " + std::to_string(p.selected.size()) +
                           " selection flags");
  const double x0 = g.x0 - 3, y0 = g.y0 - 3, x1 = g.x0 + g.width * g.resolution + 3,
               y1 = g.y0 + g.height * g.resolution + 3;
  const double scale = 12.0;
  const int W = static_cast<int>((x1 - x0) * scale), H = static_cast<int>((y1 - y0) * scale) + 24;
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  cairo_t* c = cairo_create(s);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  auto X = [&](double x) { return (x - x0) * scale; };
  auto Y = [&](double y) { return 24 + (y1 - y) * scale; };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : map.data()) lo = std::min(lo, v), hi = std::max(hi, v);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const double t = hi > lo ? (map(i, j) - lo) / (hi - lo) : 0.0;
      cairo_set_source_rgb(c, 0.15 + 0.8 * t, 0.15 + 0.8 * t, 0.2 + 0.75 * t);
      const double cx = g.x0 + i * g.resolution, cy = g.y0 + (j + 1) * g.resolution;
      cairo_rectangle(c, X(cx), Y(cy), g.resolution * scale + 0.5, g.resolution * scale + 0.5);
      cairo_fill(c);
    }
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, 13);
  cairo_set_source_rgb(c, 0, 0, 0);
  cairo_move_to(c, 8, 17);
  cairo_show_text(c, p.title.c_str());
  if (p.overlay) {
    cairo_set_source_rgb(c, 0.3, 0.7, 1.0);
    cairo_set_line_width(c, 1);
    for (std::size_t k = 0; k < p.trajectory.size(); ++k) {
      const Vec2d& q = p.trajectory[k];
      if (k == 0)
        cairo_move_to(c, X(q.x()), Y(q.y()));
      else
        cairo_line_to(c, X(q.x()), Y(q.y()));
    }
    cairo_stroke(c);
    for (std::size_t k = 0; k < p.landmarks.size(); ++k) {
      if (p.selected[k])
        cairo_set_source_rgb(c, 0.9, 0.1, 0.1);
      else
        cairo_set_source_rgb(c, 1.0, 0.85, 0.1);
      const Vec2d& m = p.landmarks[k];
      cairo_rectangle(c, X(m.x()) - 3, Y(m.y()) - 3, 6, 6);
      cairo_fill(c);
    }
    if (!p.tour.empty()) {
      cairo_set_source_rgb(c, 0.9, 0.1, 0.1);
      cairo_set_line_width(c, 1.5);
      const double d[] = {5, 3};
      cairo_set_dash(c, d, 2, 0);
      for (std::size_t k = 0; k < p.tour.size(); ++k) {
        const Vec2d& q = p.tour[k];
        if (k == 0)
          cairo_move_to(c, X(q.x()), Y(q.y()));
        else
          cairo_line_to(c, X(q.x()), Y(q.y()));
      }
      cairo_stroke(c);
      cairo_set_dash(c, nullptr, 0, 0);
    }
    cairo_set_source_rgb(c, 0.1, 0.8, 0.2);
    for (const Vec2d& q : p.positions) {
      cairo_rectangle(c, X(q.x()) - 4, Y(q.y()) - 4, 8, 8);
      cairo_fill(c);
    }
    cairo_set_source_rgb(c, 1, 1, 1);
    cairo_arc(c, X(p.start.x()), Y(p.start.y()), 5, 0, 6.2832);
    cairo_fill(c);
  }
  auto png = detail::encode_png(s);
  cairo_destroy(c);
  cairo_surface_destroy(s);
  return png;
}

}  // namespace scantour::io
