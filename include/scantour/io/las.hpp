#pragma once
// Writing ASPRS LAS 1.2 files, point data format 0 (docs/formats.md, "Point clouds written by
// scantour"): in memory (encode_las) or streamed to a file (LasFileWriter), so that a file of
// any size is written in O(1) memory. A projected CRS is named by its EPSG code in a
// GeoKeyDirectory VLR (LASF_Projection, record 34735). The bytes depend on the points and the
// LasInfo only (no creation date: its day and year are 0).

#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>

#include "scantour/core/geometry.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

/// One point record: the integer coordinates (a coordinate = offset + scale x integer) and the
/// ASPRS class; the record says return 1 of 1, intensity 0, scan angle 0, point source 0.
struct LasPoint {
  std::int32_t x = 0, y = 0, z = 0;
  std::uint8_t classification = 1;  ///< ASPRS: 1 unclassified, 2 ground, 6 building
};

/// What a LAS file says besides its points.
struct LasInfo {
  Vec3d scale = Vec3d::Constant(0.001);  ///< finite and > 0
  Vec3d offset = Vec3d::Zero();          ///< finite
  /// A projected CRS (1 to 65535, e.g. 25832, ETRS89 / UTM 32N): a GeoKeyDirectory with
  /// GTModelType projected, GTRasterType pixel-is-area, ProjectedCSType = the code, linear and
  /// vertical units metres. Unset: no VLR.
  std::optional<int> epsg;
  std::string system_id = "OTHER";    ///< at most 32 bytes (the header's System Identifier)
  std::string software = "scantour";  ///< at most 32 bytes (Generating Software)

  Status validate() const;
};

/// The bytes from the header to the first point record: the 227-byte header of `count` records
/// whose integer coordinates span [lo, hi] (exact bounds: offset + scale x lo and hi, as a
/// reader computes a point; with no points the bounds are the offset), then the VLR.
std::string encode_las_header(const LasInfo& info, std::uint64_t count,
                              const std::array<std::int32_t, 3>& lo,
                              const std::array<std::int32_t, 3>& hi);

/// A whole LAS file in memory. Fails on a bad LasInfo or more than 2^32 - 1 points.
Result<std::string> encode_las(std::span<const LasPoint> points, const LasInfo& info);

/// Streams a LAS file: the header is written once the points are known (finish()). Not
/// copyable. Every error (the file cannot be made, a write fails) is kept and returned by
/// finish(); add() after an error does nothing.
class LasFileWriter {
 public:
  LasFileWriter(const std::string& path, LasInfo info);
  ~LasFileWriter();
  LasFileWriter(const LasFileWriter&) = delete;
  LasFileWriter& operator=(const LasFileWriter&) = delete;

  void add(std::span<const LasPoint> points);
  /// Writes the header (count and bounds) over the placeholder and closes the file.
  Status finish();
  std::uint64_t count() const { return count_; }

 private:
  void fail(const std::string& what);
  std::string path_;
  LasInfo info_;
  std::FILE* file_ = nullptr;
  std::uint64_t count_ = 0;
  std::array<std::int32_t, 3> lo_{}, hi_{};
  std::string buffer_;
  Status error_;
};

/// The CRS a LAS file declares (docs/formats.md, "The scan's CRS"), from its variable-length
/// records of user id LASF_Projection (the VLRs, and a LAS 1.4 file's extended VLRs): the OGC
/// WKT (record 2112) or the GeoKeyDirectory (record 34735: ProjectedCSTypeGeoKey 3072, else
/// GeographicTypeGeoKey 2048). When a file holds both, the WKT is taken if the header's global
/// encoding says so (bit 4), else the GeoKeys.
struct LasCrs {
  std::optional<int> epsg;  ///< unset: no EPSG code (a user-defined CRS, a WKT PROJ cannot match)
  std::string name;         ///< the CRS's name (the WKT's, or "EPSG:n")
  std::string source;       ///< where it was read: "GeoKey 3072", "WKT VLR (record 2112)"
  std::string wkt;          ///< the WKT when it came from one
};
/// Reads the header and the VLRs of `path` only. Unset: not a LAS file, or a LAS file that
/// declares no CRS. A LAS file whose records run past its end, or whose WKT PROJ cannot read, is
/// an error naming the file.
Result<std::optional<LasCrs>> read_las_crs(const std::string& path);

/// The scan's CRS into the scenario (`scenario_file` names it in messages): a LAS scan's EPSG
/// code becomes the scenario's `epsg` when it has none; a scenario's `epsg:` that differs from
/// the scan's is an error naming both. Returns a warning (empty: none) when the scan's CRS has
/// no EPSG code to compare or adopt. Scans of other formats carry no CRS: nothing changes.
Result<std::string> adopt_scan_crs(Scenario& scenario, const std::string& scenario_file,
                                   const std::string& scan);

}  // namespace scantour::io
