#pragma once
// Internal to the .cpp files that draw with cairo (io/ and planner/); not a public header.

#include <cairo.h>

#include <string>

#include "scantour/core/status.hpp"

namespace scantour::io::detail {

/// A cairo write callback that appends to the std::string passed as `closure`.
inline cairo_status_t append_to_string(void* closure, const unsigned char* data,
                                       unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

/// The surface (flushed first) encoded as PNG bytes; fails only when cairo cannot encode it.
inline Result<std::string> encode_png(cairo_surface_t* surface) {
  std::string png;
  cairo_surface_flush(surface);
  if (cairo_surface_write_to_png_stream(surface, &append_to_string, &png) != CAIRO_STATUS_SUCCESS)
    return Status::Internal("cairo could not encode the PNG");
  return png;
}

}  // namespace scantour::io::detail
