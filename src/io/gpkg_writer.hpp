#pragma once
// Internal to io/: a GeoPackage of point and line layers, written by GDAL/OGR (driver GPKG) into
// memory and returned as the file's bytes, so that the caller writes it all or nothing with the
// rest of its files (io::OutputSet). gpkg_writer.cpp is the only file that sees GDAL for it;
// plan_layers.cpp says what a plan's layers hold.

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io::detail {

/// A field's type in the layer (GeoPackage: INTEGER, REAL, TEXT).
enum class GisType { kInteger, kReal, kText };

struct GisField {
  std::string name;
  GisType type = GisType::kText;
};

/// One field's value: null (std::monostate), or one of the field's type.
using GisValue = std::variant<std::monostate, long long, double, std::string>;

struct GisFeature {
  /// The geometry's points (x, y, z) in the file's CRS: one for a Point, two or more for a
  /// LineString.
  std::vector<Vec3d> points;
  std::vector<GisValue> values;  ///< one per field of the layer, in its order
};

struct GisLayer {
  std::string name;
  bool lines = false;  ///< LineString Z features, else Point Z
  std::vector<GisField> fields;
  std::vector<GisFeature> features;
};

/// The CRS of every layer: an EPSG code (a projected CRS), or, without one, a local engineering
/// CRS (WKT ENGCRS, metres, x east and y north) named `local_name`, which GIS tools do not take
/// for WGS 84 or any other geographic CRS.
struct GisCrs {
  std::optional<int> epsg;
  std::string local_name = "local frame";
};

/// The GeoPackage's bytes: the layers in order (an empty layer keeps its fields), each feature
/// with fid 1, 2, ... in order. Deterministic: the same layers give the same bytes (the
/// contents table's date is fixed, 2000-01-01). Fails with GDAL's message when the driver is
/// missing, the CRS is unknown or a feature does not fit its layer (a bug of the caller).
Result<std::string> geopackage_bytes(const std::vector<GisLayer>& layers, const GisCrs& crs);

}  // namespace scantour::io::detail
