#pragma once
// From a scan's projected coordinate system (an EPSG code) to WGS 84 longitude and latitude, for
// the files a GIS or a GPS reads (RFC 7946 GeoJSON, GPX). PROJ does the work, behind this header.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

class Georeference {
 public:
  /// The transformation from EPSG:`epsg` to WGS 84 (EPSG:4326, longitude first). Fails with a
  /// readable message when PROJ does not know the code, or when the CRS is not a projected one
  /// in metres (scantour plans in metres: a geographic CRS or one in feet is refused).
  static Result<Georeference> from_epsg(int epsg);

  Georeference(Georeference&&) noexcept;
  Georeference& operator=(Georeference&&) noexcept;
  ~Georeference();

  /// Easting and northing (m, in the CRS) to (longitude, latitude) in degrees. Fails when a
  /// point lies outside what the CRS can transform (PROJ returns no finite result).
  Result<std::vector<Vec2d>> to_lon_lat(const std::vector<Vec2d>& en) const;
  int epsg() const { return epsg_; }
  /// The CRS's name as PROJ gives it, e.g. "WGS 84 / UTM zone 32N".
  const std::string& name() const { return name_; }

 private:
  struct Impl;
  Georeference() = default;
  std::unique_ptr<Impl> impl_;
  int epsg_ = 0;
  std::string name_;
};

/// A CRS given as text (WKT, PROJJSON, "EPSG:n", a PROJ string), as PROJ reads it.
struct CrsId {
  /// Its EPSG code: the CRS's own identifier, else PROJ's best match of 90% confidence or more.
  /// Unset: no EPSG code matches it.
  std::optional<int> epsg;
  std::string name;  ///< as PROJ gives it, e.g. "ETRS89 / UTM zone 32N"
};
/// Fails with PROJ's message when the text is not a CRS.
Result<CrsId> identify_crs(const std::string& text);

/// Horizontal coordinates from one CRS to another (PROJ; longitude or easting first, whatever
/// the CRSs' own axis order). Heights are left as they are.
class CrsTransform {
 public:
  /// `from` and `to` as identify_crs takes them.
  static Result<CrsTransform> between(const std::string& from, const std::string& to);
  CrsTransform(CrsTransform&&) noexcept;
  CrsTransform& operator=(CrsTransform&&) noexcept;
  ~CrsTransform();
  /// Fails when PROJ gives no finite result (a point outside what the CRSs cover).
  Result<Vec2d> apply(const Vec2d& p) const;

 private:
  struct Impl;
  CrsTransform() = default;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scantour::io
