#include "scantour/io/map_io.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "../io/cairo_png.hpp"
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

namespace {

struct Canvas {
  int w = 0, h = 0;
  double title_px = 0.0, ppm = 1.0;
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

/// The grid as an image surface (the map's cells in grey levels, a white title band).
Result<SurfacePtr> raster(const MapDrawing& d, Canvas& cv) {
  const GridGeometry& g = d.geo;
  if (g.width <= 0 || g.height <= 0 || d.cells.size() != g.size())
    return Status::Invalid("map picture: the grid is empty or does not match its cells");
  const double ppm = d.pixels_per_metre;
  const double scale = ppm * g.resolution;  // pixels per cell
  const double title_px = d.title.empty() ? 0.0 : 28.0;
  const int w = static_cast<int>(std::ceil(g.width * scale));
  const int h = static_cast<int>(std::ceil(g.height * scale + title_px));
  if (static_cast<double>(w) * h > 64e6)
    return Status::Invalid("map picture would be " + std::to_string(w) + " x " + std::to_string(h) +
                           " pixels: lower pixels_per_metre");
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h), &cairo_surface_destroy);
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    return Status::Internal("cairo could not create the image");
  cairo_surface_flush(surface.get());
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < h; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      std::uint32_t grey = 255;
      const double fy = (y - title_px) / scale;
      if (fy >= 0) {
        const int i = std::min(g.width - 1, static_cast<int>(x / scale));
        const int j = g.height - 1 - std::min(g.height - 1, static_cast<int>(fy));
        switch (d.cells[g.index(i, j)]) {
          case CellClass::kUnknown:
            grey = 190;
            break;
          case CellClass::kObstacle:
            grey = 70;
            break;
          case CellClass::kFree:
            grey = 228;
            break;
          case CellClass::kStandable:
            grey = 255;
            break;
        }
      }
      row[x] = (grey << 16) | (grey << 8) | grey;
    }
  }
  cairo_surface_mark_dirty(surface.get());
  cv.w = w;
  cv.h = h;
  cv.title_px = title_px;
  cv.ppm = ppm;
  return surface;
}

/// Everything drawn over the grid: sight lines, the drive, viewpoints, POIs, stops, start,
/// title and scale bar.
void overlays(cairo_t* c, const MapDrawing& d, const Canvas& cv) {
  const GridGeometry& g = d.geo;
  const double ppm = cv.ppm, title_px = cv.title_px;
  const int h = cv.h;
  auto px = [&](const Vec2d& p) { return (p.x() - g.x0) * ppm; };
  auto py = [&](const Vec2d& p) {
    return title_px + (g.y0 + g.height * g.resolution - p.y()) * ppm;
  };
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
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
      continue;
    } else {
      cairo_set_source_rgb(c, 0.95, 0.5, 0.05);
      cairo_move_to(c, px(v.position), py(v.position) - 7);
      cairo_line_to(c, px(v.position) + 7, py(v.position) + 5);
      cairo_line_to(c, px(v.position) - 7, py(v.position) + 5);
      cairo_close_path(c);
    }
    cairo_fill(c);
  }
  cairo_set_font_size(c, 13);
  for (const auto& p : d.pois) {
    if (p.observed) {
      cairo_set_source_rgb(c, 0.1, 0.65, 0.2);
    } else {
      cairo_set_source_rgb(c, 0.85, 0.1, 0.1);
    }
    cairo_arc(c, px(p.position), py(p.position), 6, 0, 2 * M_PI);
    cairo_fill(c);
    cairo_move_to(c, px(p.position) + 8, py(p.position) - 6);
    cairo_show_text(c, p.id.c_str());
  }
  // Stops, numbered in the order they are visited.
  cairo_set_font_size(c, 12);
  for (std::size_t k = 0; k < d.stops.size(); ++k) {
    const Vec2d& p = d.stops[k];
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    cairo_arc(c, px(p), py(p), 9, 0, 2 * M_PI);
    cairo_fill(c);
    const std::string label = std::to_string(k + 1);
    cairo_text_extents_t ext;
    cairo_text_extents(c, label.c_str(), &ext);
    cairo_set_source_rgb(c, 1, 1, 1);
    cairo_move_to(c, px(p) - ext.width / 2 - ext.x_bearing, py(p) - ext.height / 2 - ext.y_bearing);
    cairo_show_text(c, label.c_str());
  }
  if (d.start) {
    const Vec2d s(d.start->x, d.start->y);
    cairo_set_source_rgb(c, 0.1, 0.2, 0.7);
    cairo_arc(c, px(s), py(s), 6, 0, 2 * M_PI);
    cairo_fill(c);
    cairo_set_line_width(c, 3);
    cairo_move_to(c, px(s), py(s));
    cairo_line_to(c, px(s) + 18 * std::cos(d.start->yaw), py(s) - 18 * std::sin(d.start->yaw));
    cairo_stroke(c);
  }
  cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
  if (!d.title.empty()) {
    cairo_set_font_size(c, 15);
    cairo_move_to(c, 8, 19);
    cairo_show_text(c, d.title.c_str());
  }
  cairo_set_line_width(c, 3);
  cairo_set_source_rgb(c, 0.8, 0.1, 0.1);
  cairo_move_to(c, 10, h - 10);
  cairo_line_to(c, 10 + 5 * ppm, h - 10);
  cairo_stroke(c);
  cairo_set_font_size(c, 12);
  cairo_move_to(c, 12, h - 15);
  cairo_show_text(c, "5 m");
}

}  // namespace

Result<std::string> render_map_png(const MapDrawing& d) {
  Canvas cv;
  auto surface = raster(d, cv);
  if (!surface.ok()) return surface.status();
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface->get()),
                                                        &cairo_destroy);
  overlays(cr.get(), d, cv);
  return detail::encode_png(surface->get());
}

Result<std::string> render_map_svg(const MapDrawing& d) {
  Canvas cv;
  auto grid = raster(d, cv);
  if (!grid.ok()) return grid.status();
  std::string svg;
  {
    SurfacePtr surface(
        cairo_svg_surface_create_for_stream(&detail::append_to_string, &svg, cv.w, cv.h),
        &cairo_surface_destroy);
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()),
                                                          &cairo_destroy);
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
