#include "scantour/io/plots.hpp"

#include <cairo.h>

#include <algorithm>
#include <cstdio>

#include "cairo_png.hpp"

namespace scantour::io {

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

}  // namespace scantour::io
