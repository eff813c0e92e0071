// Map sheets (io/map_sheets.hpp): the sheet grid, the overview and the sheets.

#include "scantour/io/map_sheets.hpp"

#include <algorithm>
#include <cmath>

namespace scantour::io {

Result<std::vector<MapSheet>> sheet_grid(const Rect& extent, int n, double size) {
  if (!(extent.width() > 0.0 && extent.height() > 0.0))
    return Status::Invalid("map sheets: the picture shows no ground");
  int rows = n, cols = n;
  if (n <= 0) {
    if (!(size > 0.0) || !std::isfinite(size))
      return Status::Invalid("map sheets: give a number of sheets or a sheet size above 0 m");
    // A sheet that would cover less than a millimetre beyond the others is none.
    cols = std::max(1, static_cast<int>(std::ceil(extent.width() / size - 1e-6)));
    rows = std::max(1, static_cast<int>(std::ceil(extent.height() / size - 1e-6)));
  }
  if (static_cast<double>(rows) * cols > kMaxSheets)
    return Status::Invalid("map sheets: " + std::to_string(rows) + " x " + std::to_string(cols) +
                           " sheets are more than " + std::to_string(kMaxSheets) +
                           "; take fewer or larger sheets");
  const double w = n > 0 ? extent.width() / cols : size;
  const double h = n > 0 ? extent.height() / rows : size;
  std::vector<MapSheet> sheets;
  for (int r = 1; r <= rows; ++r)
    for (int c = 1; c <= cols; ++c) {
      MapSheet s;
      s.row = r;
      s.col = c;
      // Edges from the same products on both sides of a seam: no gap, no overlap; the last
      // ones are the extent's own edges.
      s.area.min.x() = extent.min.x() + (c - 1) * w;
      s.area.max.x() = c == cols ? extent.max.x() : extent.min.x() + c * w;
      s.area.max.y() = extent.max.y() - (r - 1) * h;
      s.area.min.y() = r == rows ? extent.min.y() : extent.max.y() - r * h;
      s.name = "r" + std::to_string(r) + "c" + std::to_string(c);
      sheets.push_back(std::move(s));
    }
  return sheets;
}

Result<std::vector<std::pair<std::string, std::string>>> render_map_sheets(
    const MapDrawing& drawing, int n, double size, const std::string& prefix,
    std::vector<MapLayout>* layouts) {
  if (layouts) layouts->clear();
  // The extent: what the picture itself shows.
  MapLayout whole;
  if (auto png = render_map_png(drawing, &whole); !png.ok()) return png.status();
  auto sheets = sheet_grid(whole.view, n, size);
  if (!sheets.ok()) return sheets.status();
  std::vector<std::pair<std::string, std::string>> files;
  MapDrawing over = drawing;
  over.grid_label = "map sheets";
  const Rect& e = whole.view;
  for (const MapSheet& s : *sheets) {
    if (s.col > 1) over.grid_lines.emplace_back(s.area.min, Vec2d(s.area.min.x(), s.area.max.y()));
    if (s.row > 1) over.grid_lines.emplace_back(Vec2d(s.area.min.x(), s.area.max.y()), s.area.max);
    const double inset = 6.0 / whole.pixels_per_metre;  // 6 pixels in from the corner
    over.notes.emplace_back(Vec2d(s.area.min.x() + inset, s.area.max.y() - 3.0 * inset), s.name);
  }
  if (over.grid_lines.empty())  // one sheet: its outline, so that the legend names the grid
    over.grid_lines.emplace_back(e.min, Vec2d(e.min.x(), e.max.y()));
  files.emplace_back(prefix + "-sheets.png", std::string());
  MapLayout L;
  auto png = render_map_png(over, &L);
  if (!png.ok()) return png.status();
  if (layouts) layouts->push_back(L);
  files.back().second = std::move(png).value();
  for (const MapSheet& s : *sheets) {
    MapDrawing d = drawing;
    d.view = s.area;
    d.legend_area = e;
    const double side = std::max(s.area.width(), s.area.height());
    d.pixels_per_metre =
        std::max(whole.pixels_per_metre, std::clamp(1400.0 / std::max(side, 1.0), 2.0, 60.0));
    const std::string of = "sheet " + s.name + " (row " + std::to_string(s.row) + ", column " +
                           std::to_string(s.col) + " of " + std::to_string(sheets->back().row) +
                           " x " + std::to_string(sheets->back().col) + ")";
    d.title = d.title.empty() ? of : d.title + " - " + of;
    auto sheet = render_map_png(d, &L);
    if (!sheet.ok()) return sheet.status();
    if (layouts) layouts->push_back(L);
    files.emplace_back(prefix + "-sheet-" + s.name + ".png", std::move(sheet).value());
  }
  return files;
}

}  // namespace scantour::io
