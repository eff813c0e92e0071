#pragma once
// Internal to io/: what map_io.cpp's layout of a map picture hands to map_overlays.cpp, which
// draws everything over the grid (sight lines, the drive, markers, labels, title, legend).

#include <cairo.h>

#include <sstream>
#include <string>
#include <vector>

#include "scantour/io/map_io.hpp"

namespace scantour::io::detail {

struct Rgb {
  double r, g, b;
};

enum class Symbol {
  kSwatch,
  kPoi,
  kPoiDriving,
  kPoiUnobserved,
  kPoiNotPlanned,
  kGoal,
  kDirect,
  kIndirect,
  kStop,
  kStart,
  kForward,
  kReverse,
  kMark,
  kGrid
};

struct LegendItem {
  Symbol symbol;
  Rgb rgb;  ///< swatches
  std::string label;
  double x = 0, y = 0;  ///< placed: left end of the symbol, baseline row centre
};

/// The picture's layout and its legend's items, placed.
struct Canvas {
  MapLayout layout;
  double title_px = 0.0;
  std::vector<LegendItem> legend;
  double scale_x = 0, scale_y = 0;  ///< where the scale bar starts
};

/// The scale bar's label.
inline std::string metres(double m) {
  std::ostringstream o;
  o << m << " m";
  return o.str();
}

/// Everything drawn over the grid: sight lines, the drive, viewpoints, POIs, stops, start,
/// labels, the title and the legend with its scale bar. Fills the layout's labels.
void draw_overlays(cairo_t* c, const MapDrawing& d, Canvas& cv);

}  // namespace scantour::io::detail
