#pragma once
// Map sheets for large plans (`plan --sheets N`, `plan --sheet-size M`): the plan picture's
// ground split into a grid of sheets, each drawn larger with its own scale bar and the whole
// plan's legend, and an overview that draws the sheet grid with the sheets' names.

#include <string>
#include <utility>
#include <vector>

#include "scantour/core/status.hpp"
#include "scantour/io/map_io.hpp"

namespace scantour::io {

struct MapSheet {
  int row = 1, col = 1;  ///< from 1; row 1 is the northern one, column 1 the western one
  Rect area;             ///< the ground it draws (local frame)
  std::string name;      ///< "r<row>c<col>"
};

/// The sheets over `extent`: `n` x `n` equal ones when n > 0, else squares of `size` metres from
/// the extent's north-west corner (the last row and column cut at its edge). They tile the
/// extent: no gap, no overlap. Rows first, from the north; within a row from the west.
/// Fails when neither is given, or when there would be more than kMaxSheets sheets.
inline constexpr int kMaxSheets = 400;
Result<std::vector<MapSheet>> sheet_grid(const Rect& extent, int n, double size);

/// The overview and the sheets as PNG files: `prefix` + "-sheets.png" (the drawing's picture
/// with the sheet grid dashed and each sheet's name in its north-west corner) and `prefix` +
/// "-sheet-r<row>c<col>.png" per sheet (the drawing with that sheet as its view, at about 1,400
/// pixels across (2 to 60 pixels a metre, never fewer than the overview's), its own scale bar,
/// the legend of the whole picture, its name in the title). The extent is the ground the
/// drawing's picture shows (its view, clipped to the grid). `layouts`, when given, receives the
/// pictures' layouts in the files' order.
Result<std::vector<std::pair<std::string, std::string>>> render_map_sheets(
    const MapDrawing& drawing, int n, double size, const std::string& prefix,
    std::vector<MapLayout>* layouts = nullptr);

}  // namespace scantour::io
