#pragma once
// POIs from a file of their own (docs/formats.md, "POI layers"): a GIS point layer (GeoPackage,
// GeoJSON, Shapefile, anything else GDAL/OGR reads as vectors), a CSV file, or a YAML POI file.
// A layer's coordinates are reprojected from its CRS to the scan's (PROJ); 2-D points take their
// height from the scan (fill_poi_heights). GDAL stays behind this header.

#include <optional>
#include <string>
#include <vector>

#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

/// One POI of a layer, in the scan's frame.
struct LayerPoi {
  Poi poi;            ///< position in the scan's frame; z is NaN while has_z is false
  bool has_z = true;  ///< false: a 2-D point, its height still to be taken from the scan
  std::optional<double> priority;  ///< the layer's `priority` field (finite), the POI's priority
  std::string feature;             ///< "feature 3" (OGR's FID) or "line 4" (CSV), for messages
};

struct PoiLayer {
  std::string path;
  /// The layer's CRS as PROJ names it ("WGS 84"); empty: the layer has none, and its
  /// coordinates are taken as the scan's.
  std::string crs;
  std::vector<LayerPoi> pois;

  bool needs_heights() const;
  std::vector<Poi> to_pois() const;
};

/// Reads the POIs of `path`: `.csv` by our own reader (header by name: id, x, y, z, priority,
/// nx, ny, nz; a `.prj` beside it names its CRS), `.yaml`/`.yml` as read_pois, anything else
/// by GDAL/OGR (one point layer). `scan_epsg`: the scan's CRS; a layer in another CRS is
/// reprojected to it, and a layer with a CRS for a scan without one is an error. Every error
/// names the file, the feature (FID or line) and the field.
Result<PoiLayer> read_poi_layer(const std::string& path, std::optional<int> scan_epsg);

/// The horizontal radius (m) around a 2-D POI whose scan points give its height.
inline constexpr double kPoiHeightRadius = 0.5;

/// Gives each 2-D POI of `layer` the height of the highest scan point within `radius` m of it
/// horizontally (the top of what stands there, as a surface model seen from above has it).
/// `xyz`: the scan's points, x0 y0 z0 x1 ... in the scan's frame. A 2-D POI with no point that
/// near is an error naming the file and the feature.
Status fill_poi_heights(PoiLayer& layer, const std::vector<double>& xyz,
                        double radius = kPoiHeightRadius);

}  // namespace scantour::io
