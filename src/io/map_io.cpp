#include "scantour/io/map_io.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "../io/cairo_png.hpp"
#include "scantour/core/text.hpp"
#include "scantour/io/files.hpp"

namespace scantour::io {

std::string encode_pgm(const GridGeometry& geo, const std::vector<CellClass>& cells) {
  std::string s = "P5\n# scantour navigability: free 254, obstacle 0, unknown 205\n" +
                  std::to_string(geo.width) + " " + std::to_string(geo.height) + "\n255\n";
  const std::size_t head = s.size();
  s.resize(head + geo.size());
  for (int row = 0; row < geo.height; ++row) {
    const int j = geo.height - 1 - row;  // top row first
    for (int i = 0; i < geo.width; ++i) {
      const CellClass c = cells[geo.index(i, j)];
      const unsigned char v = c == CellClass::kUnknown ? 205 : c == CellClass::kObstacle ? 0 : 254;
      s[head + static_cast<std::size_t>(row) * geo.width + i] = static_cast<char>(v);
    }
  }
  return s;
}

std::string encode_map_yaml(const std::string& image, const GridGeometry& geo,
                            const Vec3d& origin) {
  std::ostringstream o;
  o << "image: " << image << "\n"
    << "resolution: " << format_double(geo.resolution) << "\n"
    << "origin: [" << format_double(origin.x() + geo.x0) << ", "
    << format_double(origin.y() + geo.y0) << ", 0.0]\n"
    << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return o.str();
}

double scale_bar_length(double width_m) {
  const double target = std::max(width_m, 1e-6) / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  double best = p;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (std::abs(std::log(m * p / target)) < std::abs(std::log(best / target))) best = m * p;
  }
  return best;
}

