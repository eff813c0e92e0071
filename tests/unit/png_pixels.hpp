#pragma once
// The unit tests' reading of PNG pictures (cairo): pixels as 0xRRGGBB (test_render.cpp,
// test_docs_pictures.cpp).

#include <cairo.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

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

}  // namespace scantour::test
