#pragma once
// Internal to io/: the POI layer readers (OGR, CSV) before reprojection and heights.

#include <optional>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io::detail {

/// One feature as the layer holds it, in the layer's CRS.
struct RawPoi {
  std::string id;
  Vec2d xy = Vec2d::Zero();
  std::optional<double> z;
  std::optional<double> priority;
  std::optional<Vec3d> normal;
  std::string feature;  ///< "feature 3" or "line 4"
};

struct RawLayer {
  std::vector<RawPoi> pois;
  std::string crs;  ///< a CRS as PROJ reads it (WKT, "EPSG:n"); empty: none
};

/// Any vector file GDAL/OGR opens, with one point layer (poi_layer_ogr.cpp).
Result<RawLayer> read_ogr_layer(const std::string& path);
/// Our own CSV reader: the header by name, a `.prj` beside the file for its CRS.
Result<RawLayer> read_csv_layer(const std::string& path);

}  // namespace scantour::io::detail
