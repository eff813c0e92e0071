#include "scantour/io/map_io.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include "../io/cairo_png.hpp"
#include "map_canvas.hpp"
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
using detail::Canvas;
using detail::LegendItem;
using detail::metres;
using detail::Rgb;
using detail::Symbol;

/// What a cell is drawn as: its class, split by reachability when the drawing knows it.
enum class Shade : int {
  kUnknown,
  kObstacle,
  kFree,         ///< no reachability given: free, too tight to stand on in every heading
  kStandable,    ///< no reachability given
  kReachStand,   ///< reachable from the start, room to stop in any heading
  kReachPass,    ///< reachable, the vehicle can only pass
  kUnreachable,  ///< free or standable, but not in the start's component
  kPocket,       ///< in the start's component, but the vehicle cannot drive into it
  kCount
};

constexpr Rgb kShadeRgb[] = {
    {190, 190, 190}, {64, 64, 64},    {222, 222, 222}, {255, 255, 255},
    {255, 255, 255}, {190, 218, 244}, {238, 221, 190}, {238, 184, 206},
};
const char* const kShadeLabel[] = {"unknown (no ground seen)",
                                   "obstacle",
                                   "free, too tight to stop",
                                   "free, room to stop",
                                   "reachable, room to stop",
                                   "reachable, pass only",
                                   "free, not reachable from the start",
                                   "reachable on the grid, not by the car"};

Shade shade_of(const MapDrawing& d, std::size_t k) {
  const CellClass c = d.cells[k];
  if (c == CellClass::kUnknown) return Shade::kUnknown;
  if (c == CellClass::kObstacle) return Shade::kObstacle;
  if (d.reachable.empty()) return c == CellClass::kStandable ? Shade::kStandable : Shade::kFree;
  if (!d.reachable[k]) return Shade::kUnreachable;
  if (d.reachable[k] == 2) return Shade::kPocket;
  return c == CellClass::kStandable ? Shade::kReachStand : Shade::kReachPass;
}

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
    const Rect& area = d.legend_area ? *d.legend_area : L.view;
    const auto ci0 = static_cast<int>(std::floor((area.min.x() - g.x0) / g.resolution));
    const auto cj0 = static_cast<int>(std::floor((area.min.y() - g.y0) / g.resolution));
    const auto ci1 = static_cast<int>(std::ceil((area.max.x() - g.x0) / g.resolution));
    const auto cj1 = static_cast<int>(std::ceil((area.max.y() - g.y0) / g.resolution));
    for (int j = std::max(0, cj0); j < std::min(g.height, cj1); ++j)
      for (int i = std::max(0, ci0); i < std::min(g.width, ci1); ++i)
        present[static_cast<int>(shade_of(d, g.index(i, j)))] = true;
    auto& items = cv.legend;
    for (const Shade s : {Shade::kReachStand, Shade::kReachPass, Shade::kPocket, Shade::kStandable,
                          Shade::kFree, Shade::kUnreachable, Shade::kObstacle, Shade::kUnknown}) {
      const int k = static_cast<int>(s);
      if (present[k]) items.push_back({Symbol::kSwatch, kShadeRgb[k], kShadeLabel[k]});
    }
    std::size_t at_stop = 0, driving = 0, not_planned = 0, unobservable = 0;
    for (const auto& p : d.pois)
      ++(!p.observed      ? unobservable
         : !p.planned     ? not_planned
         : p.seen_driving ? driving
                          : at_stop);
    if (at_stop > 0) items.push_back({Symbol::kPoi, {}, d.plan ? "POI observed at a stop" : "POI"});
    if (driving > 0)
      items.push_back({Symbol::kPoiDriving,
                       {},
                       d.plan ? "POI observed while driving" : "POI seen while driving"});
    if (not_planned > 0)
      items.push_back({Symbol::kPoiNotPlanned, {}, "POI observable, not in the plan"});
    if (unobservable > 0) items.push_back({Symbol::kPoiUnobserved, {}, "POI not observable"});
    std::size_t direct = 0, indirect = 0;
    bool faint = false;
    for (const auto& v : d.views) {
      if (v.at_stop) continue;
      ++(v.direct ? direct : indirect);
      faint = faint || v.faint;
    }
    if (direct > 0)
      items.push_back(
          {Symbol::kDirect, {}, faint ? "direct viewpoint, not chosen" : "direct viewpoint"});
    if (indirect > 0)
      items.push_back(
          {Symbol::kIndirect, {}, faint ? "indirect viewpoint, not chosen" : "indirect viewpoint"});
    if (!d.stops.empty()) items.push_back({Symbol::kStop, {}, "stop, in driving order"});
    if (d.start) items.push_back({Symbol::kStart, {}, "start"});
    if (d.goal) items.push_back({Symbol::kGoal, {}, "goal"});
    bool fwd = false, rev = false;
    for (std::size_t k = 1; k < d.drive.size(); ++k) (d.drive[k].reverse ? rev : fwd) = true;
    if (fwd) items.push_back({Symbol::kForward, {}, "drive forward"});
    if (rev) items.push_back({Symbol::kReverse, {}, "drive in reverse"});
    if (!d.marks.empty()) items.push_back({Symbol::kMark, {}, d.marks_label});
    if (!d.grid_lines.empty()) items.push_back({Symbol::kGrid, {}, d.grid_label});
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

}  // namespace

Result<std::string> render_map_png(const MapDrawing& d, MapLayout* layout) {
  Canvas cv;
  auto surface = raster(d, cv);
  if (!surface.ok()) return surface.status();
  ContextPtr cr(cairo_create(surface->get()), &cairo_destroy);
  detail::draw_overlays(cr.get(), d, cv);
  if (layout) *layout = cv.layout;
  return detail::encode_png(surface->get());
}

namespace {

/// Cairo numbers the images and surfaces of every SVG it writes with counters that run over the
/// whole process, so the same picture drawn after others would differ in its ids: renumber
/// `image<N>` and `surface<N>` (where an id or a reference names them) from 1, in order of first
/// appearance in this document.
std::string renumber_svg_ids(const std::string& svg) {
  std::string out;
  out.reserve(svg.size());
  std::map<std::string, std::map<std::string, int>> ids;  // prefix -> old number -> new
  std::size_t i = 0;
  while (i < svg.size()) {
    bool done = false;
    for (const char* prefix : {"image", "surface"}) {
      const std::size_t n = std::char_traits<char>::length(prefix);
      if (i == 0 || (svg[i - 1] != '"' && svg[i - 1] != '#') || svg.compare(i, n, prefix) != 0)
        continue;
      std::size_t j = i + n;
      while (j < svg.size() && std::isdigit(static_cast<unsigned char>(svg[j]))) ++j;
      if (j == i + n) continue;
      auto& map = ids[prefix];
      const auto [it, fresh] =
          map.emplace(svg.substr(i + n, j - i - n), static_cast<int>(map.size()) + 1);
      (void)fresh;
      out += prefix;
      out += std::to_string(it->second);
      i = j;
      done = true;
      break;
    }
    if (!done) out += svg[i++];
  }
  return out;
}

}  // namespace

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
    detail::draw_overlays(cr.get(), d, cv);
    cr.reset();
    cairo_surface_finish(surface.get());
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
      return Status::Internal("cairo could not write the SVG");
  }
  return renumber_svg_ids(svg);
}

}  // namespace scantour::io
