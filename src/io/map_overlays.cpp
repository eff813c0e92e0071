// What a map picture draws over its grid (render_map_png, render_map_svg): sight lines, the
// drive, viewpoints, POIs, numbered stops and names placed where they overlap nothing, the
// title, the scale bar and the legend.

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "map_canvas.hpp"
#include "scantour/core/text.hpp"

namespace scantour::io::detail {
namespace {

struct PixelBox {
  double x0, y0, x1, y1;
  bool overlaps(const PixelBox& o) const {
    return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
  }
};

/// The boxes labels must not cover, bucketed by 32-pixel tiles of the map area so that a test
/// looks only at the boxes near it (thousands of POIs stay fast).
class Taken {
 public:
  explicit Taken(const MapLayout& L)
      : L_(L),
        nx_(L.map_width / kTile + 1),
        ny_(L.map_height / kTile + 1),
        tiles_(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_)) {}

  /// Inside the map area and overlapping no box so far.
  bool free_at(const PixelBox& b) const {
    if (b.x0 < 0 || b.y0 < L_.map_top || b.x1 > L_.map_width || b.y1 > L_.map_top + L_.map_height)
      return false;
    bool clear = true;
    visit(b, [&](std::size_t t) {
      for (const int k : tiles_[t])
        if (boxes_[static_cast<std::size_t>(k)].overlaps(b)) clear = false;
    });
    return clear;
  }
  void add(const PixelBox& b) {
    const int k = static_cast<int>(boxes_.size());
    boxes_.push_back(b);
    visit(b, [&](std::size_t t) { tiles_[t].push_back(k); });
  }

 private:
  static constexpr int kTile = 32;
  template <class F>
  void visit(const PixelBox& b, F&& f) const {
    if (b.x1 < 0 || b.x0 > L_.map_width || b.y1 < L_.map_top || b.y0 > L_.map_top + L_.map_height)
      return;  // off the map: no label can meet it
    auto tile = [](double v, int n) {
      return std::clamp(static_cast<int>(std::floor(v / kTile)), 0, n - 1);
    };
    const int i0 = tile(b.x0, nx_), i1 = tile(b.x1, nx_);
    const int j0 = tile(b.y0 - L_.map_top, ny_), j1 = tile(b.y1 - L_.map_top, ny_);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        f(static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
          static_cast<std::size_t>(i));
  }
  const MapLayout& L_;
  int nx_, ny_;
  std::vector<std::vector<int>> tiles_;
  std::vector<PixelBox> boxes_;
};

void set_rgb(cairo_t* c, const Rgb& rgb) {
  cairo_set_source_rgb(c, rgb.r / 255.0, rgb.g / 255.0, rgb.b / 255.0);
}

void draw_triangle(cairo_t* c, double x, double y, double r) {
  cairo_move_to(c, x, y - r);
  cairo_line_to(c, x + r, y + 0.7 * r);
  cairo_line_to(c, x - r, y + 0.7 * r);
  cairo_close_path(c);
  cairo_fill(c);
}

void draw_stop_disc(cairo_t* c, double x, double y, const std::string& label) {
  cairo_new_path(c);  // no line from where the last text ended
  cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
  cairo_arc(c, x, y, 9, 0, 2 * M_PI);
  cairo_fill(c);
  cairo_text_extents_t ext;
  cairo_text_extents(c, safe_text(label).c_str(), &ext);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_move_to(c, x - ext.width / 2 - ext.x_bearing, y - ext.height / 2 - ext.y_bearing);
  cairo_show_text(c, safe_text(label).c_str());
}

void draw_start(cairo_t* c, double x, double y, double yaw) {
  cairo_new_path(c);
  cairo_set_source_rgb(c, 0.1, 0.2, 0.7);
  cairo_arc(c, x, y, 6, 0, 2 * M_PI);
  cairo_fill(c);
  cairo_set_line_width(c, 3);
  cairo_move_to(c, x, y);
  cairo_line_to(c, x + 18 * std::cos(yaw), y - 18 * std::sin(yaw));
  cairo_stroke(c);
}

/// The pixel of a ground position (local frame).
double px(const MapLayout& L, const Vec2d& p) {
  return L.pixel(p).first;
}
double py(const MapLayout& L, const Vec2d& p) {
  return L.pixel(p).second;
}

/// A tile grid's lines, dashed dark grey, under everything else.
void set_grid_style(cairo_t* c) {
  const double dash[] = {10.0, 6.0};
  cairo_set_dash(c, dash, 2, 0);
  cairo_set_source_rgba(c, 0.15, 0.15, 0.15, 0.8);
  cairo_set_line_width(c, 2.0);
}

void draw_grid_lines(cairo_t* c, const MapDrawing& d, const MapLayout& L) {
  if (!d.grid_lines.empty()) {
    set_grid_style(c);
    for (const auto& [a, b] : d.grid_lines) {
      cairo_move_to(c, px(L, a), py(L, a));
      cairo_line_to(c, px(L, b), py(L, b));
    }
    cairo_stroke(c);
    cairo_set_dash(c, nullptr, 0, 0);
  }
  // The notes: dark text on a white box.
  cairo_set_font_size(c, 16);
  for (const auto& [at, text] : d.notes) {
    const std::string t = safe_text(text);
    cairo_text_extents_t ext;
    cairo_text_extents(c, t.c_str(), &ext);
    const double x = px(L, at), y = py(L, at);
    cairo_set_source_rgba(c, 1, 1, 1, 0.85);
    cairo_rectangle(c, x - 3, y + ext.y_bearing - 3, ext.x_advance + 6, ext.height + 6);
    cairo_fill(c);
    cairo_set_source_rgb(c, 0.15, 0.15, 0.15);
    cairo_move_to(c, x, y);
    cairo_show_text(c, t.c_str());
  }
}

/// Whether the line from pixel (x0, y0) to (x1, y1) is drawn for the first time (to a tenth of
/// a pixel): colocated POIs and viewpoints draw one line, so a picture holds at most one sight
/// line per place seen from and POI place (1,000 POIs at one point drew a million).
class LineSet {
 public:
  bool first(double x0, double y0, double x1, double y1) {
    auto q = [](double v) { return static_cast<long long>(std::llround(v * 10.0)); };
    return seen_.insert({q(x0), q(y0), q(x1), q(y1)}).second;
  }

