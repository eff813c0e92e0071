#pragma once
// Maps as files: the navigability grid as a PGM + YAML pair in ROS map_server's convention, and
// a top-down picture of a map with POIs and viewpoints.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/geometry.hpp"
#include "scantour/core/grid2d.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

/// Per-cell classes for files and pictures.
enum class CellClass : std::uint8_t {
  kUnknown = 0,    ///< no ground observed
  kObstacle = 1,   ///< occupied, a step, too steep or kept out
  kFree = 2,       ///< ground the vehicle's body fits over, too tight to stand on in any heading
  kStandable = 3,  ///< the vehicle can stand there in any heading
};

/// The grid as a binary PGM (P5): free 254, obstacle 0, unknown 205. Our grid's row 0 is the
/// southern row; the image is written top row first, as map_server reads it, so that the
/// YAML origin (the south-west corner of cell (0, 0)) is the image's lower-left corner.
std::string encode_pgm(const GridGeometry& geo, const std::vector<CellClass>& cells);
/// The map_server YAML for `image_name`; `origin` (scan frame of the local origin) is added to
/// the grid's local corner. Thresholds: occupied above 0.65, free below 0.196.
std::string encode_map_yaml(const std::string& image_name, const GridGeometry& geo,
                            const Vec3d& origin);

/// A rectangle of the ground plane (local frame).
struct Rect {
  Vec2d min = Vec2d::Zero(), max = Vec2d::Zero();
  double width() const { return max.x() - min.x(); }
  double height() const { return max.y() - min.y(); }
};

struct MapDrawing {
  std::string title;     ///< first line of the title band (empty: no band)
  std::string subtitle;  ///< second line of the title band (may be empty)
  GridGeometry geo;
  std::vector<CellClass> cells;
  /// Empty, or one flag per cell (same order as `cells`): non-zero where the cell belongs to the
  /// start's connected component of passable cells, the area the vehicle can reach. When given,
  /// the free and standable cells outside it are shaded as "not reachable". 2: in that
  /// component, but in a pocket the vehicle cannot drive into (its turning radius and footprint;
  /// visibility::ViewpointSet::pocket_cells), shaded "reachable on the grid, not by the car".
  std::vector<std::uint8_t> reachable;
  struct Poi {
    Vec2d position;
    std::string id;
    bool observed = true;       ///< observable: some viewpoint sees it (else drawn red)
    bool seen_driving = false;  ///< observed from the drive, not at a stop (drawn teal)
    /// A plan's picture: false for a POI that is observable but the plan does not observe
    /// (drawn amber with a dark ring).
    bool planned = true;
  };
  struct View {
    Vec2d position;
    bool direct = true;
    std::vector<int> sees;  ///< indices into pois
    bool at_stop = false;   ///< a plan's stop: its sight lines only (the stop disc marks it)
    bool faint = false;     ///< a candidate the plan did not choose (--show-candidates): pale
  };
  std::vector<Poi> pois;
  std::vector<View> views;
  std::optional<Pose2> start;
  /// The goal of a drive (path.png), drawn as a dark red ring with a cross, with its heading
  /// when given.
  std::optional<Vec2d> goal;
  std::optional<double> goal_yaw;
  /// A plan's picture: the legend names the POIs by what the plan does with them (observed at a
  /// stop, while driving, observable but not planned, not observable).
  bool plan = false;
  /// A drive to draw: forward segments solid purple, reverse ones dashed red, with an arrow
  /// head in the direction of travel every 90 pixels along it.
  std::vector<PathPose> drive;
  /// Stops of a plan, drawn as numbered discs in this order.
  std::vector<Vec2d> stops;
  /// Sight lines of drive-by observations, from the drive to the POI (thin teal lines).
  std::vector<std::pair<Vec2d, Vec2d>> sight_lines;
  /// Lines of a tile grid (a campaign's cores; local frame), drawn dashed under everything and
  /// named `grid_label` in the legend.
  std::vector<std::pair<Vec2d, Vec2d>> grid_lines;
  std::string grid_label = "tile cores";
  /// Texts to write on the map (local frame of their first letter's baseline start), drawn with
  /// the grid lines (an overview's sheet names).
  std::vector<std::pair<Vec2d, std::string>> notes;
  /// Positions to point out, drawn as rings and named `marks_label` in the legend (e.g. the
  /// navigable cells nearest a start that is not on navigable ground).
  std::vector<Vec2d> marks;
  std::string marks_label = "suggested start";
  /// The part of the map to draw (local frame); unset: the whole grid. Clipped to the grid.
  std::optional<Rect> view;
  /// The ground whose cell shades the legend lists (unset: the view's): map sheets list those of
  /// the whole plan, so that every sheet has the same legend.
  std::optional<Rect> legend_area;
  double pixels_per_metre = 20.0;
  /// Draw the legend band (cell shades and markers present, and the scale bar) under the map.
  bool legend = true;
};

/// Where things land in a picture of `render_map_png` (pixels; x to the right, y down), for
/// callers and tests that look at the picture.
struct MapLayout {
  int width = 0, height = 0;                       ///< the whole picture
  int map_top = 0, map_height = 0, map_width = 0;  ///< the map area (from x = 0)
  int legend_top = 0;  ///< the legend band's first row (height when there is none)
  Rect view;           ///< the ground drawn in the map area (local frame)
  double pixels_per_metre = 0.0;
  double scale_bar_m = 0.0;  ///< the scale bar's length in metres
  int scale_bar_px = 0;
  int labels_dropped = 0;  ///< labels left out because every place for them was taken
  /// The boxes (x0, y0, x1, y1) of the labels placed: stop numbers and POI names.
  std::vector<std::array<double, 4>> labels;
  /// The direction arrows drawn along the drive: their centre pixel (x, y) and the direction
  /// of travel in the picture (radians, counter-clockwise from the picture's +x, y up).
  std::vector<std::array<double, 3>> arrows;
  /// The pixel of a ground position (local frame).
  std::pair<double, double> pixel(const Vec2d& p) const {
    return {(p.x() - view.min.x()) * pixels_per_metre,
            map_top + (view.max.y() - p.y()) * pixels_per_metre};
  }
};

/// The round length (1, 2 or 5 times a power of ten, in metres) nearest a fifth of `width_m`.
double scale_bar_length(double width_m);

/// PNG bytes. Cells: obstacles dark grey, unknown mid grey; with `reachable`, reachable cells
/// white where the vehicle can stand in any heading and light blue where it can only pass,
/// pockets (reachable 2) pink, free cells it cannot reach beige; without it, standable white and
/// free light grey. POIs green (teal when seen while driving, amber when observable but not
/// planned, red when not observable), direct viewpoints blue squares, indirect ones orange
/// triangles (pale when faint; none at a stop), a line from each viewpoint to every POI it sees,
/// the drive with direction arrows, numbered stops, the start as a blue arrow, the goal as a ring
/// and cross; labels placed where they overlap no other label (else left out); a title band, and a
/// legend band with a scale bar of a round length near a fifth of the picture's width. `layout`,
/// when given, receives where things were drawn.
Result<std::string> render_map_png(const MapDrawing& drawing, MapLayout* layout = nullptr);
/// The same picture as SVG bytes: the grid embedded as an image, everything else as vectors.
Result<std::string> render_map_svg(const MapDrawing& drawing);

}  // namespace scantour::io