namespace {

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

struct Rgb {
  double r, g, b;
};

/// What a cell is drawn as: its class, split by reachability when the drawing knows it.
enum class Shade : int {
  kUnknown,
  kObstacle,
  kFree,         ///< no reachability given: free, too tight to stand on in every heading
  kStandable,    ///< no reachability given
  kReachStand,   ///< reachable from the start, room to stop in any heading
  kReachPass,    ///< reachable, the vehicle can only pass
  kUnreachable,  ///< free or standable, but not in the start's component
  kCount
};

constexpr Rgb kShadeRgb[] = {
    {190, 190, 190}, {64, 64, 64},    {222, 222, 222}, {255, 255, 255},
    {255, 255, 255}, {190, 218, 244}, {238, 221, 190},
};
const char* const kShadeLabel[] = {"unknown (no ground seen)",          "obstacle",
                                   "free, too tight to stop",           "free, room to stop",
                                   "reachable, room to stop",           "reachable, pass only",
                                   "free, not reachable from the start"};

Shade shade_of(const MapDrawing& d, std::size_t k) {
  const CellClass c = d.cells[k];
  if (c == CellClass::kUnknown) return Shade::kUnknown;
  if (c == CellClass::kObstacle) return Shade::kObstacle;
  if (d.reachable.empty()) return c == CellClass::kStandable ? Shade::kStandable : Shade::kFree;
  if (!d.reachable[k]) return Shade::kUnreachable;
  return c == CellClass::kStandable ? Shade::kReachStand : Shade::kReachPass;
}

std::string metres(double m) {
  std::ostringstream o;
  o << m << " m";
  return o.str();
}

enum class Symbol {
  kSwatch,
  kPoi,
  kPoiDriving,
  kPoiUnobserved,
  kDirect,
  kIndirect,
  kStop,
  kStart,
  kForward,
  kReverse,
  kMark
};

struct LegendItem {
  Symbol symbol;
  Rgb rgb;  ///< swatches
  std::string label;
  double x = 0, y = 0;  ///< placed: left end of the symbol, baseline row centre
};

struct Canvas {
  MapLayout layout;
  double title_px = 0.0;
  std::vector<LegendItem> legend;
  double scale_x = 0, scale_y = 0;  ///< where the scale bar starts
};

constexpr int kMinWidth = 560;
constexpr double kRowPx = 22.0;

/// Fixes the layout: the view, the picture's size, the legend's items and rows.
Status plan_canvas(const MapDrawing& d, Canvas& cv) {
  const GridGeometry& g = d.geo;
  if (g.width <= 0 || g.height <= 0 || d.cells.size() != g.size())
    return Status::Invalid("map picture: the grid is empty or does not match its cells");
  if (!d.reachable.empty() && d.reachable.size() != g.size())
    return Status::Invalid("map picture: the reachable flags do not match the grid");
  if (!(d.pixels_per_metre > 0.0) || !std::isfinite(d.pixels_per_metre))
    return Status::Invalid("map picture: pixels_per_metre must be > 0");
  MapLayout& L = cv.layout;
  const Rect whole{{g.x0, g.y0}, {g.x0 + g.width * g.resolution, g.y0 + g.height * g.resolution}};
  L.view = whole;
  if (d.view) {
    Rect v{d.view->min.cwiseMax(whole.min), d.view->max.cwiseMin(whole.max)};
    if (v.width() > g.resolution && v.height() > g.resolution) L.view = v;
  }
  const bool bands = d.legend || !d.title.empty();
  double ppm = d.pixels_per_metre;
  // A picture with bands is at least kMinWidth wide, so that the legend and title fit.
  if (bands && L.view.width() * ppm < kMinWidth)
    ppm = std::min(std::max(ppm, kMinWidth / L.view.width()), 200.0);
  L.pixels_per_metre = ppm;
  L.map_width = static_cast<int>(std::ceil(L.view.width() * ppm));
  L.map_height = static_cast<int>(std::ceil(L.view.height() * ppm));
  L.width = bands ? std::max(L.map_width, kMinWidth) : L.map_width;
  cv.title_px = d.title.empty() ? 0.0 : (d.subtitle.empty() ? 28.0 : 48.0);
  L.map_top = static_cast<int>(cv.title_px);
  L.scale_bar_m = scale_bar_length(L.width / ppm);
  L.scale_bar_px = static_cast<int>(std::lround(L.scale_bar_m * ppm));

  // The legend: the shades that appear in the view, then the markers that are drawn.
  double legend_px = 0.0;
  if (d.legend) {
    bool present[static_cast<int>(Shade::kCount)] = {};
    const auto ci0 = static_cast<int>(std::floor((L.view.min.x() - g.x0) / g.resolution));
    const auto cj0 = static_cast<int>(std::floor((L.view.min.y() - g.y0) / g.resolution));
    const auto ci1 = static_cast<int>(std::ceil((L.view.max.x() - g.x0) / g.resolution));
    const auto cj1 = static_cast<int>(std::ceil((L.view.max.y() - g.y0) / g.resolution));
    for (int j = std::max(0, cj0); j < std::min(g.height, cj1); ++j)
      for (int i = std::max(0, ci0); i < std::min(g.width, ci1); ++i)
        present[static_cast<int>(shade_of(d, g.index(i, j)))] = true;
    auto& items = cv.legend;
    for (const Shade s : {Shade::kReachStand, Shade::kReachPass, Shade::kStandable, Shade::kFree,
                          Shade::kUnreachable, Shade::kObstacle, Shade::kUnknown}) {
      const int k = static_cast<int>(s);
      if (present[k]) items.push_back({Symbol::kSwatch, kShadeRgb[k], kShadeLabel[k]});
    }
    const auto observed = std::count_if(d.pois.begin(), d.pois.end(),
                                        [](const MapDrawing::Poi& p) { return p.observed; });
    const auto driving = std::count_if(d.pois.begin(), d.pois.end(), [](const MapDrawing::Poi& p) {
      return p.observed && p.seen_driving;
    });
    if (observed > driving) items.push_back({Symbol::kPoi, {}, "POI"});
    if (driving > 0) items.push_back({Symbol::kPoiDriving, {}, "POI seen while driving"});
    if (observed < static_cast<std::ptrdiff_t>(d.pois.size()))
      items.push_back({Symbol::kPoiUnobserved, {}, "POI not observable"});
    const auto direct = std::count_if(d.views.begin(), d.views.end(),
                                      [](const MapDrawing::View& v) { return v.direct; });
    if (direct > 0) items.push_back({Symbol::kDirect, {}, "direct viewpoint"});
    if (direct < static_cast<std::ptrdiff_t>(d.views.size()))
      items.push_back({Symbol::kIndirect, {}, "indirect viewpoint"});
    if (!d.stops.empty()) items.push_back({Symbol::kStop, {}, "stop, in driving order"});
    if (d.start) items.push_back({Symbol::kStart, {}, "start"});
    bool fwd = false, rev = false;
    for (std::size_t k = 1; k < d.drive.size(); ++k) (d.drive[k].reverse ? rev : fwd) = true;
    if (fwd) items.push_back({Symbol::kForward, {}, "drive forward"});
    if (rev) items.push_back({Symbol::kReverse, {}, "drive in reverse"});
    if (!d.marks.empty()) items.push_back({Symbol::kMark, {}, d.marks_label});
    // Rows: measure the labels on a scratch surface.
    SurfacePtr scratch(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1),
                       &cairo_surface_destroy);
    ContextPtr c(cairo_create(scratch.get()), &cairo_destroy);
    cairo_select_font_face(c.get(), "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                           CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(c.get(), 12);
    cairo_text_extents_t ext;
    const std::string bar = metres(L.scale_bar_m);
    cairo_text_extents(c.get(), bar.c_str(), &ext);
    double x = 10.0 + L.scale_bar_px + 6.0 + ext.x_advance + 20.0;
    int row = 0;
    for (auto& it : items) {
      cairo_text_extents(c.get(), safe_text(it.label).c_str(), &ext);
      const double wi = 24.0 + ext.x_advance + 16.0;
      if (x + wi > L.width - 6.0 && x > 10.0) {
        ++row;
        x = 10.0;
      }
      it.x = x;
      it.y = row;  // a row number for now
      x += wi;
    }
    legend_px = (row + 1) * kRowPx + 10.0;
  }
  L.legend_top = L.map_top + L.map_height + (d.legend ? 4 : 0);
  L.height = static_cast<int>(std::ceil(L.legend_top + legend_px));
  for (auto& it : cv.legend) it.y = L.legend_top + 4.0 + it.y * kRowPx + kRowPx / 2;
  cv.scale_x = 10.0;
  cv.scale_y = L.legend_top + 4.0 + kRowPx / 2;
  if (static_cast<double>(L.width) * L.height > 64e6)
    return Status::Invalid("map picture would be " + std::to_string(L.width) + " x " +
                           std::to_string(L.height) + " pixels: lower pixels_per_metre");
  return Status::Ok();
}

/// The grid as an image surface (the view's cells in their shades, white bands).
Result<SurfacePtr> raster(const MapDrawing& d, Canvas& cv) {
  if (auto s = plan_canvas(d, cv); !s.ok()) return s;
  const MapLayout& L = cv.layout;
  const GridGeometry& g = d.geo;
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, L.width, L.height),
                     &cairo_surface_destroy);
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    return Status::Internal("cairo could not create the image");
  cairo_surface_flush(surface.get());
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  auto pack = [](const Rgb& c) {
    return (static_cast<std::uint32_t>(c.r) << 16) | (static_cast<std::uint32_t>(c.g) << 8) |
           static_cast<std::uint32_t>(c.b);
  };
  std::uint32_t colour[static_cast<int>(Shade::kCount)];
  for (int k = 0; k < static_cast<int>(Shade::kCount); ++k) colour[k] = pack(kShadeRgb[k]);
  const double ppm = L.pixels_per_metre;
  for (int y = 0; y < L.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    const bool in_map = y >= L.map_top && y < L.map_top + L.map_height;
    const double wy = L.view.max.y() - (y - L.map_top + 0.5) / ppm;
    const auto j = static_cast<int>(std::floor((wy - g.y0) / g.resolution));
    for (int x = 0; x < L.width; ++x) {
      std::uint32_t c = 0xffffff;
      if (in_map && x < L.map_width && j >= 0 && j < g.height) {
        const double wx = L.view.min.x() + (x + 0.5) / ppm;
        const auto i = static_cast<int>(std::floor((wx - g.x0) / g.resolution));
        if (i >= 0 && i < g.width) c = colour[static_cast<int>(shade_of(d, g.index(i, j)))];
      }
      row[x] = c;
    }
  }
  cairo_surface_mark_dirty(surface.get());
  return surface;
}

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