 private:
  std::set<std::array<long long, 4>> seen_;
};

/// Sight lines from the viewpoints to the POIs they see, under the markers.
void draw_view_lines(cairo_t* c, const MapDrawing& d, const MapLayout& L) {
  cairo_set_line_width(c, 1.2);
  LineSet drawn;
  for (const auto& v : d.views) {
    if (v.direct) {
      cairo_set_source_rgba(c, 0.15, 0.35, 0.9, 0.55);
    } else {
      cairo_set_source_rgba(c, 0.95, 0.5, 0.05, 0.75);
    }
    for (int p : v.sees) {
      if (p < 0 || static_cast<std::size_t>(p) >= d.pois.size()) continue;
      if (!drawn.first(px(L, v.position), py(L, v.position), px(L, d.pois[p].position),
                       py(L, d.pois[p].position)))
        continue;
      cairo_move_to(c, px(L, v.position), py(L, v.position));
      cairo_line_to(c, px(L, d.pois[p].position), py(L, d.pois[p].position));
      cairo_stroke(c);
    }
  }
}

/// The drive, segment by segment in its gear.
void draw_drive(cairo_t* c, const MapDrawing& d, const MapLayout& L) {
  cairo_set_line_width(c, 2.5);
  for (std::size_t k = 1; k < d.drive.size(); ++k) {
    const auto& a = d.drive[k - 1];
    const auto& b = d.drive[k];
    if (b.reverse) {
      const double dash[] = {5.0, 4.0};
      cairo_set_dash(c, dash, 2, 0);
      cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
    } else {
      cairo_set_dash(c, nullptr, 0, 0);
      cairo_set_source_rgb(c, 0.45, 0.1, 0.65);
    }
    cairo_move_to(c, px(L, {a.x, a.y}), py(L, {a.x, a.y}));
    cairo_line_to(c, px(L, {b.x, b.y}), py(L, {b.x, b.y}));
    cairo_stroke(c);
  }
  cairo_set_dash(c, nullptr, 0, 0);
}

/// Arrow heads along the drive, pointing the way the vehicle moves (forward or in reverse):
/// one every kSpacing pixels of the drive's length, the first half a spacing from the start;
/// a darker shade of the stretch's colour, wider than the line so that they read at a glance.
void draw_arrows(cairo_t* c, const MapDrawing& d, MapLayout& L) {
  constexpr double kSpacing = 90.0, kLength = 13.0, kHalfWidth = 6.5;
  double next = 0.5 * kSpacing, run = 0.0;
  for (std::size_t k = 1; k < d.drive.size(); ++k) {
    const auto& a = d.drive[k - 1];
    const auto& b = d.drive[k];
    const double ax = px(L, {a.x, a.y}), ay = py(L, {a.x, a.y});
    const double bx = px(L, {b.x, b.y}), by = py(L, {b.x, b.y});
    const double seg = std::hypot(bx - ax, by - ay);
    if (!(seg > 0.0)) continue;
    const double ux = (bx - ax) / seg, uy = (by - ay) / seg;
    for (; next <= run + seg; next += kSpacing) {
      const double t = (next - run) / seg;
      const double x = ax + t * (bx - ax), y = ay + t * (by - ay);
      if (x < 0 || x > L.map_width || y < L.map_top || y > L.map_top + L.map_height) continue;
      if (b.reverse) {
        cairo_set_source_rgb(c, 0.55, 0.02, 0.02);
      } else {
        cairo_set_source_rgb(c, 0.28, 0.02, 0.42);
      }
      cairo_new_path(c);
      cairo_move_to(c, x + ux * kLength / 2, y + uy * kLength / 2);
      cairo_line_to(c, x - ux * kLength / 2 - uy * kHalfWidth,
                    y - uy * kLength / 2 + ux * kHalfWidth);
      cairo_line_to(c, x - ux * kLength / 4, y - uy * kLength / 4);
      cairo_line_to(c, x - ux * kLength / 2 + uy * kHalfWidth,
                    y - uy * kLength / 2 - ux * kHalfWidth);
      cairo_close_path(c);
      cairo_fill(c);
      L.arrows.push_back({x, y, std::atan2(-uy, ux)});
    }
    run += seg;
  }
}

/// The viewpoints but a plan's stops (their numbered discs mark them); pale when faint.
void draw_viewpoints(cairo_t* c, const MapDrawing& d, const MapLayout& L) {
  for (const auto& v : d.views) {
    if (v.at_stop) continue;
    const double alpha = v.faint ? 0.35 : 1.0;
    if (v.direct) {  // a hollow square: a direct viewpoint often sits right under its POI
      cairo_set_source_rgba(c, 0.15, 0.35, 0.9, alpha);
      cairo_set_line_width(c, v.faint ? 1.5 : 2.5);
      cairo_rectangle(c, px(L, v.position) - 8, py(L, v.position) - 8, 16, 16);
      cairo_stroke(c);
    } else {
      cairo_set_source_rgba(c, 0.95, 0.5, 0.05, alpha);
      draw_triangle(c, px(L, v.position), py(L, v.position), 7);
    }
  }
}

/// A POI's disc: green observed (at a stop), teal seen while driving, amber with a dark ring
/// observable but not planned, red not observable.
void draw_poi_disc(cairo_t* c, double x, double y, const MapDrawing::Poi& p) {
  cairo_new_path(c);
  if (!p.observed) {
    cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
  } else if (!p.planned) {
    cairo_set_source_rgb(c, 0.96, 0.68, 0.0);
  } else if (p.seen_driving) {
    cairo_set_source_rgb(c, 0.0, 0.6, 0.65);
  } else {
    cairo_set_source_rgb(c, 0.1, 0.65, 0.2);
  }
  cairo_arc(c, x, y, 6, 0, 2 * M_PI);
  cairo_fill(c);
  if (p.observed && !p.planned) {
    cairo_set_source_rgb(c, 0.35, 0.25, 0.0);
    cairo_set_line_width(c, 1.5);
    cairo_arc(c, x, y, 6, 0, 2 * M_PI);
    cairo_stroke(c);
  }
}

/// The goal of a drive: a dark red ring with a cross, and its heading when given.
void draw_goal(cairo_t* c, double x, double y, std::optional<double> yaw) {
  cairo_new_path(c);
  cairo_set_source_rgb(c, 0.6, 0.05, 0.05);
  cairo_set_line_width(c, 2.5);
  cairo_arc(c, x, y, 8, 0, 2 * M_PI);
  cairo_stroke(c);
  cairo_move_to(c, x - 5, y - 5);
  cairo_line_to(c, x + 5, y + 5);
  cairo_move_to(c, x - 5, y + 5);
  cairo_line_to(c, x + 5, y - 5);
  if (yaw) {
    cairo_move_to(c, x + 8 * std::cos(*yaw), y - 8 * std::sin(*yaw));
    cairo_line_to(c, x + 20 * std::cos(*yaw), y - 20 * std::sin(*yaw));
  }
  cairo_stroke(c);
}

/// Drive-by sight lines under the POI markers, the POIs, the marks and the start (whose marker
/// labels must not cover).
void draw_markers(cairo_t* c, const MapDrawing& d, const MapLayout& L, Taken& taken) {
  cairo_set_source_rgba(c, 0.0, 0.6, 0.65, 0.8);
  cairo_set_line_width(c, 1.2);
  LineSet drawn;
  for (const auto& [from, to] : d.sight_lines) {
    if (!drawn.first(px(L, from), py(L, from), px(L, to), py(L, to))) continue;
    cairo_move_to(c, px(L, from), py(L, from));
    cairo_line_to(c, px(L, to), py(L, to));
    cairo_stroke(c);
    cairo_arc(c, px(L, from), py(L, from), 2.5, 0, 2 * M_PI);
    cairo_fill(c);
  }
  for (const auto& p : d.pois) draw_poi_disc(c, px(L, p.position), py(L, p.position), p);
  cairo_set_line_width(c, 2.5);
  cairo_set_source_rgb(c, 0.1, 0.2, 0.7);
  for (const Vec2d& m : d.marks) {
    cairo_arc(c, px(L, m), py(L, m), 10, 0, 2 * M_PI);
    cairo_stroke(c);
  }
  if (d.start) {
    const Vec2d s(d.start->x, d.start->y);
    draw_start(c, px(L, s), py(L, s), d.start->yaw);
    taken.add({px(L, s) - 7, py(L, s) - 7, px(L, s) + 7, py(L, s) + 7});
  }
  if (d.goal) {
    draw_goal(c, px(L, *d.goal), py(L, *d.goal), d.goal_yaw);
    taken.add({px(L, *d.goal) - 9, py(L, *d.goal) - 9, px(L, *d.goal) + 9, py(L, *d.goal) + 9});
  }
}

/// Stops, numbered in the order they are visited: on the stop where the disc overlaps no
/// other, else moved aside with a leader line, else a dot without its number. Returns the
/// numbers left out.
int place_stops(cairo_t* c, const MapDrawing& d, MapLayout& L, Taken& taken) {
  cairo_set_font_size(c, 12);
  int dropped = 0;
  // Candidate places: on the stop, then rings of 12 around it, nearest first.
  std::vector<std::array<double, 2>> offsets = {{0.0, 0.0}};
  for (const double r : {22.0, 34.0, 46.0, 58.0})
    for (int k = 0; k < 12; ++k)
      offsets.push_back({r * std::cos(k * M_PI / 6), -r * std::sin(k * M_PI / 6)});
  for (std::size_t k = 0; k < d.stops.size(); ++k) {
    const double x = px(L, d.stops[k]), y = py(L, d.stops[k]);
    bool placed = false;
    for (const auto& o : offsets) {
      const PixelBox b{x + o[0] - 10, y + o[1] - 10, x + o[0] + 10, y + o[1] + 10};
      if (!taken.free_at(b)) continue;
      if (o[0] != 0 || o[1] != 0) {
        cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
        cairo_set_line_width(c, 1.2);
        cairo_move_to(c, x, y);
        cairo_line_to(c, x + o[0], y + o[1]);
        cairo_stroke(c);
        cairo_arc(c, x, y, 3, 0, 2 * M_PI);
        cairo_fill(c);
      }
      draw_stop_disc(c, x + o[0], y + o[1], std::to_string(k + 1));
      taken.add(b);
      L.labels.push_back({b.x0, b.y0, b.x1, b.y1});
      placed = true;
      break;
    }
    if (!placed) {
      cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
      cairo_new_path(c);
      cairo_arc(c, x, y, 4, 0, 2 * M_PI);
      cairo_fill(c);
      ++dropped;
    }
  }
  return dropped;
}

/// POI names: beside the marker where they overlap nothing placed, else left out. Returns the
/// names left out.
int place_poi_names(cairo_t* c, const MapDrawing& d, MapLayout& L, Taken& taken) {
  for (const auto& p : d.pois) {
    const double b = 7;  // a disc marker's radius and a pixel
    taken.add({px(L, p.position) - b, py(L, p.position) - b, px(L, p.position) + b,
               py(L, p.position) + b});
  }
  int dropped = 0;
  cairo_set_font_size(c, 13);
  for (const auto& p : d.pois) {
    // Cairo stops drawing at text that is not UTF-8 (a Latin-1 id): every label goes through
    // safe_text.
    const std::string id = safe_text(p.id);
    cairo_text_extents_t ext;
    cairo_text_extents(c, id.c_str(), &ext);
    const double x = px(L, p.position), y = py(L, p.position), w = ext.x_advance,
                 h = -ext.y_bearing;
    // Baseline-left corners: right above, right below, left above, left below, above, below.
    const double cand[][2] = {
        {x + 8, y - 6},      {x + 8, y + 6 + h},      {x - 8 - w, y - 6}, {x - 8 - w, y + 6 + h},
        {x - w / 2, y - 10}, {x - w / 2, y + 10 + h}, {x + 9, y + h / 2}, {x - 9 - w, y + h / 2}};
    bool placed = false;
    for (const auto& q : cand) {
      const PixelBox box{q[0] - 1, q[1] - h - 1, q[0] + w + 1, q[1] + 3};
      if (!taken.free_at(box)) continue;
      if (p.observed && !p.planned) {
        cairo_set_source_rgb(c, 0.5, 0.35, 0.0);
      } else if (p.observed) {
        cairo_set_source_rgb(c, 0.05, 0.45, 0.12);
      } else {
        cairo_set_source_rgb(c, 0.75, 0.05, 0.05);
      }
      // A white halo keeps the name readable over dark cells.
      cairo_move_to(c, q[0], q[1]);
      cairo_text_path(c, id.c_str());
      cairo_pattern_t* ink = cairo_get_source(c);
      cairo_pattern_reference(ink);
      cairo_set_source_rgb(c, 1, 1, 1);
      cairo_set_line_width(c, 3);
      cairo_stroke_preserve(c);
      cairo_set_source(c, ink);
      cairo_pattern_destroy(ink);
      cairo_fill(c);
      taken.add(box);
      L.labels.push_back({box.x0, box.y0, box.x1, box.y1});
      placed = true;
      break;
    }
    if (!placed) ++dropped;
  }
  return dropped;
}

void draw_title(cairo_t* c, const MapDrawing& d) {
  cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
  if (d.title.empty()) return;
  cairo_set_font_size(c, 15);
  cairo_move_to(c, 8, 19);
  cairo_show_text(c, safe_text(d.title).c_str());
  if (!d.subtitle.empty()) {
    cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(c, 13);
    cairo_move_to(c, 8, 39);
    cairo_show_text(c, safe_text(d.subtitle).c_str());
  }
}

/// The scale bar: in the legend band, else over the map's lower left corner.
void draw_scale_bar(cairo_t* c, const MapDrawing& d, const Canvas& cv) {
  const MapLayout& L = cv.layout;
  const double sx = d.legend ? cv.scale_x : 10.0;
  const double sy = d.legend ? cv.scale_y + 5 : L.map_top + L.map_height - 10.0;
  cairo_set_line_width(c, 3);
  cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
  cairo_move_to(c, sx, sy);
  cairo_line_to(c, sx + L.scale_bar_px, sy);
  cairo_move_to(c, sx, sy - 5);
  cairo_line_to(c, sx, sy + 1.5);
  cairo_move_to(c, sx + L.scale_bar_px, sy - 5);
  cairo_line_to(c, sx + L.scale_bar_px, sy + 1.5);
  cairo_stroke(c);
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, 12);
  cairo_move_to(c, sx + L.scale_bar_px + 6, sy + 1);
  cairo_show_text(c, metres(L.scale_bar_m).c_str());
}

