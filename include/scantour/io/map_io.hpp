#pragma once
// Maps as files: the navigability grid as a PGM + YAML pair in ROS map_server's convention, and
// a top-down picture of a map with POIs and viewpoints.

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

struct MapDrawing {
  std::string title;
  GridGeometry geo;
  std::vector<CellClass> cells;
  struct Poi {
    Vec2d position;
    std::string id;
    bool observed = true;
  };
  struct View {
    Vec2d position;
    bool direct = true;
    std::vector<int> sees;  ///< indices into pois
  };
  std::vector<Poi> pois;
  std::vector<View> views;
  std::optional<Pose2> start;
  /// A drive to draw: forward segments solid purple, reverse ones dashed red.
  std::vector<PathPose> drive;
  /// Stops of a plan, drawn as numbered discs in this order.
  std::vector<Vec2d> stops;
  double pixels_per_metre = 20.0;
};

/// PNG bytes: obstacles dark grey, unknown mid grey, free light grey, standable white; POIs
/// green (red when unobserved), direct viewpoints blue, indirect ones orange, a line from each
/// viewpoint to every POI it sees, the start as a blue arrow, and a 5 m scale bar.
Result<std::string> render_map_png(const MapDrawing& drawing);
/// The same picture as SVG bytes: the grid embedded as an image, everything else as vectors.
Result<std::string> render_map_svg(const MapDrawing& drawing);

}  // namespace scantour::io
