#pragma once
// Charts (PNG) of numbers the library computes: the drawing stays in io/, the planner hands over
// plain numbers and writes the bytes it gets back.

#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/grid2d.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

/// A histogram of tour costs (60 bins over the range of `costs`, `ours` and `paper`), with a red
/// line at `ours` and a blue one at `paper` (the paper's Figure 3e-f), titled `title`; 700 x 360
/// pixels. Returns the PNG file's bytes (deterministic for the same inputs); an error when
/// `costs` is empty or cairo cannot encode the picture.
Result<std::string> tour_cost_histogram_png(const std::vector<double>& costs, double ours,
                                            double paper, const std::string& title);

/// One line of a panel of stacked_lines_png: points (x[i], y[i]) joined in order.
struct PlotLine {
  std::string label;                 ///< shown in the legend of the first panel
  std::vector<double> x, y;          ///< the same length
  double r = 0.0, g = 0.0, b = 0.0;  ///< colour, each in [0, 1]
  bool dashed = false;
};

/// Panels stacked top to bottom sharing one x axis (the range of every line's x), each with its
/// lines, a y axis from 0 to 5 % above its largest y, and its label from `ylabels`; a grey
/// dotted vertical line at `marker_x` when it lies inside the x range; the legend of the first
/// panel's lines; `xlabel` under the axis. 900 pixels wide, 270 per panel. Returns the PNG
/// file's bytes (deterministic for the same inputs); an error when `ylabels` and `panels`
/// differ in length, a line's x and y do, or cairo cannot encode the picture.
Result<std::string> stacked_lines_png(const std::string& title,
                                      const std::vector<std::string>& ylabels,
                                      const std::vector<std::vector<PlotLine>>& panels,
                                      double marker_x, const std::string& xlabel);

/// A grid map picture: the cells of `map` in grey-blue (dark = its lowest value, light = its
/// highest), 12 pixels per metre with a 3 m margin and a title line. With `overlay` also the
/// trajectory (a light blue polyline), the landmarks (squares, red when selected, yellow when
/// not), the tour (a red dashed polyline through its points in order; none when empty), the
/// positions (green squares) and the start (a white dot).
struct GridMapPicture {
  const Grid2D<double>* map = nullptr;  ///< required; its geometry places everything else
  std::string title;
  bool overlay = false;
  std::vector<Vec2d> trajectory;
  std::vector<Vec2d> landmarks;
  std::vector<bool> selected;  ///< one flag per landmark
  std::vector<Vec2d> tour;
  std::vector<Vec2d> positions;
  Vec2d start = Vec2d::Zero();
};
/// Returns the PNG file's bytes (deterministic for the same inputs); an error when there is no
/// map or an empty one, the flags do not match the landmarks, or cairo cannot encode it.
Result<std::string> grid_map_png(const GridMapPicture& picture);

}  // namespace scantour::io