/// A legend item's symbol, its left end at x, centred on row y.
void draw_legend_symbol(cairo_t* c, const LegendItem& it) {
  const double x = it.x, y = it.y, cx = x + 9;
  switch (it.symbol) {
    case Symbol::kSwatch:
      set_rgb(c, it.rgb);
      cairo_rectangle(c, x + 1, y - 7, 16, 14);
      cairo_fill_preserve(c);
      cairo_set_source_rgb(c, 0.35, 0.35, 0.35);
      cairo_set_line_width(c, 1);
      cairo_stroke(c);
      break;
    case Symbol::kPoi:
    case Symbol::kPoiDriving:
    case Symbol::kPoiUnobserved:
    case Symbol::kPoiNotPlanned: {
      MapDrawing::Poi p;
      p.observed = it.symbol != Symbol::kPoiUnobserved;
      p.seen_driving = it.symbol == Symbol::kPoiDriving;
      p.planned = it.symbol != Symbol::kPoiNotPlanned;
      draw_poi_disc(c, cx, y, p);
      break;
    }
    case Symbol::kGoal:
      draw_goal(c, cx, y, std::nullopt);
      break;
    case Symbol::kDirect:
      cairo_set_source_rgb(c, 0.15, 0.35, 0.9);
      cairo_set_line_width(c, 2.5);
      cairo_rectangle(c, cx - 6, y - 6, 12, 12);
      cairo_stroke(c);
      break;
    case Symbol::kIndirect:
      cairo_set_source_rgb(c, 0.95, 0.5, 0.05);
      draw_triangle(c, cx, y, 7);
      break;
    case Symbol::kStop:
      cairo_set_font_size(c, 12);
      cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
      draw_stop_disc(c, cx, y, "1");
      cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
      break;
    case Symbol::kStart:
      draw_start(c, x + 4, y, 0.0);
      break;
    case Symbol::kForward:
    case Symbol::kReverse:
      cairo_set_line_width(c, 2.5);
      if (it.symbol == Symbol::kReverse) {
        const double dash[] = {5.0, 4.0};
        cairo_set_dash(c, dash, 2, 0);
        cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
      } else {
        cairo_set_source_rgb(c, 0.45, 0.1, 0.65);
      }
      cairo_move_to(c, x, y);
      cairo_line_to(c, x + 18, y);
      cairo_stroke(c);
      cairo_set_dash(c, nullptr, 0, 0);
      break;
    case Symbol::kMark:
      cairo_set_source_rgb(c, 0.1, 0.2, 0.7);
      cairo_set_line_width(c, 2.5);
      cairo_arc(c, cx, y, 7, 0, 2 * M_PI);
      cairo_stroke(c);
      break;
    case Symbol::kGrid:
      set_grid_style(c);
      cairo_move_to(c, x, y);
      cairo_line_to(c, x + 18, y);
      cairo_stroke(c);
      cairo_set_dash(c, nullptr, 0, 0);
      break;
  }
}