/// Everything drawn over the grid: sight lines, the drive, viewpoints, POIs, stops, start,
/// labels, the title and the legend with its scale bar.
void overlays(cairo_t* c, const MapDrawing& d, Canvas& cv) {
  MapLayout& L = cv.layout;
  auto px = [&](const Vec2d& p) { return L.pixel(p).first; };
  auto py = [&](const Vec2d& p) { return L.pixel(p).second; };
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_save(c);
  cairo_rectangle(c, 0, L.map_top, L.map_width, L.map_height);
  cairo_clip(c);
  // Sight lines first, under the markers.
  cairo_set_line_width(c, 1.2);
  for (const auto& v : d.views) {
    if (v.direct) {
      cairo_set_source_rgba(c, 0.15, 0.35, 0.9, 0.55);
    } else {
      cairo_set_source_rgba(c, 0.95, 0.5, 0.05, 0.75);
    }
    for (int p : v.sees) {
      if (p < 0 || static_cast<std::size_t>(p) >= d.pois.size()) continue;
      cairo_move_to(c, px(v.position), py(v.position));
      cairo_line_to(c, px(d.pois[p].position), py(d.pois[p].position));
      cairo_stroke(c);
    }
  }
  // The drive, segment by segment in its gear.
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
    cairo_move_to(c, px({a.x, a.y}), py({a.x, a.y}));
    cairo_line_to(c, px({b.x, b.y}), py({b.x, b.y}));
    cairo_stroke(c);
  }
  cairo_set_dash(c, nullptr, 0, 0);
  for (const auto& v : d.views) {
    if (v.direct) {  // a hollow square: a direct viewpoint often sits right under its POI
      cairo_set_source_rgb(c, 0.15, 0.35, 0.9);
      cairo_set_line_width(c, 2.5);
      cairo_rectangle(c, px(v.position) - 8, py(v.position) - 8, 16, 16);
      cairo_stroke(c);
    } else {
      cairo_set_source_rgb(c, 0.95, 0.5, 0.05);
      draw_triangle(c, px(v.position), py(v.position), 7);
    }
  }
  // What labels must not cover: the POIs' and the start's markers, then every placed label.
  Taken taken(L);
  // Drive-by sight lines under the POI markers.
  cairo_set_source_rgba(c, 0.0, 0.6, 0.65, 0.8);
  cairo_set_line_width(c, 1.2);
  for (const auto& [from, to] : d.sight_lines) {
    cairo_move_to(c, px(from), py(from));
    cairo_line_to(c, px(to), py(to));
    cairo_stroke(c);
    cairo_arc(c, px(from), py(from), 2.5, 0, 2 * M_PI);
    cairo_fill(c);
  }
  for (const auto& p : d.pois) {
    if (p.observed && p.seen_driving) {
      cairo_set_source_rgb(c, 0.0, 0.6, 0.65);
    } else if (p.observed) {
      cairo_set_source_rgb(c, 0.1, 0.65, 0.2);
    } else {
      cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
    }
    cairo_arc(c, px(p.position), py(p.position), 6, 0, 2 * M_PI);
    cairo_fill(c);
  }
  cairo_set_line_width(c, 2.5);
  cairo_set_source_rgb(c, 0.1, 0.2, 0.7);
  for (const Vec2d& m : d.marks) {
    cairo_arc(c, px(m), py(m), 10, 0, 2 * M_PI);
    cairo_stroke(c);
  }
  if (d.start) {
    const Vec2d s(d.start->x, d.start->y);
    draw_start(c, px(s), py(s), d.start->yaw);
    taken.add({px(s) - 7, py(s) - 7, px(s) + 7, py(s) + 7});
  }
  // Stops, numbered in the order they are visited: on the stop where the disc overlaps no
  // other, else moved aside with a leader line, else a dot without its number.
  cairo_set_font_size(c, 12);
  int dropped = 0;
  // Candidate places: on the stop, then rings of 12 around it, nearest first.
  std::vector<std::array<double, 2>> offsets = {{0.0, 0.0}};
  for (const double r : {22.0, 34.0, 46.0, 58.0})
    for (int k = 0; k < 12; ++k)
      offsets.push_back({r * std::cos(k * M_PI / 6), -r * std::sin(k * M_PI / 6)});
  for (std::size_t k = 0; k < d.stops.size(); ++k) {
    const double x = px(d.stops[k]), y = py(d.stops[k]);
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
  // POI names: beside the marker where they overlap nothing placed, else left out.
  for (const auto& p : d.pois) {
    const double b = 7;  // a disc marker's radius and a pixel
    taken.add({px(p.position) - b, py(p.position) - b, px(p.position) + b, py(p.position) + b});
  }
  cairo_set_font_size(c, 13);
  for (const auto& p : d.pois) {
    // Cairo stops drawing at text that is not UTF-8 (a Latin-1 id): every label goes through
    // safe_text.
    const std::string id = safe_text(p.id);
    cairo_text_extents_t ext;
    cairo_text_extents(c, id.c_str(), &ext);
    const double x = px(p.position), y = py(p.position), w = ext.x_advance, h = -ext.y_bearing;
    // Baseline-left corners: right above, right below, left above, left below, above, below.
    const double cand[][2] = {
        {x + 8, y - 6},      {x + 8, y + 6 + h},      {x - 8 - w, y - 6}, {x - 8 - w, y + 6 + h},
        {x - w / 2, y - 10}, {x - w / 2, y + 10 + h}, {x + 9, y + h / 2}, {x - 9 - w, y + h / 2}};
    bool placed = false;
    for (const auto& q : cand) {
      const PixelBox box{q[0] - 1, q[1] - h - 1, q[0] + w + 1, q[1] + 3};
      if (!taken.free_at(box)) continue;
      if (p.observed) {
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
  L.labels_dropped = dropped;
  cairo_restore(c);

  cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
  if (!d.title.empty()) {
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
  // The scale bar: in the legend band, else over the map's lower left corner.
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
  if (!d.legend) return;
  cairo_set_source_rgb(c, 0.5, 0.5, 0.5);
  cairo_set_line_width(c, 1);
  cairo_move_to(c, 0, L.legend_top + 0.5);
  cairo_line_to(c, L.width, L.legend_top + 0.5);
  cairo_stroke(c);
  for (const auto& it : cv.legend) {
    const double x = it.x, y = it.y, cx = x + 9;
    cairo_new_path(c);  // no line from where the last label ended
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
        if (it.symbol == Symbol::kPoi) {
          cairo_set_source_rgb(c, 0.1, 0.65, 0.2);
        } else if (it.symbol == Symbol::kPoiDriving) {
          cairo_set_source_rgb(c, 0.0, 0.6, 0.65);
        } else {
          cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
        }
        cairo_arc(c, cx, y, 6, 0, 2 * M_PI);
        cairo_fill(c);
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
    }
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    cairo_set_font_size(c, 12);
    cairo_move_to(c, x + 24, y + 4.5);
    cairo_show_text(c, safe_text(it.label).c_str());
  }
}

}  // namespace

Result<std::string> render_map_png(const MapDrawing& d, MapLayout* layout) {
  Canvas cv;
  auto surface = raster(d, cv);
  if (!surface.ok()) return surface.status();
  ContextPtr cr(cairo_create(surface->get()), &cairo_destroy);
  overlays(cr.get(), d, cv);
  if (layout) *layout = cv.layout;
  return detail::encode_png(surface->get());
}

Result<std::string> render_map_svg(const MapDrawing& d) {
  Canvas cv;
  auto grid = raster(d, cv);
  if (!grid.ok()) return grid.status();
  std::string svg;
  {
    SurfacePtr surface(cairo_svg_surface_create_for_stream(&detail::append_to_string, &svg,
                                                           cv.layout.width, cv.layout.height),
                       &cairo_surface_destroy);
    ContextPtr cr(cairo_create(surface.get()), &cairo_destroy);
    // The grid goes in as one embedded image, scaled without smoothing; the rest is vector.
    cairo_set_source_surface(cr.get(), grid->get(), 0, 0);
    cairo_pattern_set_filter(cairo_get_source(cr.get()), CAIRO_FILTER_NEAREST);
    cairo_paint(cr.get());
    overlays(cr.get(), d, cv);
    cr.reset();
    cairo_surface_finish(surface.get());
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
      return Status::Internal("cairo could not write the SVG");
  }
  return svg;
}

}  // namespace scantour::io
