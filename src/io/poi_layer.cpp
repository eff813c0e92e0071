// POI layers: the reader by file type, the reprojection to the scan's CRS, the heights of 2-D
// points from the scan.

#include "scantour/io/poi_layer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <unordered_map>

#include "poi_layer_readers.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/georef.hpp"
#include "scantour/io/scenario_io.hpp"

namespace scantour::io {
namespace {

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

std::string crs_label(const CrsId& id) {
  return id.epsg ? "EPSG:" + std::to_string(*id.epsg) + " (" + id.name + ")" : id.name;
}

/// Moves `raw` from its CRS to EPSG:`scan_epsg` (a layer without CRS is in the scan's frame).
Status reproject(detail::RawLayer& raw, const std::string& path, std::optional<int> scan_epsg,
                 std::string& crs_name) {
  if (raw.crs.empty()) return Status::Ok();
  auto id = identify_crs(raw.crs);
  if (!id.ok()) return id.status().with_context(path + ": the layer's CRS");
  crs_name = id->name;
  if (!scan_epsg)
    return Status::Invalid(path + ": the layer is in " + crs_label(*id) +
                           ", and the scan has no CRS to move it to: give the scenario's epsg: "
                           "(or plan on a LAS file that names its CRS)");
  if (id->epsg == scan_epsg) return Status::Ok();
  const std::string to = "EPSG:" + std::to_string(*scan_epsg);
  auto t = CrsTransform::between(id->epsg ? "EPSG:" + std::to_string(*id->epsg) : raw.crs, to);
  if (!t.ok()) return t.status().with_context(path + ": from " + crs_label(*id) + " to " + to);
  for (detail::RawPoi& p : raw.pois) {
    auto q = t->apply(p.xy);
    if (!q.ok())
      return q.status().with_context(path + ": " + p.feature + ": from " + crs_label(*id) + " to " +
                                     to);
    p.xy = *q;
  }
  return Status::Ok();
}

}  // namespace

bool PoiLayer::needs_heights() const {
  return std::any_of(pois.begin(), pois.end(), [](const LayerPoi& p) { return !p.has_z; });
}

std::vector<Poi> PoiLayer::to_pois() const {
  std::vector<Poi> out;
  out.reserve(pois.size());
  for (const LayerPoi& p : pois) {
    out.push_back(p.poi);
    if (p.priority) out.back().priority = p.priority;
  }
  return out;
}

Result<PoiLayer> read_poi_layer(const std::string& path, std::optional<int> scan_epsg) {
  PoiLayer layer;
  layer.path = path;
  const std::string ext = extension(path);
  if (ext == ".yaml" || ext == ".yml") {
    auto pois = read_pois(path);
    if (!pois.ok()) return pois.status();
    for (Poi& p : *pois) {
      LayerPoi q;
      q.feature = "POI '" + p.id + "'";
      q.poi = std::move(p);
      layer.pois.push_back(std::move(q));
    }
    return layer;
  }
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::Io(path + ": the POI file does not exist");
  auto raw = ext == ".csv" ? detail::read_csv_layer(path) : detail::read_ogr_layer(path);
  if (!raw.ok()) return raw.status();
  if (raw->pois.empty()) return Status::Invalid(path + ": holds no POI");
  if (auto s = reproject(*raw, path, scan_epsg, layer.crs); !s.ok()) return s;
  std::set<std::string> ids;
  for (detail::RawPoi& r : raw->pois) {
    if (!ids.insert(r.id).second)
      return Status::Invalid(path + ": " + r.feature + ": id '" + r.id +
                             "' is used by an earlier feature too");
    if (r.priority && *r.priority < 0.0)
      return Status::Invalid(path + ": " + r.feature + ": field 'priority' must be >= 0");
    if (r.normal && !(r.normal->norm() > 0.0))
      return Status::Invalid(path + ": " + r.feature +
                             ": fields 'nx', 'ny', 'nz' must not all be 0");
    LayerPoi p;
    p.poi.id = r.id;
    p.has_z = r.z.has_value();
    p.poi.position = Vec3d(r.xy.x(), r.xy.y(), r.z.value_or(std::nan("")));
    p.poi.normal = r.normal;
    p.priority = r.priority;
    p.feature = r.feature;
    layer.pois.push_back(std::move(p));
  }
  return layer;
}

Status fill_poi_heights(PoiLayer& layer, const std::vector<double>& xyz, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    return Status::Invalid("the height radius must be > 0");
  // The 2-D POIs in cells of the radius: each point looks at its cell and the eight around it.
  auto key = [radius](double x, double y) {
    const auto cx = static_cast<std::int64_t>(std::floor(x / radius));
    const auto cy = static_cast<std::int64_t>(std::floor(y / radius));
    return (static_cast<std::uint64_t>(cx) << 32) ^ static_cast<std::uint32_t>(cy);
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
  Box3d box;
  std::vector<double> best(layer.pois.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < layer.pois.size(); ++i) {
    if (layer.pois[i].has_z) continue;
    const Vec3d& p = layer.pois[i].poi.position;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        cells[key(p.x() + dx * radius, p.y() + dy * radius)].push_back(i);
    box.extend(Vec3d(p.x(), p.y(), 0.0));
  }
  if (cells.empty()) return Status::Ok();
  const double r2 = radius * radius;
  for (std::size_t k = 0; k + 2 < xyz.size(); k += 3) {
    const double x = xyz[k], y = xyz[k + 1], z = xyz[k + 2];
    if (!(x >= box.min.x() - radius && x <= box.max.x() + radius && y >= box.min.y() - radius &&
          y <= box.max.y() + radius && std::isfinite(z)))
      continue;
    const auto it = cells.find(key(x, y));
    if (it == cells.end()) continue;
    for (std::size_t i : it->second) {
      const Vec3d& p = layer.pois[i].poi.position;
      const double d2 = (x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y());
      if (d2 <= r2 && z > best[i]) best[i] = z;
    }
  }
  for (std::size_t i = 0; i < layer.pois.size(); ++i) {
    LayerPoi& p = layer.pois[i];
    if (p.has_z) continue;
    if (!std::isfinite(best[i]))
      return Status::Invalid(layer.path + ": " + p.feature + " (id '" + p.poi.id +
                             "') is a 2-D point, and the scan has no point within " +
                             format_double(radius) +
                             " m of it to take its height from: give its z");
    p.poi.position.z() = best[i];
    p.has_z = true;
  }
  return Status::Ok();
}

}  // namespace scantour::io