/// The legend band: a rule over it, then each item's symbol and label.
void draw_legend(cairo_t* c, const Canvas& cv) {
  const MapLayout& L = cv.layout;
  cairo_set_source_rgb(c, 0.5, 0.5, 0.5);
  cairo_set_line_width(c, 1);
  cairo_move_to(c, 0, L.legend_top + 0.5);
  cairo_line_to(c, L.width, L.legend_top + 0.5);
  cairo_stroke(c);
  for (const auto& it : cv.legend) {
    cairo_new_path(c);  // no line from where the last label ended
    draw_legend_symbol(c, it);
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    cairo_set_font_size(c, 12);
    cairo_move_to(c, it.x + 24, it.y + 4.5);
    cairo_show_text(c, safe_text(it.label).c_str());
  }
}

}  // namespace

void draw_overlays(cairo_t* c, const MapDrawing& d, Canvas& cv) {
  MapLayout& L = cv.layout;
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_save(c);
  cairo_rectangle(c, 0, L.map_top, L.map_width, L.map_height);
  cairo_clip(c);
  draw_grid_lines(c, d, L);
  draw_view_lines(c, d, L);
  draw_drive(c, d, L);
  draw_arrows(c, d, L);
  draw_viewpoints(c, d, L);
  // What labels must not cover: the POIs' and the start's markers, then every placed label.
  Taken taken(L);
  draw_markers(c, d, L, taken);
  const int dropped = place_stops(c, d, L, taken);
  L.labels_dropped = dropped + place_poi_names(c, d, L, taken);
  cairo_restore(c);

  draw_title(c, d);
  draw_scale_bar(c, d, cv);
  if (d.legend) draw_legend(c, cv);
}

}  // namespace scantour::io::detail
