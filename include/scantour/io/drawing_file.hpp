#pragma once
// A map picture's drawing (MapDrawing) as two files, to draw it again without the scan, the map
// job or the plan: NAME.drawing.json (everything but the cells) and NAME.cells.png (one grey
// pixel a cell: its class and reachability). docs/formats.md, "Drawing files". The pictures in
// docs/images are drawn from such files (docs/examples/pictures), and a test reads them pixel by
// pixel.

#include <string>
#include <string_view>

#include "scantour/core/status.hpp"
#include "scantour/io/map_io.hpp"

namespace scantour::io {

struct DrawingFiles {
  std::string json;       ///< NAME.drawing.json's text
  std::string cells_png;  ///< NAME.cells.png's bytes
};

/// The drawing as files; the JSON names `cells_name` as its cells file. Coordinates are rounded
/// to the millimetre and headings to a thousandth of a radian (the picture drawn from the files
/// is the one to compare, not the original's).
Result<DrawingFiles> encode_drawing(const MapDrawing& drawing, const std::string& cells_name);
/// The drawing back; errors name `what` (the JSON file) and the field.
Result<MapDrawing> decode_drawing(std::string_view json, std::string_view cells_png,
                                  const std::string& what);
/// Reads NAME.drawing.json and the cells file it names (relative to it).
Result<MapDrawing> read_drawing(const std::string& json_path);

}  // namespace scantour::io
