#pragma once
// The unit tests' reading of the map pictures (test_render.cpp, test_docs_pictures.cpp): PNG
// pixels as 0xRRGGBB (cairo), colours, and what a plan's picture shows a driver (arrows along the
// drive, chosen stops only, POI colours by status).

#include <cairo.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scantour/io/map_io.hpp"

namespace scantour::test {

/// A decoded PNG: its pixels as 0xRRGGBB.
struct Image {
  int w = 0, h = 0;
  std::vector<std::uint32_t> px;
  std::uint32_t at(int x, int y) const { return px[static_cast<std::size_t>(y) * w + x]; }
};

struct Reader {
  const std::string* bytes;
  std::size_t pos = 0;
};

inline cairo_status_t read_chunk(void* closure, unsigned char* data, unsigned int length) {
  auto* r = static_cast<Reader*>(closure);
  if (r->pos + length > r->bytes->size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, r->bytes->data() + r->pos, length);
  r->pos += length;
  return CAIRO_STATUS_SUCCESS;
}

inline Image decode(const std::string& png) {
  Reader r{&png};
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s(
      cairo_image_surface_create_from_png_stream(&read_chunk, &r), &cairo_surface_destroy);
  Image im;
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS) return im;
  cairo_surface_flush(s.get());
  im.w = cairo_image_surface_get_width(s.get());
  im.h = cairo_image_surface_get_height(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x)
      im.px.push_back(reinterpret_cast<const std::uint32_t*>(data + y * stride)[x] & 0xffffff);
  return im;
}

/// Whether a pixel is within `tol` of the colour cairo writes for (r, g, b) in [0, 1].
inline bool near_rgb(std::uint32_t px, double r, double g, double b, int tol = 14) {
  auto ch = [](std::uint32_t v, int shift) { return static_cast<int>((v >> shift) & 0xff); };
  return std::abs(ch(px, 16) - static_cast<int>(std::lround(255 * r))) <= tol &&
         std::abs(ch(px, 8) - static_cast<int>(std::lround(255 * g))) <= tol &&
         std::abs(ch(px, 0) - static_cast<int>(std::lround(255 * b))) <= tol;
}

enum class Seen { kAtStop, kDriving, kNotPlanned, kUnobservable, kOther };

/// The status a POI disc's centre pixel shows (the colours of map_overlays.cpp).
inline Seen seen_as(std::uint32_t px) {
  if (near_rgb(px, 0.1, 0.65, 0.2)) return Seen::kAtStop;
  if (near_rgb(px, 0.0, 0.6, 0.65)) return Seen::kDriving;
  if (near_rgb(px, 0.96, 0.68, 0.0)) return Seen::kNotPlanned;
  if (near_rgb(px, 0.85, 0.1, 0.1)) return Seen::kUnobservable;
  return Seen::kOther;
}

/// The status a drawing gives a POI (what its disc should show).
inline Seen status_of(const io::MapDrawing::Poi& p) {
  return !p.observed      ? Seen::kUnobservable
         : !p.planned     ? Seen::kNotPlanned
         : p.seen_driving ? Seen::kDriving
                          : Seen::kAtStop;
}

/// What a plan's picture shows, read from its pixels.
struct PlanPictureReading {
  double drive_px = 0.0;        ///< the drive's length in the picture
  std::size_t arrows_seen = 0;  ///< arrow heads whose colour shows beside the line
  std::size_t blue = 0;         ///< pixels of a direct viewpoint square's blue
  /// Per POI not under a stop disc: the status its disc shows, and the drawing's.
  std::map<std::string, std::pair<Seen, Seen>> pois;
};

/// Arrows: each shows its colour beside the line (3.5 px off its axis, 4 px behind its centre),
/// where the 2.5 px line is not. Stops: a viewpoint square's blue anywhere. POIs: the colour at
/// the centre of each disc no stop disc covers.
inline PlanPictureReading read_plan_picture(const io::MapDrawing& d, const io::MapLayout& L,
                                            const Image& im) {
  PlanPictureReading r;
  for (std::size_t k = 1; k < d.drive.size(); ++k) {
    const auto [ax, ay] = L.pixel({d.drive[k - 1].x, d.drive[k - 1].y});
    const auto [bx, by] = L.pixel({d.drive[k].x, d.drive[k].y});
    r.drive_px += std::hypot(bx - ax, by - ay);
  }
  for (const auto& a : L.arrows) {
    const double ux = std::cos(a[2]), uy = -std::sin(a[2]);  // picture y grows downwards
    const double x = a[0] - 4.0 * ux - 3.5 * uy, y = a[1] - 4.0 * uy + 3.5 * ux;
    bool ok = false;  // a pixel of the 3 x 3 around it (edges are blended)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int px = static_cast<int>(std::lround(x)) + dx;
        const int py = static_cast<int>(std::lround(y)) + dy;
        if (px < 0 || py < 0 || px >= im.w || py >= im.h) continue;
        const auto p = im.at(px, py);
        ok = ok || near_rgb(p, 0.28, 0.02, 0.42, 20) || near_rgb(p, 0.55, 0.02, 0.02, 20);
      }
    r.arrows_seen += ok;
  }
  for (const auto p : im.px) r.blue += near_rgb(p, 0.15, 0.35, 0.9, 3);
  for (const auto& p : d.pois) {
    const auto [x, y] = L.pixel(p.position);
    bool covered = false;
    for (const auto& st : d.stops) {
      const auto [sx, sy] = L.pixel(st);
      covered = covered || std::hypot(sx - x, sy - y) < 16.0;
    }
    const int px = static_cast<int>(std::lround(x)), py = static_cast<int>(std::lround(y));
    if (covered || px < 0 || py < 0 || px >= im.w || py >= im.h) continue;
    r.pois[p.id] = {seen_as(im.at(px, py)), status_of(p)};
  }
  return r;
}

}  // namespace scantour::test
